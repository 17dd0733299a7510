#!/usr/bin/env bash
# Regenerates the measured tables of docs/results.md (Table I rule rows; the original's DQN
# models; DQN models trained here) and splices them between the markers of docs/results.md.
# Usage: scripts/results.sh [SHARED_DIR] (default ../shared). Wall time on a quiet 2-core
# machine: ~1.5 min of evaluation plus ~2 min per training (3 trainings).
set -euo pipefail
cd "$(dirname "$0")/.."
shared="$(cd "${1:-../shared}" && pwd)"
models="$shared/when2replan/trained_model/DijkstraxDWA"
[ -d "$models" ] || { echo "results: $models not found" >&2; exit 1; }
cargo build --locked --release -q -p replan
replan="${CARGO_TARGET_DIR:-target}/release/replan"
out=runs/results
mkdir -p "$out" docs/results
$replan eval --quiet --map 9,16,25 --strategy all --episodes 100 --seed 0 --out $out/table1-rules --force >/dev/null
for m in 9 16 25; do
  $replan eval --quiet --map $m --strategy dqn --model "$models/${m}pillar.zip" --episodes 100 --seed 0 \
    --out $out/orig-m$m --force >/dev/null
  if [ ! -f $out/train-m$m/model.safetensors ] || [ "${RETRAIN:-0}" = 1 ]; then
    $replan train --quiet --map $m --seed 0 --timesteps 100000 --out $out/train-m$m --force
  fi
  $replan eval --quiet --map $m --strategy dqn --model $out/train-m$m/model.safetensors --episodes 100 --seed 0 \
    --out $out/ours-m$m --force >/dev/null
done
$replan compare --paper 1 $out/table1-rules > docs/results/table1-rules.md
$replan compare --paper 1 $out/orig-m9 $out/orig-m16 $out/orig-m25 > docs/results/table1-dqn-original.md
$replan compare --paper 1 $out/ours-m9 $out/ours-m16 $out/ours-m25 > docs/results/table1-dqn-ours.md
python3 - <<'PY'
import re
p = "docs/results.md"
s = open(p).read()
for name in ["table1-rules", "table1-dqn-original", "table1-dqn-ours"]:
    body = open(f"docs/results/{name}.md").read().strip()
    s = re.sub(rf"(<!-- BEGIN {name} -->\n).*?(\n<!-- END {name} -->)", lambda m: m.group(1) + body + m.group(2), s, flags=re.S)
open(p, "w").write(s)
PY
echo "results: docs/results.md updated"
