#!/usr/bin/env bash
# Robust cooperation in one room: issue 13's reference flight (100 drones, 99 neighbours each),
# plain against robust at 20 % and 50 % tolerated neighbours, run back to back on one machine
# so that the times compare as ratios. Prints and writes bench/oneroom/TABLE.md.
#   setloc sim --drones 100 --landmarks 8 --seed 3 --duration 4 --rate 1
#   setloc eval --fleet-sizes 100 [--max-outliers auto --max-faulty-neighbours P%]   (eps 0.01)
# Healthy: drone-epochs whose own measurements hold their bounds (epochs.csv own_bounds_hold);
# width: their mean max(wx, wy) after cooperation; ms: own solve + cooperation per drone-epoch.
# Env: SETLOC, a setloc binary (default: build target/release/setloc); REPEAT (default 3): each
# mode is run REPEAT times and the median time reported.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ -z "${SETLOC:-}" ]; then
  cargo build --release -q -p setloc
  SETLOC=target/release/setloc
fi
REPEAT=${REPEAT:-3}
work=target/oneroom-robust
mkdir -p "$work" bench/oneroom
"$SETLOC" sim --drones 100 --landmarks 8 --seed 3 --duration 4 --rate 1 --out "$work/flight.json" >/dev/null
modes=("plain=" "robust 20%=--max-outliers auto --max-faulty-neighbours 20%"
  "robust 50%=--max-outliers auto --max-faulty-neighbours 50%")
rows=()
for r in $(seq "$REPEAT"); do
  for m in "${modes[@]}"; do
    name=${m%%=*}
    read -r -a flags <<< "${m#*=}"
    out="$work/${name// /-}-$r"
    "$SETLOC" eval "$work/flight.json" --fleet-sizes 100 "${flags[@]}" --out "$out" --quiet >/dev/null
    rows+=("$name	$out/epochs.csv")
  done
done
table=$(printf '%s\n' "${rows[@]}" | python3 -c '
import csv, statistics, sys
runs = {}
for line in sys.stdin:
    name, path = line.rstrip("\n").split("\t")
    rows = [r for r in csv.DictReader(open(path)) if r["fleet"] == "100"]
    healthy = [r for r in rows if r["own_bounds_hold"] == "true"]
    inside = sum(r["contains_truth"] == "true" for r in healthy)
    width = [max(float(r["wx"]), float(r["wy"])) for r in healthy if r["wx"]]
    ms = sum(float(r["own_ms"]) + float(r["coop_ms"]) for r in rows) / len(rows)
    runs.setdefault(name, []).append((inside, len(healthy), sum(width) / len(width), ms))
plain = statistics.median(r[3] for r in runs["plain"])
print("| mode | healthy: truth inside | healthy width (m) | ms per drone-epoch (median of %d) | vs plain |" % len(runs["plain"]))
print("|---|---|---|---|---|")
for name, rs in runs.items():
    inside, n, w, _ = rs[0]
    ms = statistics.median(r[3] for r in rs)
    print(f"| {name} | {inside}/{n} ({100 * inside / n:.1f} %) | {w:.4f} | {ms:.1f} | {ms / plain:.2f}x |")
')
{
  echo "# Robust cooperation in one room: \`bash bench/oneroom_robust.sh\`"
  echo
  echo "Commit $(git rev-parse --short HEAD), $(date -u +%Y-%m-%d), $(nproc) cores. 100 drones, 99 neighbours each, 4 epochs, eps 0.01."
  echo
  echo "$table"
} > bench/oneroom/TABLE.md
echo "$table"
echo "written: bench/oneroom/TABLE.md"
