#!/usr/bin/env bash
# CI of the Python package, run by .ci/run after scripts/crosscheck.sh so that it reuses what is
# built: the `replan` CLI and its dependencies in the profile REPLAN_CARGO_PROFILE names (default
# release; .ci/run takes dev, the README's test build; the wheel build resolves every shared
# dependency with the CLI's features, checked first), and ci.sh's clippy artifacts.
# Then the wheel built and installed the way users install it (pip install ./crates/replan-py)
# into a fresh venv, and the pytest suite, which compares with the release CLI.
set -euo pipefail
cd "$(dirname "$0")/../.."
export CARGO_TERM_COLOR=never
target="${CARGO_TARGET_DIR:-target}"
profile="${REPLAN_CARGO_PROFILE:-release}"
bin="$target/$([ "$profile" = dev ] && echo debug || echo "$profile")/replan"
venv="$target/py-ci-venv"
start=$SECONDS
step() { printf '\n== %s (%d s so far)\n' "$*" "$((SECONDS - start))"; }

step "python: the wheel and the CLI resolve shared dependencies alike"
python3 crates/replan-py/check_features.py
step "python: clippy with the pyo3 module (the workspace's features plus replan-py/python)"
cargo clippy --workspace --all-targets --features replan-py/python --locked -- -D warnings
step "python: venv and build tools"
python3 -m venv --clear "$venv"
export PATH="$(cd "$venv" && pwd)/bin:$PATH"   # maturin's PEP 517 hook runs `maturin` from PATH
pip install -q maturin gymnasium numpy pytest onnx onnxruntime   # onnx, onnxruntime: test_onnx.py
step "python: the $profile CLI (built by crosscheck.sh; pytest compares with it)"
cargo build --locked --profile "$profile" -q -p replan
step "python: pip install ./crates/replan-py ($profile profile)"
MATURIN_PEP517_ARGS="--locked --profile $profile" pip install -q --no-build-isolation ./crates/replan-py
step "python: pytest"
set +e
REPLAN_BIN="$bin" python -m pytest -q -p no:cacheprovider crates/replan-py/tests/python
rc=$?
set -e
if [ "$rc" -eq 5 ]; then
  echo "python: pytest collected no tests (exit 5); the suite is missing" >&2
  exit 1
fi
echo "python: done in $((SECONDS - start)) s (exit $rc)"
exit "$rc"
