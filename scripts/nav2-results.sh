#!/usr/bin/env bash
# Nav2 triggers (docs/results.md, "Nav2 triggers"): the 1000-episode comparison of
# experiments/nav2/triggers.toml, paired against time-based and the DQN, then the tuning of
# PathExpiringTimer's seconds on 9, 16 and 25 pillars; scripts/nav2_tables.py splices the tables.
# Usage: scripts/nav2-results.sh [SHARED_DIR] [TUNE_EPISODES] (defaults ../shared, 200).
# Reruns resume (sweep folders under runs/).
set -euo pipefail
cd "$(dirname "$0")/.."
shared="${1:-../shared}"
tune_episodes="${2:-200}"
if [ ! -f "$shared/when2replan/trained_model/DijkstraxDWA/25pillar.zip" ]; then
  echo "nav2-results: the original's model not found under $shared/when2replan" >&2
  exit 1
fi
cargo build --locked --release -q -p replan
bin=target/release/replan
$bin --quiet sweep --experiment experiments/nav2/triggers.toml --shared "$shared" --out runs/nav2-triggers
$bin --quiet tune --strategy nav2-path-expiring --param seconds=2:30:2 --map 9,16,25 \
  --episodes "$tune_episodes" --out runs/nav2-tune-expiring
python3 scripts/nav2_tables.py "$bin"
echo "nav2-results: docs/results.md updated"
