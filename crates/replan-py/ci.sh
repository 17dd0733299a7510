#!/usr/bin/env bash
# CI of the Python package (called by .ci/run): clippy with the pyo3 module on, then the wheel
# built and installed the way users install it (pip install ./crates/replan-py) into a fresh
# venv, then the pytest suite, which compares with the release `replan` CLI.
set -euo pipefail
cd "$(dirname "$0")/../.."
export CARGO_TERM_COLOR=never
target="${CARGO_TARGET_DIR:-target}"
venv="$target/py-ci-venv"
step() { printf '\n== %s\n' "$*"; }

step "python: clippy with the pyo3 module"
cargo clippy -p replan-py --all-targets --features python --locked -- -D warnings
step "python: venv and build tools"
python3 -m venv --clear "$venv"
"$venv/bin/pip" install -q maturin gymnasium numpy pytest
step "python: pip install ./crates/replan-py"
cargo build --locked --release -q -p replan
MATURIN_PEP517_ARGS="--locked" "$venv/bin/pip" install -q --no-build-isolation ./crates/replan-py
step "python: pytest"
set +e
REPLAN_BIN="$target/release/replan" "$venv/bin/python" -m pytest -q -p no:cacheprovider crates/replan-py/tests/python
rc=$?
set -e
if [ "$rc" -eq 5 ]; then
  echo "python: pytest collected no tests (exit 5); the suite is missing" >&2
  exit 1
fi
exit "$rc"
