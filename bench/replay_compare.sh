#!/usr/bin/env bash
# Before/after check of `setloc replay` (issue 23): runs two setloc binaries on the
# recordings in data/ (MILUV cirObstacles_3_random_0 with and without cooperation and with
# --lag 2; MR.CLAM Dataset 7 with and without cooperation) and compares their outputs:
# track.csv and the figures byte for byte, summary.json and the printed table with the
# wall-clock fields masked. Exit 0 when everything is identical.
#   bash bench/replay_compare.sh BEFORE_BIN AFTER_BIN [WORK_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -ge 2 ] || { echo "usage: $0 BEFORE_BIN AFTER_BIN [WORK_DIR]" >&2; exit 2; }
A_BIN=$(realpath "$1"); B_BIN=$(realpath "$2"); W=${3:-target/replay-compare}
specs=("miluv data/miluv/cirObstacles_3_random_0"
  "miluv-nocoop data/miluv/cirObstacles_3_random_0 --no-coop"
  "miluv-lag data/miluv/cirObstacles_3_random_0 --lag 2"
  "mrclam data/mrclam/MRCLAM_Dataset7"
  "mrclam-nocoop data/mrclam/MRCLAM_Dataset7 --no-coop")
for side in A B; do
  bin=$A_BIN; [ $side = B ] && bin=$B_BIN
  mkdir -p "$W/$side"
  for spec in "${specs[@]}"; do
    read -r -a a <<< "$spec"
    "$bin" replay "${a[@]:1}" --out "$W/$side/${a[0]}" --quiet > "$W/$side/${a[0]}.stdout"
  done
done
mask_json() { sed -E 's/("(wall_seconds|real_time_factor|solve_seconds|ekf_seconds)": )[-0-9.e]+/\1T/' "$1"; }
mask_out() { grep -v "bounds.json" "$1" | sed -E 's/ in [0-9.]+ s \([0-9]+x real time\)/ in T s (Tx real time)/; s/^((robot|ifo)[0-9]+ .*) +[0-9]+\.[0-9]+$/\1 T/' | sed "s#$W/[AB]/#OUT/#g"; }
ok=1
for spec in "${specs[@]}"; do
  n=${spec%% *}
  for f in track.csv replay_series.svg replay_trajectory.svg; do
    cmp -s "$W/A/$n/$f" "$W/B/$n/$f" || { echo "$n/$f: DIFFERENT"; ok=0; }
  done
  cmp -s <(mask_json "$W/A/$n/summary.json") <(mask_json "$W/B/$n/summary.json") \
    || { echo "$n/summary.json: DIFFERENT"; ok=0; }
  diff -q <(mask_out "$W/A/$n.stdout") <(mask_out "$W/B/$n.stdout") > /dev/null \
    || { echo "$n: printed table DIFFERENT"; ok=0; }
done
if [ $ok = 1 ]; then echo "identical: ${#specs[@]} replays (track.csv, figures, summary.json and table but wall-clock fields)"; else exit 1; fi
