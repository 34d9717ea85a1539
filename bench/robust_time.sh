#!/usr/bin/env bash
# Per-drone time of robust mode against the plain (paper's) mode, as a ratio measured in the
# same run (issue 13: "per-drone time in robust mode at most 3x the plain mode").
#
# The flights of the fault table (bench/faults_must_show.sh: 4 drones 10 s in the default room,
# 100 drones 10 s in the tiled world at an epoch every 2 s; --outlier-rate RATE; eps 0.05) are
# evaluated REPEAT times in each mode, plain and robust alternating on the same dataset so that
# a change of load hits both. Per fleet and rate it prints the medians of the per-drone time
# (eval's faults.csv `mean_ms`: own solve + cooperation per drone-epoch) over seeds x repeats,
# and the median of the paired ratios robust / plain (each pair run back to back).
#
#   bash bench/robust_time.sh                 # SEEDS=3 REPEAT=5 RATES="0 0.2" FLEETS="4 100"
#   SEEDS=1 REPEAT=3 bash bench/robust_time.sh
#
# Writes bench/faults/time.md (OUT_DIR=dir: there instead); the runs go to target/robust-time.
set -euo pipefail
cd "$(dirname "$0")/.."
SEEDS=${SEEDS:-3}
REPEAT=${REPEAT:-5}
RATES=${RATES:-"0 0.2"}
FLEETS=${FLEETS:-"4 100"}
OUT_DIR=${OUT_DIR:-bench/faults}
work=${WORK:-target/robust-time}
ROBUST=(--max-outliers auto --max-faulty-neighbours 50%)

cargo build --release -q -p setloc
SETLOC=target/release/setloc
rm -rf "$work"
mkdir -p "$work" "$OUT_DIR"
samples="$work/samples.tsv"
: > "$samples"
start=$(date +%s)
for k in $FLEETS; do
  if [ "$k" = 4 ]; then
    shape=(--drones 4 --duration 10)
  else
    shape=(--drones "$k" --landmarks 8 --duration 10 --scale-area --rate 0.5)
  fi
  for rate in $RATES; do
    for seed in $(seq 1 "$SEEDS"); do
      run="$work/$k-$rate-s$seed"
      mkdir -p "$run"
      "$SETLOC" sim "${shape[@]}" --seed "$seed" --outlier-rate "$rate" \
        --out "$run/dataset.json" > /dev/null
      for r in $(seq 1 "$REPEAT"); do
        for mode in plain robust; do
          echo "fleet $k, rate $rate, seed $seed, repeat $r, $mode" >&2
          flags=()
          [ "$mode" = robust ] && flags=("${ROBUST[@]}")
          "$SETLOC" eval "$run/dataset.json" --fleet-sizes "$k" --figures-at 0 --quiet \
            --eps 0.05 "${flags[@]}" --out "$run/$mode" > /dev/null
          ms=$(python3 -c "import csv,sys; print(next(csv.DictReader(open(sys.argv[1])))['mean_ms'])" \
            "$run/$mode/faults.csv")
          printf '%s\t%s\t%s\t%s\t%s\t%s\n' "$k" "$rate" "$seed" "$r" "$mode" "$ms" >> "$samples"
          rm -rf "$run/$mode"
        done
      done
      rm "$run/dataset.json"
    done
  done
done
secs=$(( $(date +%s) - start ))
table=$(python3 - "$samples" <<'EOF'
import collections, statistics, sys
ms = collections.defaultdict(list)
pairs = collections.defaultdict(dict)
for line in open(sys.argv[1]):
    k, rate, seed, r, mode, t = line.split()
    ms[(int(k), float(rate), mode)].append(float(t))
    pairs[(int(k), float(rate))].setdefault((seed, r), {})[mode] = float(t)
print(f"{'fleet':>5} {'rate':>5} {'runs':>5} {'plain ms':>9} {'robust ms':>10} {'ratio of medians':>17} {'median paired ratio':>20} {'paired range':>14}")
for (k, rate), p in sorted(pairs.items()):
    ratios = sorted(v["robust"] / v["plain"] for v in p.values() if len(v) == 2)
    plain = statistics.median(ms[(k, rate, "plain")])
    robust = statistics.median(ms[(k, rate, "robust")])
    print(f"{k:>5} {rate:>5.0%} {len(ratios):>5} {plain:>9.2f} {robust:>10.2f} {robust / plain:>17.2f}"
          f" {statistics.median(ratios):>20.2f} {ratios[0]:>6.2f}-{ratios[-1]:.2f}")
EOF
)
{
  echo "# Robust against plain per-drone time: \`bash bench/robust_time.sh\`"
  echo
  echo "Commit $(git rev-parse --short HEAD), $(date -u +%Y-%m-%d), ${secs} s on $(nproc) shared cores;" \
    "seeds 1..$SEEDS, $REPEAT repeats, robust = \`${ROBUST[*]}\`, eps 0.05."
  echo
  echo '```'
  echo "$table"
  echo '```'
} > "$OUT_DIR/time.md"
echo "$table"
echo "written: $OUT_DIR/time.md"
