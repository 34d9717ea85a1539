#!/usr/bin/env bash
# How much could cooperation narrow the MILUV boxes? Replays the included run
# * with each inter-drone range applied around the neighbour's *true* position (the motion
#   capture: a point, ORACLE=0, or a box w m wide around it, ORACLE=w): no way of exchanging
#   neighbour information can give more than a perfectly known neighbour (oracle.patch);
# * with the set-shaped tracker (sets.patch): each drone's feasible set paved at each range
#   correction (cells of 0.4 m in x, y, at most 16 kept, SETLOC_CELLS=n for more) and the
#   inter-drone ranges applied around the union of the neighbour's cells;
#   SETLOC_MILUV_BOXES=1 gives back the one-box tracker of the product.
# Evaluation only: the patches are applied to a throw-away worktree (target/miluv-oracle),
# never to the product, whose estimators never see the truth. Prints the mean box widths
# (x × y, m), containment and real-time factor, causal and with the 2 s smoother. Builds two
# copies (several minutes cold).
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$PWD
wt=$root/target/miluv-oracle
run=$root/data/miluv/cirObstacles_3_random_0
out=$(mktemp -d)
git worktree remove --force "$wt" 2>/dev/null || rm -rf "$wt"
git worktree add --detach "$wt" HEAD > /dev/null
trap 'git -C "$root" worktree remove --force "$wt"; rm -rf "$out"' EXIT
for patch in oracle sets; do
  git -C "$wt" checkout -q -- . && git -C "$wt" clean -qfd
  git -C "$wt" apply "$root/bench/miluv_oracle/$patch.patch"
  cargo build --release -q --manifest-path "$wt/Cargo.toml" -p setloc \
    --target-dir "$root/target/miluv-oracle-target"
  cp "$root/target/miluv-oracle-target/release/setloc" "$out/$patch"
done
row() { # name, binary, env, flags
  local name=$1 bin=$2 envs=$3; shift 3
  env $envs "$out/$bin" replay "$run" --quiet --out "$out/r" "$@" > /dev/null
  python3 - "$name" "$out/r/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[2]))
cells = "  ".join(f"{r['robot']} {r['mean_width_x']:.2f} x {r['mean_width_y']:.2f} ({100 * r['containment']:.0f} %)" for r in s["robots"])
print(f"{sys.argv[1]:<26} {cells}  {s['real_time_factor']:.0f}x")
PY
}
for lag in none 2; do
  extra=(); [ $lag = none ] || extra=(--lag "$lag")
  echo "lag: $lag"
  row "alone" oracle "" --no-coop "${extra[@]}"
  row "cooperation" oracle "" "${extra[@]}"
  for w in 0 0.5 1 2 3; do
    row "oracle neighbours, $w m" oracle "ORACLE=$w" "${extra[@]}"
  done
  row "sets, alone" sets "" --no-coop "${extra[@]}"
  row "sets, cooperation" sets "" "${extra[@]}"
done
