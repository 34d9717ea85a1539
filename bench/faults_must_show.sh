#!/usr/bin/env bash
# The must-show table of issue 13 in one command: bench/faults_table.sh over 10 seeds, outlier
# rates 0/5/10/20 %, fleets of 4 and 100 drones, five modes —
#   q0      the paper's method (no outlier, no wrong neighbour tolerated)
#   q1      --max-outliers 1 --max-faulty-neighbours 1
#   auto    --max-outliers auto --max-faulty-neighbours auto (GOMNE-style, no margin)
#   robust  --max-outliers auto --max-faulty-neighbours 50%
#   nlos    robust with --max-nlos-ranges 34%: too-long (NLOS) inter-drone ranges tolerated
#           beyond the faulty neighbours (bench/faults/nlos.md)
# at eps 0.05 (q = 1 at 10 % outliers exceeds the box budget at the default 0.01). 4 drones fly
# 10 s in the default room (50 epochs); 100 drones fly 10 s in the tiled world (--scale-area:
# about 8 neighbours each, as issue 14 builds it) with an epoch every 2 s (--rate 0.5: 5
# epochs, to fit 2 busy cores). The flight length matters: each drone has one tracking
# failure episode of 0.6-2 s per flight, so a 0.2 s flight (the previous table) shifted the
# tracker of every drone whose episode was a shift, half the fleet, all flight long.
# Writes bench/faults/TABLE.md, bench/faults/table.csv and the figure bench/faults/containment.svg
# (bench/faults_figure.py; OUT_DIR=dir: there instead). Extra
# arguments go to faults_table.sh after these and override them (e.g. --seeds 2 for a look).
set -euo pipefail
cd "$(dirname "$0")/.."
OUT_DIR=${OUT_DIR:-bench/faults}
work=${WORK:-target/faults-must-show} # the runs (WORK=dir: elsewhere)
args=(--seeds 10 --rates "0 0.05 0.1 0.2" --fleets "4 100" --small-duration 10
  --large-duration 10 --large-sim-flags "--scale-area --rate 0.5" --eval-flags "--eps 0.05"
  --out "$work"
  --mode q0= --mode q1="--max-outliers 1 --max-faulty-neighbours 1"
  --mode auto="--max-outliers auto --max-faulty-neighbours auto"
  --mode robust="--max-outliers auto --max-faulty-neighbours 50%"
  --mode nlos="--max-outliers auto --max-faulty-neighbours 50% --max-nlos-ranges 34%")
mkdir -p "$OUT_DIR"
start=$(date +%s)
table=$(bash bench/faults_table.sh "${args[@]}" "$@")
secs=$(( $(date +%s) - start ))
{
  echo "# Fault table (issue 13): \`bash bench/faults_must_show.sh\`"
  echo
  echo "Commit $(git rev-parse --short HEAD), $(date -u +%Y-%m-%d), ${secs} s on $(nproc) shared cores."
  echo
  echo '```'
  echo "$table"
  echo '```'
} > "$OUT_DIR/TABLE.md"
cp "$work/table.csv" "$OUT_DIR/table.csv"
python3 bench/faults_figure.py "$OUT_DIR/table.csv" "$OUT_DIR/containment.svg" > /dev/null
echo "$table"
echo "written: $OUT_DIR/TABLE.md, $OUT_DIR/table.csv, $OUT_DIR/containment.svg"
