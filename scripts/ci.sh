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
# The CLI and the wheel resolve shared dependencies with equal features through the generated
# crates/workspace-hack (dev-only tools are left out, .config/hakari.toml says why, so
# `cargo hakari verify` does not apply; crates/replan-py/check_features.py checks the two builds);
# a dependency change that is not regenerated fails here.
step "workspace-hack up to date (cargo hakari)"
command -v cargo-hakari >/dev/null || cargo install -q --locked cargo-hakari --version 0.9.39
cargo hakari generate --diff
cargo hakari manage-deps --dry-run 2>&1 | grep -q "no operations to perform"
echo "ci.sh: all checks passed"
