#!/usr/bin/env bash
# The whole CI sequence, runnable locally. `.ci/run` calls this, then scripts/crosscheck.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TERM_COLOR=never
step() { printf '\n== %s\n' "$*"; }

step "fmt";    cargo fmt --all --check
step "clippy"; cargo clippy --workspace --all-targets --locked -- -D warnings
step "test";   cargo test --workspace --locked
step "doc";    RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps --locked
step "crate dependencies point down"; python3 scripts/check_deps.py
echo "ci.sh: all checks passed"
