#!/usr/bin/env python3
"""Prints Codac's and setloc's times for the same cases side by side (used by compare_codac.sh)."""
import json
import statistics
import sys

single, coop, ours = (json.load(open(p)) for p in sys.argv[1:4])
ours = {c["case"]: c for c in ours}


def codac_single(variant, eps):
    for r in single["runs"]:
        if r["variant"] == variant and abs(r["eps"] - eps) < 1e-12 and r.get("mode", "fb") in ("fb_cf", "fb"):
            if variant == "full" and r.get("mode") != "fb_cf":
                continue
            return statistics.median(r["cpu_times_s"]) * 1e3, r.get("width")
    return None, None


rows = []
c, w = codac_single("full", 0.01)
rows.append(("single drone, eps 0.01 (fb_cf)", c, w, ours["full eps=0.01"]))
c, w = codac_single("base2d", 0.05)
rows.append(("base-only arc, eps 0.05", c, w, ours["base2d eps=0.05"]))
run = next(r for r in coop["runs"] if r["method"] == "contract")
rows.append(("4-drone epoch, eps 0.05 (contract)", run["cpu_total_s"] * 1e3, None, ours["coop contract eps=0.05"]))

print(f"{'case':38} {'Codac ms':>10} {'setloc ms':>10} {'speed-up':>9}   hull widths Codac -> setloc")
for name, cms, cw, o in rows:
    sms = o["median_ms"]
    ratio = f"{cms / sms:8.1f}x" if cms else "       -"
    widths = ""
    if cw and "width" in o:
        widths = " ".join(f"{a:.4f}->{b:.4f}" for a, b in zip(cw, o["width"]))
    print(f"{name:38} {cms or float('nan'):10.2f} {sms:10.3f} {ratio}   {widths}")
