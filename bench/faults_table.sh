#!/usr/bin/env bash
# The fault experiment in one command: for each fleet size, injected fault rate and seed,
# `setloc sim` a flight with faults, `setloc eval` it (once per mode), and print one table of
# healthy / faulty containment, empty domains, widths and time (bench/faults_table.py).
#
# Usage: bash bench/faults_table.sh [options]          (from anywhere)
#   --seeds N          seeds 1..N                                   [default 10]
#   --rates "R ..."    fault rates (probabilities)                  [default "0 0.05 0.1 0.2"]
#   --fleets "K ..."   fleet sizes: 4 flies --small-duration with 5 landmarks, any other
#                      size --large-duration with 8 landmarks       [default "4 100"]
#   --small-duration S flight of the 4-drone fleet (s, 5 epochs/s)  [default 20]
#   --large-duration S flight of the other fleets (s)               [default 4]
#   --fault FLAG       the sim flag the rate goes to; repeat for several [default --outlier-rate:
#                      wrong associations and NLOS ranges, per measurement]
#   --sim-flags "..."  extra flags for every `setloc sim` (e.g. "--config my.json")
#   --large-sim-flags "..."  extra flags for the sims of the fleets other than 4 (e.g.
#                      "--scale-area --rate 0.5": a tiled world, epochs 2 s apart)
#   --eval-flags "..." extra flags for every `setloc eval` (e.g. "--eps 0.05")
#   --mode NAME=FLAGS  an evaluation mode: extra eval flags, one table row each; repeat
#                      [default: one mode, plain=""]. E.g. --mode q0= --mode
#                      q1="--max-outliers 1 --max-faulty-neighbours 1" --mode
#                      robust="--max-outliers auto --max-faulty-neighbours 50%"
#   --room-scale       rooms of proportional area (4 m² per drone, i.e. sqrt(K) m a side;
#                      the 4 x 4 m default for 4 drones) instead of the default room
#   --out DIR          work directory                               [default target/faults-table]
# Env: SETLOC, a setloc binary to use instead of building target/release/setloc.
# Datasets and figures are deleted once evaluated (a 100-drone dataset is ~30 MB); each run's
# epochs.csv, faults.json and table1.* stay in DIR/<fleet>-<rate>-s<seed>/<mode>/; the table
# also goes to DIR/table.csv.
set -euo pipefail
cd "$(dirname "$0")/.."
SEEDS=10
RATES="0 0.05 0.1 0.2"
FLEETS="4 100"
FAULTS=()
SIM_FLAGS=""
LARGE_SIM_FLAGS=""
EVAL_FLAGS=""
MODES=()
ROOM_SCALE=0
SMALL_DURATION=20
LARGE_DURATION=4
OUT=target/faults-table
die() { echo "faults_table.sh: $*" >&2; exit 2; }
while [ $# -gt 0 ]; do
  case "$1" in
    --seeds) SEEDS=$2; shift 2 ;;
    --rates) RATES=$2; shift 2 ;;
    --fleets) FLEETS=$2; shift 2 ;;
    --fault) FAULTS+=("$2"); shift 2 ;;
    --sim-flags) SIM_FLAGS=$2; shift 2 ;;
    --large-sim-flags) LARGE_SIM_FLAGS=$2; shift 2 ;;
    --eval-flags) EVAL_FLAGS=$2; shift 2 ;;
    --mode) [[ $2 == *=* ]] || die "--mode needs NAME=FLAGS, not '$2'"; MODES+=("$2"); shift 2 ;;
    --room-scale) ROOM_SCALE=1; shift ;;
    --small-duration) SMALL_DURATION=$2; shift 2 ;;
    --large-duration) LARGE_DURATION=$2; shift 2 ;;
    --out) OUT=$2; shift 2 ;;
    -h|--help) sed -n '2,30p' "$0"; exit 0 ;;
    *) die "unknown option '$1' (see --help)" ;;
  esac
