#!/usr/bin/env bash
# Hindsight oracle (docs/results.md, "Hindsight oracle"): every rule, the original's DQN of each
# map and the oracle (continued by time-based) on 9, 16 and 25 pillars over the same seeds, with
# the replanning metrics, then paired differences oracle - time-based and oracle - dqn; and the
# cost of counterfactual replay (100 episodes of 16 pillars, H = 50) against plain evaluation.
# Usage: scripts/oracle-results.sh [SHARED_DIR] [EPISODES] (defaults ../shared, 300).
set -euo pipefail
cd "$(dirname "$0")/.."
shared="${1:-../shared}"
episodes="${2:-300}"
models="$shared/when2replan/trained_model/DijkstraxDWA"
if [ ! -f "$models/25pillar.zip" ]; then
  echo "oracle-results: the original's models not found under $models" >&2
  exit 1
fi
cargo build --locked --release -q -p replan
bin=target/release/replan
for m in 9 16 25; do
  out="runs/oracle-$m-n$episodes"
  if [ ! -f "$out/summary.csv" ]; then
    $bin --quiet eval --map "$m" --strategy all,dqn,oracle --model "$models/${m}pillar.zip" \
      --episodes "$episodes" --replan-metrics --out "$out" --force
  fi
  $bin table "$out"
  $bin table "$out" --paired time-based,oracle:continue=time-based
  $bin table "$out" --paired dqn,oracle:continue=time-based
done
# Cost: CPU seconds (user + sys) of the same 100 episodes, plain and counterfactual, one thread.
cpu() { /usr/bin/time -f "%U %S" "$@" 2>&1 >/dev/null | tail -1 | awk '{print $1 + $2}'; }
plain=$(cpu $bin --quiet --threads 1 eval --map 16 --strategy time-based --episodes 100 \
  --out runs/oracle-cost-plain --force)
cf=$(cpu $bin --quiet --threads 1 counterfactual --map 16 --strategy time-based --episodes 100 \
  --horizon 50 --out runs/oracle-cost-cf --force)
echo "cost: plain eval $plain s CPU, counterfactual (H = 50) $cf s CPU, ratio $(echo "$cf / $plain" | bc -l | cut -c1-5)"
