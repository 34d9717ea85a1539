#!/usr/bin/env bash
# The must-show fault table of issue 22: the command line's default mode (fault-tolerant
# cooperation, --max-faulty-neighbours 50%) beside the paper's trusting one (--paper), at the
# default eps (0.01), over 10 seeds, injected outlier rates 0/5/10/20 % (wrong associations and
# NLOS ranges per measurement), fleets of 4 and 100 drones, in the simulator's one room and in
# the tiled world (--scale-area). 4 drones fly 10 s (50 epochs); 100 drones fly 10 s with an
# epoch every 2 s (--rate 0.5: 5 epochs). Writes bench/faults/DEFAULT.md and the two
# table.csv files beside it (OUT_DIR=dir: there instead); extra arguments go to
# faults_table.sh (e.g. --seeds 2 for a look).
set -euo pipefail
cd "$(dirname "$0")/.."
OUT_DIR=${OUT_DIR:-bench/faults}
work=${WORK:-target/faults-default}
if [ -z "${SETLOC:-}" ]; then
  cargo build --release -q -p setloc
  export SETLOC=target/release/setloc
fi
common=(--seeds 10 --rates "0 0.05 0.1 0.2" --fleets "4 100" --small-duration 10
  --large-duration 10 --large-sim-flags "--rate 0.5" --mode default= --mode paper=--paper)
mkdir -p "$OUT_DIR"
start=$(date +%s)
room=$(bash bench/faults_table.sh "${common[@]}" --out "$work/room" "$@")
tiled=$(bash bench/faults_table.sh "${common[@]}" --sim-flags "--scale-area" --out "$work/tiled" "$@")
secs=$(( $(date +%s) - start ))
{
  echo "# Fault table of the default mode (issue 22): \`bash bench/faults_default.sh\`"
  echo
  echo "Commit $(git rev-parse --short HEAD), $(date -u +%Y-%m-%d), ${secs} s on $(nproc) shared cores" \
    "($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'))."
  echo
  echo "## One room (the simulator's default world)"
  echo
  echo '```'
  echo "$room"
  echo '```'
  echo
  echo "## Tiled (--scale-area: the room repeated as tiles of 4 drones)"
  echo
  echo '```'
  echo "$tiled"
  echo '```'
  for w in room tiled; do
    if [ -s "$work/$w/failed.txt" ]; then
      echo; echo "Runs that stopped ($w):"; echo '```'; cat "$work/$w/failed.txt"; echo '```'
    fi
  done
} > "$OUT_DIR/DEFAULT.md"
cp "$work/room/table.csv" "$OUT_DIR/default-room.csv"
cp "$work/tiled/table.csv" "$OUT_DIR/default-tiled.csv"
echo "written: $OUT_DIR/DEFAULT.md, $OUT_DIR/default-room.csv, $OUT_DIR/default-tiled.csv"
