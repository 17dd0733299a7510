#!/usr/bin/env bash
# The information ladder (docs/findings.md, "The ladder"): every rule, the hindsight oracle and
# the three lookahead rungs over the same seeds (truth, visible and tracked continued by
# time-based, as the oracle, so they differ only in what they know; and the tracked rung at its
# deployable default, continued by no-replan), on
# 9, 16 and 25 pillars with Dijkstra + DWA and on 16 pillars with the other planner pairs; then
# scripts/ladder_summary.py prints the ladder (SR, CR, SGT, NR/ep, paired difference with the
# best rule, headroom share, decision cost).
# Usage: scripts/ladder.sh [RUN_DIR] [EPISODES] [PAIR_EPISODES] [EXTRA_STRATEGIES]
#   defaults runs/ladder, 1000, 500, none. Resumable: a finished folder is not run again.
set -euo pipefail
cd "$(dirname "$0")/.."
run="${1:-runs/ladder}"
episodes="${2:-1000}"
pair_episodes="${3:-500}"
extra="${4:-}"
rungs="lookahead:belief=truth,lookahead:belief=visible,lookahead:belief=tracked:continue=time-based,lookahead:belief=tracked"
strategies="all,oracle,$rungs${extra:+,$extra}"
cargo build --locked --release -q -p replan
bin=target/release/replan
mkdir -p "$run"
cell() { # OUT EPISODES ARGS...
  local out="$1" n="$2"
  shift 2
  if [ ! -f "$out/summary.csv" ]; then
    $bin --quiet eval "$@" --strategy "$strategies" --episodes "$n" --out "$out" --force
  fi
}
for m in 9 16 25; do
  cell "$run/dwa-$m" "$episodes" --map "$m"
done
cell "$run/mpc-16" "$pair_episodes" --map 16 --local mpc
cell "$run/prm-16" "$pair_episodes" --map 16 --global prm
cell "$run/rrt-16" "$pair_episodes" --map 16 --global rrt-star
python3 scripts/ladder_summary.py "$run"
