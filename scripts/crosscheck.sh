#!/usr/bin/env bash
# Cross-checks against the original's reference data in ../shared/when2replan:
#   1. the built-in pillar maps equal the original PGMs cell by cell (and every other map loads);
#   2. every pretrained SB3 model loads and gives the expected Q-values (tolerance 1e-4);
#   3. the committed golden table regenerates byte for byte (scripts/golden.sh check);
#   4. rng = "numpy": PCG64, SeedSequence, MT19937 and the Generator methods against NumPy's
#      vectors, and the original's accepted scenarios of seeds 0-199 on 9, 16 and 25 pillars.
#   5. every shipped Nav2 behaviour tree in ../shared/nav2-bt imports, and the distance tree
#      gives the same episodes byte for byte as nav2-distance:distance=1.0.
# The data is the original project's when2replan repository (its maps, scenario files, SB3
# models and NumPy test vectors, see docs/original-behaviour.md) and Nav2's shipped behaviour
# trees; a clone of this repository does not have it. Location:
# the first argument, else $REPLAN_SHARED, else ../shared. Where it is absent every check is
# skipped with one line saying so (exit 0), so a user's clone passes its own CI; a partial
# copy (some files missing) fails.
# Usage: scripts/crosscheck.sh [DATA_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
shared="${1:-${REPLAN_SHARED:-../shared}}"
if [ ! -d "$shared/when2replan" ] && [ ! -d "$shared/nav2-bt" ]; then
  echo "crosscheck: skipped: no reference data at $shared (when2replan/ and nav2-bt/: the original project's maps, models and NumPy vectors, and Nav2's shipped trees; give DATA_DIR or set REPLAN_SHARED)"
  exit 0
fi
if [ ! -d "$shared/when2replan/maps" ] || [ ! -f "$shared/when2replan/expected-q-values.json" ]; then
  echo "crosscheck: reference data incomplete under $shared/when2replan (maps/ or expected-q-values.json missing)" >&2
  exit 1
fi
shared="$(cd "$shared" && pwd)"
# Cargo profile of the checks (REPLAN_CARGO_PROFILE, default release); .ci/run takes dev, which
# reuses the README's test build instead of compiling everything a second time.
profile="${REPLAN_CARGO_PROFILE:-release}"
profile_dir=$([ "$profile" = dev ] && echo debug || echo "$profile")
replan="${CARGO_TARGET_DIR:-target}/$profile_dir/replan"
# The cross-check examples, built together: one build with the workspace's dev-dependency
# features, which is the README's `cargo test --workspace` build (so a no-op after it), where
# `cargo run -p PKG --example` would resolve each package alone and compile its tree again.
cargo build --locked --profile "$profile" -q --workspace --examples
example() { local name="$1"; shift; "${CARGO_TARGET_DIR:-target}/$profile_dir/examples/$name" "$@"; }
echo "== maps (cell by cell)"
example crosscheck_maps "$shared"
echo "== pretrained models (Q-values)"
example crosscheck_models "$shared"
echo "== NumPy streams and the original's scenarios (rng = numpy)"
example crosscheck_numpy "$shared"
if [ -x scripts/golden.sh ]; then
  echo "== golden table"
  scripts/golden.sh check "$shared"
fi
# -- Nav2 behaviour trees (issue 13) --
if [ ! -d "$shared/nav2-bt" ] || ! ls "$shared/nav2-bt"/*.xml >/dev/null 2>&1; then
  echo "crosscheck: Nav2 trees not found under $shared/nav2-bt" >&2
  exit 1
fi
echo "== Nav2 behaviour trees (import)"
example crosscheck_bt "$shared/nav2-bt"
echo "== Nav2 distance tree = nav2-distance:distance=1.0 (episodes.csv byte for byte, strategy column aside)"
cargo build --locked --profile "$profile" -q -p replan
bt_tmp="$(mktemp -d)"
trap 'rm -rf "$bt_tmp"' EXIT
for s in "bt:$shared/nav2-bt/navigate_w_replanning_distance.xml" "nav2-distance:distance=1.0"; do
  tag="${s%%:*}"
  "$replan" --quiet eval --map 16 --episodes 30 --strategy "$s" --out "$bt_tmp/$tag" >/dev/null
  cut -d, -f1-4,6- "$bt_tmp/$tag/episodes.csv" > "$bt_tmp/$tag.csv"
done
cmp "$bt_tmp/bt.csv" "$bt_tmp/nav2-distance.csv"
echo "   30 episodes identical"
# -- end Nav2 behaviour trees --
echo "crosscheck: all checks passed"
