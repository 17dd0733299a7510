#!/usr/bin/env bash
# The findings runs (docs/findings.md): the paper's Tables I-III with ten training seeds per
# DQN cell, 1000 episodes per rule cell
# and 500 per trained model, then the seed-aggregated tables and the paired comparisons.
#
#   scripts/findings.sh [OUT_DIR] [extra `replan sweep` flags...]
#
# OUT_DIR (default runs/findings) gets table1/ table2/ table3/ (sweep folders: rerunning skips
# finished jobs, so an interrupted run continues where it stopped), tableN.{md,tex,csv,json},
# tableN-per-seed.md, tableN-paired.md and times.txt (wall time per table). Trainings go through
# the training cache (REPLAN_CACHE, else ~/.cache/replan): Table III's PER-Q models are Table I's.
# Smoke test (seconds, not the findings; use another OUT_DIR):
#   REPLAN_TRAIN_TIMESTEPS=300 scripts/findings.sh runs/findings-smoke --episodes 3
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-runs/findings}"
[ $# -gt 0 ] && shift
extra=("$@")
if [ -n "${REPLAN_TRAIN_TIMESTEPS:-}" ]; then
  extra+=(--train-timesteps "$REPLAN_TRAIN_TIMESTEPS")
fi
cargo build --locked --release -q -p replan
replan="${CARGO_TARGET_DIR:-target}/release/replan"
mkdir -p "$out"
start=$(date +%s)
: >"$out/times.txt"

# Paired comparisons per table (A,B gives A - B).
pairs_table1="dqn,no-replan dqn,distance-based dqn,stuck-based dqn,time-based dqn,time-with-patience"
pairs_table2="dqn,stuck-based dqn,time-based"
pairs_table3="dqn-per-q,dqn-per-td dqn-per-q,dqn-no-per dqn-per-td,dqn-no-per dqn-per-q,time-based"

# Table III right after Table I: it reuses its 16-pillar models and finishes the DQN questions first.
for t in table1 table3 table2; do
  t0=$(date +%s)
  echo "== $t"
  "$replan" --quiet sweep --experiment "experiments/findings/$t.toml" --out "$out/$t" "${extra[@]}" >"$out/$t.log"
  for f in md tex csv json; do
    "$replan" table "$out/$t" --format "$f" >"$out/$t.$f"
  done
  "$replan" table "$out/$t" --per-seed >"$out/$t-per-seed.md"
  pairs="pairs_$t"
  : >"$out/$t-paired.md"
  for p in ${!pairs}; do
    "$replan" table "$out/$t" --paired "$p" | sed -n '/^### Paired/,$p' >>"$out/$t-paired.md"
    echo >>"$out/$t-paired.md"
  done
  cat "$out/$t.md"
  secs=$(( $(date +%s) - t0 ))
  echo "$t: $secs s" | tee -a "$out/times.txt"
done
echo "findings: wall time $(( $(date +%s) - start )) s; tables in $out/" | tee -a "$out/times.txt"
