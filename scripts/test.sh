#!/usr/bin/env bash
# Every test and check of the project: formatting, lints, the no_std build, Rust tests,
# Python tests. Exits non-zero on the first failure.
set -euo pipefail
cd "$(dirname "$0")/.."

log() { printf '\033[1m==> %s\033[0m\n' "$*" >&2; }

scripts/setup.sh
log "cargo fmt --check"
cargo fmt --all -- --check
log "cargo clippy --all-targets -- -D warnings"
cargo clippy --workspace --all-targets --quiet -- -D warnings
log "no_std build of the control crate for thumbv7em-none-eabihf"
cargo build -p controller --no-default-features --target thumbv7em-none-eabihf --quiet
log "cargo test (release: the closed-loop and property tests are numerically heavy)"
cargo test --workspace --release
log "cargo doc (control crate, warnings are errors)"
RUSTDOCFLAGS="-D warnings" cargo doc -p controller --no-deps --quiet
log "pytest"
.venv/bin/python -m pytest -q tests
