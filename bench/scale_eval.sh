#!/usr/bin/env bash
# Scale through the command users run (issue 22): `setloc sim --drones N --landmarks 8 --seed
# 17 --duration D --scale-area`, then `setloc eval --fleet-sizes N`, for N = 4 (D = 50 s, 250
# epochs) and 100, 300, 1000 (D = 1 s, 5 epochs), in the default mode and with --paper (the
# trusting cooperation `cargo bench -p setloc-coop --bench scale` measures). Reports the
# process CPU time (user + system, /usr/bin/time) per drone-epoch, its ratio to 4 drones and
# the peak resident memory, as a Markdown table (bench/scale_eval.md). The evaluation's CPU
# includes reading the dataset, the tables and the figures: it is what a user waits for.
# Usage: bash bench/scale_eval.sh [SIZES...]   (default: 4 100 300 1000)
# Env: SETLOC (a setloc binary; default: target/release/setloc, built), WORK (scratch dir).
set -euo pipefail
cd "$(dirname "$0")/.."
if [ -z "${SETLOC:-}" ]; then
  cargo build --release -q -p setloc
  SETLOC=target/release/setloc
fi
WORK=${WORK:-target/scale-eval}
mkdir -p "$WORK"
sizes=("$@")
[ ${#sizes[@]} -gt 0 ] || sizes=(4 100 300 1000)
echo "Commit $(git rev-parse --short HEAD), $(date -u +%Y-%m-%d), $(nproc) cores" \
  "($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'))."
echo
echo "| mode | drones | epochs | drone-epochs | CPU s | CPU ms / drone-epoch | vs 4 drones | peak RSS MB |"
echo "|---|---:|---:|---:|---:|---:|---:|---:|"
for mode in default paper; do
  flags=()
  [ "$mode" = paper ] && flags=(--paper)
  base=""
  for n in "${sizes[@]}"; do
    d=1
    [ "$n" = 4 ] && d=50
    ds="$WORK/s$n.json"
    [ -f "$ds" ] || "$SETLOC" sim --drones "$n" --landmarks 8 --seed 17 --duration "$d" \
      --scale-area --out "$ds" > /dev/null
    /usr/bin/time -f "%U %S %M" -o "$WORK/time" "$SETLOC" eval "$ds" --fleet-sizes "$n" -q \
      "${flags[@]}" --out "$WORK/eval-$mode-$n" > "$WORK/eval-$mode-$n.log"
    read -r user sys rss < "$WORK/time"
    epochs=$(( $(wc -l < "$WORK/eval-$mode-$n/epochs.csv") - 1 ))
    python3 - "$mode" "$n" "$epochs" "$user" "$sys" "$rss" "$base" > "$WORK/row" <<'PY'
import sys
mode, n, rows, user, sys_, rss, base = sys.argv[1:]
n, rows = int(n), int(rows)
cpu = float(user) + float(sys_)
per = 1e3 * cpu / rows
ratio = f"{per / float(base):.2f}x" if base else "1.00x"
print(f"| {mode} | {n} | {rows // n} | {rows} | {cpu:.2f} | {per:.3f} | {ratio} | {int(rss) / 1024:.0f} |")
print(per)
PY
    head -1 "$WORK/row"
    [ -n "$base" ] || base=$(tail -1 "$WORK/row")
  done
done
