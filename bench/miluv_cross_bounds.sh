#!/usr/bin/env bash
# Bounds across recordings (issue 25): each MILUV run replayed on its own calibration segment's
# bounds and on the other run's (`--bounds`, the bounds.json a replay writes), so that no
# evaluated instant chose its own bounds. Prints a Markdown table (bench/miluv_cross_bounds.md).
set -euo pipefail
cd "$(dirname "$0")/.."
if [ -z "${SETLOC:-}" ]; then
  cargo build --release -q -p setloc
  SETLOC=target/release/setloc
fi
W=${WORK:-target/miluv-cross}
mkdir -p "$W"
A=data/miluv/cirObstacles_3_random_0
B=data/miluv/default_3_random_0
"$SETLOC" replay "$A" --out-dir "$W/A" -q > "$W/A.txt"
"$SETLOC" replay "$B" --out-dir "$W/B" -q > "$W/B.txt"
"$SETLOC" replay "$A" --bounds "$W/B/bounds.json" --out-dir "$W/A-on-B" -q > "$W/A-on-B.txt"
"$SETLOC" replay "$B" --bounds "$W/A/bounds.json" --out-dir "$W/B-on-A" -q > "$W/B-on-A.txt"
echo "Commit $(git rev-parse --short HEAD), $(date -u +%Y-%m-%d), $(nproc) cores."
echo
echo "| run | bounds from | robot | contain | width x m | width y m |"
echo "|---|---|---|---:|---:|---:|"
for c in "A:$A:own" "A-on-B:$A:default_3_random_0" "B:$B:own" "B-on-A:$B:cirObstacles_3_random_0"; do
  IFS=: read -r key run from <<< "$c"
  awk -v run="$(basename "$run")" -v from="$from" '/^ifo/ {printf "| %s | %s | %s | %s | %s | %s |\n", run, from, $1, $3, $4, $5}' "$W/$key.txt"
done
echo
echo "Bounds (error intervals, m):"
echo
for key in A B; do
  echo "- $( [ $key = A ] && basename $A || basename $B ): $(grep -E '^  (anchor|inter)[a-z_]*_error' "$W/$key.txt" | awk '{printf "%s %s %s; ", $1, $2, $3}')"
done
