#!/usr/bin/env bash
# A learnability ceiling (docs/learnability.md): how well the observation (alone, and with the
# last 3 observations) predicts the decisions of the hindsight oracle and of the lookahead rungs
# belief=visible and belief=tracked on held-out seeds, with an MLP of the DQN's shape, and the
# success rate of that MLP used as a trigger (`--strategy dqn`) beside time-based and the teacher.
#
#   scripts/learnability.sh [REPLAN_BINARY] [OUT_DIR] [N_TRAIN] [N_TEST] [learnability.py flags]
#
# Defaults: target/release/replan (built if missing), runs/learnability, 200 training episodes
# (seeds 1000..) and 100 test episodes (seeds 2000..) per teacher; map 16, dijkstra + dwa, one
# thread throughout. Needs numpy: if python3 lacks it, a venv is made under /tmp
# (REPLAN_LEARN_VENV) with a pinned numpy. Prints the Markdown table; OUT_DIR gets table.md,
# results.json, the datasets, the models and the eval folders (reused on a rerun: delete
# OUT_DIR, or pass --fresh, to recompute). With the defaults: about 12 CPU minutes, 17 min
# wall on a loaded 2-core host.
set -euo pipefail
cd "$(dirname "$0")/.."
bin="${1:-target/release/replan}"
out="${2:-runs/learnability}"
n_train="${3:-200}"
n_test="${4:-100}"
[ $# -gt 4 ] && shift 4 || shift $#
if [ "$bin" = target/release/replan ] && [ ! -x "$bin" ]; then
  cargo build --locked --release -q -p replan
fi
[ -x "$bin" ] || { echo "learnability: no replan binary at $bin" >&2; exit 1; }
# numpy on one thread: deterministic sums, and the CPU budget of one core.
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1 PYTHONHASHSEED=0
py=python3
if ! python3 -c "import numpy" 2>/dev/null; then
  venv="${REPLAN_LEARN_VENV:-/tmp/replan-learn-venv}"
  if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c "import numpy" 2>/dev/null; then
    python3 -m venv "$venv"
    "$venv/bin/pip" install -q "numpy==2.4.6"
  fi
  py="$venv/bin/python"
fi
start=$(date +%s)
"$py" scripts/learnability.py --bin "$bin" --out "$out" --train "$n_train" --test "$n_test" "$@"
echo "learnability: wall $(( $(date +%s) - start )) s" >&2
