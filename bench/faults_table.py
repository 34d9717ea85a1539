#!/usr/bin/env python3
"""The fault table of bench/faults_table.sh from the runs' epochs.csv files.

Usage: faults_table.py MANIFEST.tsv [CSV]   (CSV: also write the table there)
MANIFEST: one run per line, tab-separated: fleet, rate, mode, seed, path of its epochs.csv.
One row per (fleet, rate, mode), summed over the seeds: healthy drone-epochs (own_bounds_hold)
with the truth inside their final domain, their empty domains, the faulty ones likewise, the
mean width max(wx, wy) of the healthy non-empty domains after cooperation and of their own
domains before it, and the mean time per drone-epoch (own solve + share of the cooperation).
h+ranges: the healthy ones whose inter-drone ranges (n_bad_ranges) also hold.
A column computed from further epochs.csv columns (detections, q used) goes in ROW below.
"""
import csv
import sys
from collections import defaultdict


def pct(n, of):
    return f"{n}/{of} ({100.0 * n / of:.1f}%)" if of else "-"


def mean(xs):
    return f"{sum(xs) / len(xs):.3f}" if xs else "-"


def main(manifest, csv_out=None):
    groups = defaultdict(lambda: defaultdict(list))
    order = []
    seeds = defaultdict(set)
    for line in open(manifest):
        fleet, rate, mode, seed, path = line.rstrip("\n").split("\t")
        key = (int(fleet), float(rate), mode)
        if key not in groups:
            order.append(key)
        seeds[key].add(seed)
        g = groups[key]
        for r in csv.DictReader(open(path)):
            if int(r["fleet"]) != key[0]:
                continue
            healthy = r["own_bounds_hold"] == "true"
            side = "h" if healthy else "f"
            inside = r["contains_truth"] == "true"
            empty = r["status"] == "empty"
            g[side + "_n"].append(1)
            g[side + "_in"].append(int(inside))
            g[side + "_empty"].append(int(empty))
            if healthy and r["n_bad_ranges"] == "0":
                g["hr_n"].append(1)
                g["hr_in"].append(int(inside))
            if healthy and not empty:
                g["h_w"].append(max(float(r["wx"]), float(r["wy"])))
            if healthy and r["own_wx"]:
                g["h_own_w"].append(max(float(r["own_wx"]), float(r["own_wy"])))
            g["ms"].append(float(r["own_ms"]) + float(r["coop_ms"]))
            g["bad"].append(int(r["n_bad_meas"] or 0))
            g["bad_rng"].append(int(r["n_bad_ranges"] or 0))
            g["wrong_box"].append(int(r["sent_wrong_box"] == "true"))
            for c in ("n_true_alarms", "n_false_alarms", "n_missed_alarms"):
                g[c].append(int(r.get(c) or 0))
            g["own_t"].append(int(r.get("own_alarm_true") == "true"))
            g["own_f"].append(int(r.get("own_alarm_true") == "false"))
            g["own_m"].append(int(r.get("own_missed") == "true"))
            for c in ("guaranteed", "guaranteed_local"):
                if r.get(c) == "true":
                    g[c + "_n"].append(1)
                    g[c + "_in"].append(int(inside))
            g["h_out"].append(int(healthy and r.get("guaranteed") != "true"))
    head = ["fleet", "rate", "mode", "seeds", "healthy: truth inside", "h.empty",
            "h+ranges: truth inside",
            "faulty: truth inside", "f.empty", "h.width m", "h.own w. m", "ms/drone",
            "bad meas", "bad rng", "w.box", "nbr alarms t/f/m", "own t/f/m",
            "guaranteed: truth inside", "locally: truth inside", "h.outside"]
    rows = []
    for key in order:
        g = groups[key]
        fleet, rate, mode = key
        rows.append([
            str(fleet), f"{100 * rate:g}%", mode, str(len(seeds[key])),
            pct(sum(g["h_in"]), sum(g["h_n"])), str(sum(g["h_empty"])),
            pct(sum(g["hr_in"]), sum(g["hr_n"])),
            pct(sum(g["f_in"]), sum(g["f_n"])), str(sum(g["f_empty"])),
            mean(g["h_w"]), mean(g["h_own_w"]), f"{sum(g['ms']) / max(len(g['ms']), 1):.1f}",
            str(sum(g["bad"])), str(sum(g["bad_rng"])), str(sum(g["wrong_box"])),
            "/".join(str(sum(g[c])) for c in ("n_true_alarms", "n_false_alarms", "n_missed_alarms")),
            "/".join(str(sum(g[c])) for c in ("own_t", "own_f", "own_m")),
            pct(sum(g["guaranteed_in"]), sum(g["guaranteed_n"])),
            pct(sum(g["guaranteed_local_in"]), sum(g["guaranteed_local_n"])),
            str(sum(g["h_out"])),
        ])
    if csv_out:
        with open(csv_out, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(head)
            w.writerows(rows)
    widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(head)]
    print("  ".join(h.rjust(w) for h, w in zip(head, widths)))
    for r in rows:
        print("  ".join(c.rjust(w) for c, w in zip(r, widths)))
    print("\nhealthy: drone-epochs whose own measurements (those of the own solve: z, roll, pitch, "
          "priors, base range, image points) all hold their bounds; h+ranges: healthy drone-epochs whose "
          "inter-drone ranges hold theirs too (all the drone's own measurements, its UWB ranges to "
          "its neighbours included); widths: mean max(wx, wy) after cooperation, and of the own domains "
          "before it; bad meas: own measurements outside their bounds; bad rng: inter-drone ranges "
          "outside theirs (each counted at both ends); w.box: wrong boxes sent; nbr alarms: suspected "
          "neighbours whose box or distance misses the truth (t) or holds it (f), wrong neighbours not "
          "suspected (m); own: own-tracker suspicions with a bad own measurement (t) or none (f), wrong "
          "own domains kept unsuspected (m); guaranteed: drone-epochs under the stated assumption "
          "(own solve: unrelaxed measurements hold, at most its q of the others wrong; at most the "
          "tolerated number t of neighbours with a bad distance or not guaranteed senders of their "
          "true box, a too-long distance from a guaranteed sender counting only against t + n with "
          "--max-nlos-ranges n; eval faults.json 'assumption'); locally: own solve as above and at "
          "most the tolerated number of wrong constraints actually received (likewise); h.outside: healthy drone-epochs "
          "outside the first assumption")


if __name__ == "__main__":
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    main(*sys.argv[1:])
