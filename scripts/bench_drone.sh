#!/usr/bin/env bash
# One flight-loop iteration's compute (estimator + control + allocation + encoding),
# natively and as the aarch64 build under qemu-aarch64, against the 20 ms period.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build_drone.sh >/dev/null
echo "native (x86_64):"
cargo bench -q -p drone --bench loop_iteration -- --noplot 2>/dev/null | grep -E "time:" | sed 's/^/  /'
CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_LINKER=aarch64-linux-gnu-gcc \
  cargo bench -q --no-run --target aarch64-unknown-linux-gnu -p drone --bench loop_iteration 2>/dev/null
exe=$(ls -t target/aarch64-unknown-linux-gnu/release/deps/loop_iteration-* | grep -v '\.d$' | head -n 1)
echo "aarch64 under qemu-aarch64 (emulated, so slower than a Pi 4's cores):"
qemu-aarch64 -L /usr/aarch64-linux-gnu "$exe" --bench --noplot 2>/dev/null | grep -E "time:" | sed 's/^/  /'
echo "period: 20 ms (50 Hz)"
