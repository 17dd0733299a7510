#!/usr/bin/env bash
# Reproduces the paper's Tables I-III unshortened: every DQN training (100k transitions, 20
# envs, the paper's settings) and every 100-episode evaluation, with `replan sweep`, then writes
# the three tables (Markdown and LaTeX) with `replan table`.
#
#   scripts/reproduce-paper.sh [OUT_DIR] [extra `replan sweep` flags...]
#
# OUT_DIR (default runs/paper) gets table1/ table2/ table3/ (sweep folders: rerunning skips
# finished jobs, so an interrupted run continues where it stopped) and table{1,2,3}.{md,tex}.
# Smoke test (seconds, not the paper's numbers; use another OUT_DIR):
#   REPLAN_TRAIN_TIMESTEPS=300 scripts/reproduce-paper.sh runs/paper-smoke --episodes 2
# REPLAN_TRAIN_TIMESTEPS=N shortens every training to N transitions (passed as --train-timesteps).
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-runs/paper}"
[ $# -gt 0 ] && shift
extra=("$@")
if [ -n "${REPLAN_TRAIN_TIMESTEPS:-}" ]; then
  extra+=(--train-timesteps "$REPLAN_TRAIN_TIMESTEPS")
fi
cargo build --locked --release -q -p replan
replan="${CARGO_TARGET_DIR:-target}/release/replan"
mkdir -p "$out"
start=$(date +%s)
for t in table1 table2 table3; do
  t0=$(date +%s)
  echo "== $t"
  "$replan" --quiet sweep --experiment "experiments/paper/$t.toml" --out "$out/$t" "${extra[@]}" >"$out/$t.log"
  "$replan" table "$out/$t" >"$out/$t.md"
  "$replan" table "$out/$t" --format tex >"$out/$t.tex"
  cat "$out/$t.md"
  echo "$t: $(( $(date +%s) - t0 )) s (log: $out/$t.log)"
done
echo "reproduce-paper: all three tables in $out/ (wall time $(( $(date +%s) - start )) s)"
