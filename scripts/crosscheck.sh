#!/usr/bin/env bash
# Cross-checks against the original's reference data in ../shared/when2replan:
#   1. the built-in pillar maps equal the original PGMs cell by cell (and every other map loads);
#   2. every pretrained SB3 model loads and gives the expected Q-values (tolerance 1e-4);
#   3. the committed golden table regenerates byte for byte (scripts/golden.sh check);
#   4. rng = "numpy": PCG64, SeedSequence, MT19937 and the Generator methods against NumPy's
#      vectors, and the original's accepted scenarios of seeds 0-199 on 9, 16 and 25 pillars.
# Fails when the data is missing. Usage: scripts/crosscheck.sh [SHARED_DIR] (default ../shared).
set -euo pipefail
cd "$(dirname "$0")/.."
shared="${1:-../shared}"
if [ ! -d "$shared/when2replan/maps" ] || [ ! -f "$shared/when2replan/expected-q-values.json" ]; then
  echo "crosscheck: reference data not found under $shared/when2replan" >&2
  exit 1
fi
shared="$(cd "$shared" && pwd)"
echo "== maps (cell by cell)"
cargo run --locked --release -q -p nav-world --example crosscheck_maps -- "$shared"
echo "== pretrained models (Q-values)"
cargo run --locked --release -q -p replan-dqn --example crosscheck_models -- "$shared"
echo "== NumPy streams and the original's scenarios (rng = numpy)"
cargo run --locked --release -q -p replan-pomdp --example crosscheck_numpy -- "$shared"
if [ -x scripts/golden.sh ]; then
  echo "== golden table"
  scripts/golden.sh check "$shared"
fi
echo "crosscheck: all checks passed"
