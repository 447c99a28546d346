#!/usr/bin/env bash
# Cross-builds bicopter-flight for the drone's Raspberry Pi (aarch64 Linux), installing
# what it needs: the Rust target, Debian's aarch64 cross gcc (linker) and qemu-user (to run
# the binary here in the SIL tests).
#   output: target/aarch64-unknown-linux-gnu/release/bicopter-flight
set -euo pipefail
cd "$(dirname "$0")/.."

. scripts/common.sh

if ! rustup target list --installed | grep -qx aarch64-unknown-linux-gnu; then
  log "rustup target add aarch64-unknown-linux-gnu"
  rustup target add aarch64-unknown-linux-gnu
fi
need=()
command -v aarch64-linux-gnu-gcc >/dev/null || need+=(gcc-aarch64-linux-gnu libc6-dev-arm64-cross)
command -v qemu-aarch64 >/dev/null || need+=(qemu-user)
apt_install ${need[@]+"${need[@]}"}
log "cargo build --release --target aarch64-unknown-linux-gnu -p drone"
CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_LINKER=aarch64-linux-gnu-gcc \
  cargo build --release --quiet --target aarch64-unknown-linux-gnu -p drone --bin bicopter-flight
bin=target/aarch64-unknown-linux-gnu/release/bicopter-flight
file "$bin" 2>/dev/null || true
echo "$bin"
