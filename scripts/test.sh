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
log "the flight binary's package does not depend on the simulator (cargo tree -p drone)"
if cargo tree -p drone --edges normal,build --prefix none | grep -E '^(vehicle|sim|sil|fmu) ' ; then
  echo "the flight package links the simulator: what flies must not depend on what simulates" >&2
  exit 1
fi
log "no_std builds of the control crate and the link layer for thumbv7em-none-eabihf"
cargo build -p controller --no-default-features --target thumbv7em-none-eabihf --quiet
cargo build -p links --target thumbv7em-none-eabihf --quiet
log "the flight board's firmware core for the Cortex-M3 (thumbv7m-none-eabi) and its C ABI (scripts/build_board.sh)"
scripts/build_board.sh >/dev/null
log "cross build of bicopter-flight for the Pi (aarch64; installs the cross gcc and qemu-user)"
scripts/build_drone.sh >/dev/null
# the drone's SIL tests fly the aarch64 binary under qemu-aarch64
export BICOPTER_FLIGHT="$PWD/target/aarch64-unknown-linux-gnu/release/bicopter-flight"
export BICOPTER_QEMU="qemu-aarch64 -L /usr/aarch64-linux-gnu"
log "cargo test (release: the closed-loop and property tests are numerically heavy)"
cargo test --workspace --release
log "cargo doc (control crate, warnings are errors)"
RUSTDOCFLAGS="-D warnings" cargo doc -p controller --no-deps --quiet
log "pytest"
.venv/bin/python -m pytest -q tests
log "fuzz smoke run: every target of fuzz/ for 12 s (scripts/fuzz.sh --smoke; installs cargo-fuzz if missing)"
scripts/fuzz.sh --smoke
