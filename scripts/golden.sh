#!/usr/bin/env bash
# CI regression of the results table: the golden experiment (experiments/golden/golden.toml:
# 16 pillars, Dijkstra + DWA, 20 episodes, the five rule strategies and the original's
# pretrained 16-pillar DQN) regenerated and compared byte for byte with the committed table.
#
#   scripts/golden.sh check  SHARED_DIR   fails (exit 1) on any difference, printing the diff
#   scripts/golden.sh update SHARED_DIR   rewrites experiments/golden/table.md (then commit it)
#
# SHARED_DIR holds when2replan/ (the original's models); it is what ${SHARED} in golden.toml
# stands for. Builds the binary first, in the profile REPLAN_CARGO_PROFILE names (default release;
# CARGO_TARGET_DIR is honoured).
set -euo pipefail
cd "$(dirname "$0")/.."
mode="${1:-}"
shared="${2:-}"
if [ "$mode" != check ] && [ "$mode" != update ] || [ -z "$shared" ]; then
  echo "usage: scripts/golden.sh check|update SHARED_DIR" >&2
  exit 2
fi
if [ ! -f "$shared/when2replan/trained_model/DijkstraxDWA/16pillar.zip" ]; then
  echo "golden: $shared/when2replan/trained_model/DijkstraxDWA/16pillar.zip not found" >&2
  exit 1
fi
shared="$(cd "$shared" && pwd)"
committed=experiments/golden/table.md
profile="${REPLAN_CARGO_PROFILE:-release}"
cargo build --locked --profile "$profile" -q -p replan
replan="${CARGO_TARGET_DIR:-target}/$([ "$profile" = dev ] && echo debug || echo "$profile")/replan"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
start=$(date +%s.%N)
if ! "$replan" --quiet sweep --experiment experiments/golden/golden.toml --out "$tmp/golden" \
    --shared "$shared" >"$tmp/sweep.log" 2>&1; then
  cat "$tmp/sweep.log" >&2
  echo "golden: the sweep failed" >&2
  exit 1
fi
"$replan" table "$tmp/golden" >"$tmp/table.md"
secs=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }')
if [ "$mode" = update ]; then
  cp "$tmp/table.md" "$committed"
  echo "golden: wrote $committed (${secs} s); review and commit it"
  exit 0
fi
if ! diff -u "$committed" "$tmp/table.md"; then
  echo "golden: the table differs from $committed (above: - committed, + now)." >&2
  echo "golden: if the change is intended, run: scripts/golden.sh update $shared" >&2
  exit 1
fi
echo "golden: table identical to $committed (${secs} s)"
