#!/usr/bin/env bash
# The whole CI sequence, runnable locally. `.ci/run` calls this, then scripts/crosscheck.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TERM_COLOR=never
start=$SECONDS
step() { printf '\n== %s (%d s so far)\n' "$*" "$((SECONDS - start))"; }

step "fmt";    cargo fmt --all --check
# The README's two commands, in its order: the quick start's build (dev profile), then the tests,
# which reuse every dependency it built; the step times are the README's cost figures.
step "build (the README's quick start: cargo run -p replan)"; cargo build -p replan --locked
step "test (the README's test command)"; cargo test --workspace --locked
step "target/ after the README's two commands: $(du -sh "${CARGO_TARGET_DIR:-target}" | cut -f1)"
step "clippy"; cargo clippy --workspace --all-targets --locked -- -D warnings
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
