#!/usr/bin/env bash
# Instructions of one HC4 contraction of the ring x² + y² ∈ [1, 1.01] (the engine benchmark's
# case), on the hardware rounding back-end (counted by single-stepping in gdb: valgrind cannot
# run AVX-512) and on the portable one (callgrind). Needs gdb and valgrind.
# Usage: bash bench/count_ring_instructions.sh
set -euo pipefail
cd "$(dirname "$0")/.."
for tool in gdb valgrind; do
    command -v "$tool" >/dev/null || { echo "error: $tool not found (apt-get install $tool)" >&2; exit 1; }
done
cargo build --release -q -p setloc-model --example perf_solve
target="${CARGO_TARGET_DIR:-target}"
bin="$target/release/examples/perf_solve"
# (perf_solve loads a scenario first; the ring modes do not use it.)
scenario=testdata/codac/scenario.json
[ -f "$scenario" ] || { echo "error: $scenario not found (perf_solve needs a scenario file)" >&2; exit 1; }
if grep -qw avx512f /proc/cpuinfo; then
    # The HC4 job's AVX-512 entry point: the one of the back-end's entry points that the ring
    # mode calls (the others are never hit, and leave an empty trace).
    found=0
    for addr in $(nm "$bin" | grep 'Avx5123run5entry' | awk '{print $1}'); do
        out=$(mktemp)
        TRACE_FUNC=$addr TRACE_SKIP=3 TRACE_OUT=$out timeout 300 \
            gdb -batch -x bench/gdb_count.py --args "$bin" "$scenario" ring 10 >/dev/null 2>&1 || true
        if [ -s "$out" ]; then
            echo "hardware rounding: $(tail -1 "$out" | awk '{print $2}') instructions per contraction"
            found=1
        fi
        rm -f "$out"
    done
    [ "$found" = 1 ] || echo "hardware rounding: no AVX-512 entry point was hit (gdb failed, or the binary changed)" >&2
else
    echo "hardware rounding: this CPU has no AVX-512F"
fi
count() {
    valgrind --tool=callgrind --callgrind-out-file=/dev/null "$bin" "$scenario" ringport "$1" 2>&1 \
        | awk '/refs:/ {gsub(",", "", $NF); print $NF}'
}
# The difference of two runs removes start-up and scenario loading.
a=$(count 1) b=$(count 100001)
echo "portable rounding: $(( (b - a) / 100000 )) instructions per contraction (loop included)"
