#!/usr/bin/env bash
# setloc beside Codac 2.1.2 (the reference peer), in one run, on the same files and eps.
# Installs Codac in ./codac-venv on first use (pip), runs the Codac scripts in bench/codac/,
# runs setloc's cases (crates/coop/examples/bench_cases.rs), and prints times and the ratio.
# Usage: bash bench/compare_codac.sh [REPEATS]     (from the repository root)
set -euo pipefail
cd "$(dirname "$0")/.."
S=bench/codac
R=${1:-5}
OUT=target/codac-compare
mkdir -p "$OUT"
if [ ! -x codac-venv/bin/python ]; then
  python3 -m venv codac-venv
  codac-venv/bin/pip install -q codac
fi
echo "== Codac: single drone (fb_cf, eps 0.01) and base-only arc (eps 0.05)" >&2
codac-venv/bin/python "$S/sivia_drone.py" --eps 0.01 --modes fb_cf --repeats "$R" --seq-modes --sep-eps \
  --seq-eps --base-eps 0.05 --base3d-eps --mc-steps 0 --scenario "$OUT/scn.json" \
  --json-out "$OUT/codac_single.json" --points-out "$OUT/pts.json" > "$OUT/codac_single.log"
echo "== Codac: four drones (contract, eps 0.05)" >&2
codac-venv/bin/python "$S/coop_drones.py" --eps 0.05 --method contract --scenario "$OUT/coop.json" \
  --json-out "$OUT/codac_coop.json" > "$OUT/codac_coop.log"
echo "== setloc" >&2
cargo run --release -q -p setloc-coop --example bench_cases -- testdata/codac 21 > "$OUT/setloc.json"
python3 bench/ratio.py "$OUT/codac_single.json" "$OUT/codac_coop.json" "$OUT/setloc.json"
