#!/usr/bin/env bash
# Regenerates docs/results.md's section "Paper scenarios (--rng numpy)": Table I's rule rows and
# the original's pretrained DQN models on the original's own scenarios (--rng numpy, seeds 0-99),
# the count of paper values matched exactly, and (LONG=1) the long-run table: every rule cell over
# 1000 episodes with ChaCha seeds and with the original's seeds 0-999.
# Usage: scripts/results-numpy.sh [SHARED_DIR] (default ../shared); LONG=1 adds the long runs
# (~2 x 15 000 episodes). Splices the tables between the markers of docs/results.md.
set -euo pipefail
cd "$(dirname "$0")/.."
shared="$(cd "${1:-../shared}" && pwd)"
models="$shared/when2replan/trained_model/DijkstraxDWA"
[ -d "$models" ] || { echo "results-numpy: $models not found" >&2; exit 1; }
cargo build --locked --release -q -p replan
replan="${CARGO_TARGET_DIR:-target}/release/replan"
out=runs/results-numpy
mkdir -p "$out" docs/results
$replan eval --quiet --map 9,16,25 --strategy all --episodes 100 --rng numpy --out $out/table1-rules --force >/dev/null
# The paper's 16- and 25-pillar stuck-based rows match a 5 s stuck threshold (docs/results.md).
$replan eval --quiet --map 9,16,25 --strategy stuck-based:stuck_time=5 --episodes 100 --rng numpy --out $out/table1-stuck5 --force >/dev/null
for m in 9 16 25; do
  $replan eval --quiet --map $m --strategy dqn --model "$models/${m}pillar.zip" --episodes 100 --rng numpy \
    --out $out/orig-m$m --force >/dev/null
done
$replan compare --paper 1 $out/table1-rules > docs/results/table1-numpy.md
$replan compare --paper 1 $out/table1-stuck5 > docs/results/table1-stuck5-numpy.md
$replan compare --paper 1 $out/orig-m9 $out/orig-m16 $out/orig-m25 > docs/results/table1-dqn-numpy.md
if [ "${LONG:-0}" = 1 ]; then
  for rng in chacha numpy; do
    $replan eval --quiet --map 9,16,25 --strategy all --episodes 1000 --rng $rng --out $out/long-$rng --force >/dev/null
  done
fi
python3 scripts/numpy_tables.py "$out"
echo "results-numpy: docs/results.md updated"
