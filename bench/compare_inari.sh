#!/usr/bin/env bash
# setloc's tape HC4 beside a hand-written HC4 over inari's intervals, in one run: one contraction
# of the ring x² + y² ∈ [1, 1.01] on x = [0.5, 1.5], y = [-0.2, 0.3], box copy excluded.
# setloc is timed by the main workspace's own bench (crates/ctc/benches/engine.rs, normal flags,
# no RUSTFLAGS); inari by bench/inari-ring (a standalone package: inari needs
# RUSTFLAGS=-Ctarget-cpu=haswell or newer, which the workspace and CI must never use).
# The two alternate A B A B for ROUNDS rounds, and the ratio is taken within each round: this
# machine's speed swings too much for times from different runs to be compared.
# Usage: bash bench/compare_inari.sh [ROUNDS]     (default 3; from anywhere)
# Env: MAIN_TARGET (default: the workspace's target/), INARI_TARGET (default bench/inari-ring/target),
#      CRITERION_ARGS (default "--warm-up-time 1 --measurement-time 3").
set -euo pipefail
cd "$(dirname "$0")/.."
N=${1:-3}
MAIN_TARGET=${MAIN_TARGET:-$PWD/target}
INARI_TARGET=${INARI_TARGET:-$PWD/bench/inari-ring/target}
read -r -a CARGS <<< "${CRITERION_ARGS:---warm-up-time 1 --measurement-time 3}"
OUT="$MAIN_TARGET/inari-compare"
die() { echo "compare_inari.sh: $*" >&2; exit 1; }
command -v cargo > /dev/null || die "cargo not found (install Rust, e.g. with rustup)"
[[ $N =~ ^[1-9][0-9]*$ ]] || die "ROUNDS must be a positive integer, not '$N'"
mkdir -p "$OUT"

# A: the main workspace, with whatever flags it normally has (none from the environment).
setloc() {
  env -u RUSTFLAGS -u CARGO_ENCODED_RUSTFLAGS -u CARGO_BUILD_RUSTFLAGS CARGO_TARGET_DIR="$MAIN_TARGET" \
    cargo bench -q -p setloc-ctc --bench engine "$@"
}
# B: the inari package, native CPU.
inari() {
  env -u CARGO_ENCODED_RUSTFLAGS -u CARGO_BUILD_RUSTFLAGS RUSTFLAGS="-Ctarget-cpu=native" \
    CARGO_TARGET_DIR="$INARI_TARGET" cargo bench -q --manifest-path bench/inari-ring/Cargo.toml --bench ring "$@"
}

echo "== building setloc's bench (target $MAIN_TARGET)" >&2
setloc --no-run > "$OUT/build-setloc.log" 2>&1 || { tail -n 30 "$OUT/build-setloc.log" >&2; die "building setloc-ctc's bench failed (log: $OUT/build-setloc.log)"; }
echo "== building inari's bench (target $INARI_TARGET, -Ctarget-cpu=native)" >&2
inari --no-run > "$OUT/build-inari.log" 2>&1 || { tail -n 30 "$OUT/build-inari.log" >&2; die "building bench/inari-ring failed (log: $OUT/build-inari.log)"; }

for r in $(seq 1 "$N"); do
  echo "== round $r/$N: setloc" >&2
  setloc -- "box copy excluded" "${CARGS[@]}" > "$OUT/setloc-$r.log" 2>&1 || { tail -n 30 "$OUT/setloc-$r.log" >&2; die "setloc's bench failed"; }
  echo "== round $r/$N: inari" >&2
  inari -- "${CARGS[@]}" > "$OUT/inari-$r.log" 2>&1 || { tail -n 30 "$OUT/inari-$r.log" >&2; die "inari's bench failed"; }
done

# Criterion's median estimate (the middle of "time: [lo mid hi]") of each bench in a log, in ns,
# as "name<TAB>ns" lines; a name too long for criterion's column is on the line before.
medians() {
  awk '
    function ns(v, u) { return u == "ps" ? v / 1000 : u == "ns" ? v : u == "µs" || u == "us" ? v * 1e3 : u == "ms" ? v * 1e6 : v * 1e9 }
    /time:/ {
      line = $0; sub(/[ \t]*time:.*/, "", line); if (line != "") name = line
      m = $0; sub(/.*\[/, "", m); split(m, f, " ")
      printf "%s\t%.4f\n", name, ns(f[3], f[4]); next
    }
    /^[^ \t]/ { name = $0 }
  ' "$1"
}
pick() { awk -F'\t' -v k="$2" '$1 == k { print $2; exit }' <(medians "$1"); }

grep -h "rounding back-end" "$OUT/setloc-1.log" | head -n 1 || true
echo "one HC4 contraction of the ring, box copy excluded; criterion medians in ns"
printf '%-6s %12s %12s %14s %12s %16s\n' round setloc inari setloc/inari "setloc port." "port./inari"
ratios=()
for r in $(seq 1 "$N"); do
  s=$(pick "$OUT/setloc-$r.log" "hc4 ring, box copy excluded (one contraction)")
  p=$(pick "$OUT/setloc-$r.log" "hc4 ring, portable rounding, box copy excluded (one contraction)")
  i=$(pick "$OUT/inari-$r.log" "inari hc4 ring, box copy excluded (one contraction)")
  [ -n "$s" ] && [ -n "$i" ] || die "no criterion 'time:' line found in $OUT/setloc-$r.log or $OUT/inari-$r.log"
  q=$(awk -v a="$s" -v b="$i" 'BEGIN { printf "%.3f", a / b }')
  qp=$(awk -v a="${p:-nan}" -v b="$i" 'BEGIN { printf "%.3f", a / b }')
  ratios+=("$q")
  printf '%-6s %12.3f %12.3f %14s %12.3f %16s\n' "$r" "$s" "$i" "$q" "${p:-nan}" "$qp"
done
printf '%s\n' "${ratios[@]}" | sort -g | awk '{ v[NR] = $1 } END { m = NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2
  printf "median setloc/inari over %d rounds: %.3f (> 1: setloc slower)\n", NR, m }'