done
[[ $SEEDS =~ ^[1-9][0-9]*$ ]] || die "--seeds must be a positive integer, not '$SEEDS'"
[ ${#FAULTS[@]} -gt 0 ] || FAULTS=(--outlier-rate)
[ ${#MODES[@]} -gt 0 ] || MODES=("plain=")
if [ -z "${SETLOC:-}" ]; then
  cargo build --release -q -p setloc
  SETLOC=target/release/setloc
fi
mkdir -p "$OUT"
MANIFEST="$OUT/manifest.tsv"
FAILED="$OUT/failed.txt"
: > "$MANIFEST"
: > "$FAILED"
read -r -a SIM_EXTRA <<< "$SIM_FLAGS"
read -r -a EVAL_EXTRA <<< "$EVAL_FLAGS"
read -r -a LARGE_SIM_EXTRA <<< "$LARGE_SIM_FLAGS"
for k in $FLEETS; do
  if [ "$k" = 4 ]; then
    shape=(--drones 4 --duration "$SMALL_DURATION")
  else
    shape=(--drones "$k" --landmarks 8 --duration "$LARGE_DURATION" "${LARGE_SIM_EXTRA[@]}")
  fi
  room=()
  if [ $ROOM_SCALE = 1 ]; then
    side=$(python3 -c "import math; print(2 * math.sqrt($k))")
    cfg="$OUT/room-$k.json"
    # the base station keeps its place near the (0, 0) corner, as in the default room
    echo "{\"room\": [[0, $side], [0, $side], [0, 2.5]]}" > "$cfg"
    room=(--config "$cfg")
  fi
  for rate in $RATES; do
    fault_flags=()
    for f in "${FAULTS[@]}"; do fault_flags+=("$f" "$rate"); done
    for seed in $(seq 1 "$SEEDS"); do
      run="$OUT/$k-$rate-s$seed"
      mkdir -p "$run"
      "$SETLOC" sim "${room[@]}" "${shape[@]}" --seed "$seed" "${fault_flags[@]}" \
        "${SIM_EXTRA[@]}" --out "$run/dataset.json" > /dev/null
      for m in "${MODES[@]}"; do
        name=${m%%=*}
        read -r -a mode_flags <<< "${m#*=}"
        echo "fleet $k, rate $rate, seed $seed, mode $name" >&2
        if "$SETLOC" eval "$run/dataset.json" --fleet-sizes "$k" --figures-at 0 --quiet \
          "${EVAL_EXTRA[@]}" "${mode_flags[@]}" --out "$run/$name" > "$run/$name.log" 2>&1; then
          printf '%s\t%s\t%s\t%s\t%s\n' "$k" "$rate" "$name" "$seed" "$run/$name/epochs.csv" \
            >> "$MANIFEST"
          rm -f "$run/$name"/*.png "$run/$name"/*.svg # eval's figures: ~100 MB a 100-drone run
        else
          # a run that stops (e.g. on the box budget) is left out of the table and listed
          echo "fleet $k, rate $rate, seed $seed, mode $name: $(grep -m1 '^error' "$run/$name.log")" \
            >> "$FAILED"
        fi
      done
      rm "$run/dataset.json"
    done
  done
done
echo "sim: ${FAULTS[*]} RATE ${SIM_FLAGS} | durations: 4 drones ${SMALL_DURATION} s, others" \
  "${LARGE_DURATION} s${LARGE_SIM_FLAGS:+ with ${LARGE_SIM_FLAGS}} | eval: ${EVAL_FLAGS:-defaults} | seeds 1..$SEEDS" \
  "$([ $ROOM_SCALE = 1 ] && echo '| rooms of 4 m² per drone')"
python3 bench/faults_table.py "$MANIFEST" "$OUT/table.csv"
if [ -s "$FAILED" ]; then
  echo; echo "runs left out (their logs are in $OUT):"; cat "$FAILED"
fi
