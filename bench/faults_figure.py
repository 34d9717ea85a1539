#!/usr/bin/env python3
"""Draws the fault table (bench/faults/table.csv) as one SVG: per fleet size, healthy
containment (all the drone's own measurements, its inter-drone ranges included: the issue's
definition; dashed: the own solve's measurements only) and the healthy drones' mean width
against the outlier rate, one line per mode. Standard library only (no plotting package on
the machines this runs on).

    python3 bench/faults_figure.py [bench/faults/table.csv] [bench/faults/containment.svg]
"""
import csv
import sys

src = sys.argv[1] if len(sys.argv) > 1 else "bench/faults/table.csv"
dst = sys.argv[2] if len(sys.argv) > 2 else "bench/faults/containment.svg"

rows = list(csv.DictReader(open(src)))
if not rows:
    sys.exit(f"{src}: no rows")


def percent(cell):
    # "1870/1870 (100.0%)" -> 100.0; "-" -> None
    if "(" not in cell:
        return None
    return float(cell.split("(")[1].rstrip("%)"))


def rate(cell):
    return float(cell.rstrip("%"))


fleets = sorted({int(r["fleet"]) for r in rows})
modes = list(dict.fromkeys(r["mode"] for r in rows))
# the robust mode on top of the others (it shares the 100 % line with nlos)
modes.sort(key=lambda m: m == "robust")
colours = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"]
colour = {m: colours[i % len(colours)] for i, m in enumerate(modes)}

W, H = 420, 260  # one panel
ML, MR, MT, MB = 60, 20, 36, 44
out = []


def panel(px, py, title, ylabel, ylo, yhi, series, yfmt):
    """series: list of (mode, [(x, y)], dashed)."""
    xs = sorted({x for _, pts, _ in series for x, _ in pts})
    xlo, xhi = min(xs), max(xs)
    iw, ih = W - ML - MR, H - MT - MB

    def X(x):
        return px + ML + (x - xlo) / ((xhi - xlo) or 1) * iw

    def Y(y):
        return py + MT + (1 - (y - ylo) / ((yhi - ylo) or 1)) * ih

    out.append(f'<text x="{px + W / 2}" y="{py + 20}" text-anchor="middle" font-size="14">{title}</text>')
    out.append(f'<rect x="{px + ML}" y="{py + MT}" width="{iw}" height="{ih}" fill="none" stroke="#888"/>')
    for k in range(5):
        y = ylo + (yhi - ylo) * k / 4
        out.append(f'<line x1="{px + ML}" x2="{px + ML + iw}" y1="{Y(y):.1f}" y2="{Y(y):.1f}" stroke="#eee"/>')
        out.append(f'<text x="{px + ML - 6}" y="{Y(y) + 4:.1f}" text-anchor="end" font-size="11">{yfmt(y)}</text>')
    for x in xs:
        out.append(f'<text x="{X(x):.1f}" y="{py + MT + ih + 16}" text-anchor="middle" font-size="11">{x:g} %</text>')
    out.append(f'<text x="{px + ML + iw / 2}" y="{py + H - 8}" text-anchor="middle" font-size="12">outlier rate</text>')
    out.append(f'<text x="{px + 14}" y="{py + MT + ih / 2}" text-anchor="middle" font-size="12" '
               f'transform="rotate(-90 {px + 14} {py + MT + ih / 2})">{ylabel}</text>')
    for mode, pts, dashed in series:
        pts = [(x, y) for x, y in pts if y is not None]
        if not pts:
            continue
        d = " ".join(f"{X(x):.1f},{Y(min(max(y, ylo), yhi)):.1f}" for x, y in pts)
        dash = ' stroke-dasharray="5,4"' if dashed else ""
        wide = 3 if mode == "robust" else 2
        out.append(f'<polyline points="{d}" fill="none" stroke="{colour[mode]}" stroke-width="{wide}"{dash}/>')
        for x, y in pts:
            out.append(f'<circle cx="{X(x):.1f}" cy="{Y(min(max(y, ylo), yhi)):.1f}" r="2.5" fill="{colour[mode]}"/>')


lowest = min(
    v for r in rows for v in (percent(r["healthy: truth inside"]), percent(r["h+ranges: truth inside"])) if v is not None
)
ylo = max(0.0, 10 * int(lowest // 10))
for i, k in enumerate(fleets):
    mine = [r for r in rows if int(r["fleet"]) == k]
    cont, width = [], []
    for m in modes:
        rs = sorted((r for r in mine if r["mode"] == m), key=lambda r: rate(r["rate"]))
        cont.append((m, [(rate(r["rate"]), percent(r["h+ranges: truth inside"])) for r in rs], False))
        cont.append((m, [(rate(r["rate"]), percent(r["healthy: truth inside"])) for r in rs], True))
        width.append((m, [(rate(r["rate"]), float(r["h.width m"])) for r in rs], False))
    panel(i * W, 0, f"{k} drones: healthy drone-epochs with the truth", "truth inside (%)", ylo, 100, cont,
          lambda y: f"{y:.0f}")
    widest = max(float(r["h.width m"]) for r in mine)
    panel(i * W, H, f"{k} drones: healthy mean width after cooperation", "max(wx, wy) (m)", 0, widest * 1.05, width,
          lambda y: f"{y:.2f}")

legend_y = 2 * H + 18
x = 20
for m in modes:
    out.append(f'<line x1="{x}" x2="{x + 24}" y1="{legend_y}" y2="{legend_y}" stroke="{colour[m]}" stroke-width="2"/>')
    out.append(f'<text x="{x + 30}" y="{legend_y + 4}" font-size="12">{m}</text>')
    x += 90
out.append(f'<text x="{x + 10}" y="{legend_y + 4}" font-size="11">solid: all own measurements hold (inter-drone '
           f'ranges included); dashed: the own solve\'s only</text>')
total_w, total_h = W * len(fleets), 2 * H + 34
svg = (f'<svg xmlns="http://www.w3.org/2000/svg" width="{max(total_w, x + 560)}" height="{total_h}" '
       f'font-family="sans-serif"><rect width="100%" height="100%" fill="white"/>' + "".join(out) + "</svg>\n")
open(dst, "w").write(svg)
print(f"written: {dst}")
