#!/usr/bin/env bash
# Builds the flight board's firmware core for the paper's Cortex-M3 (thumbv7m-none-eabi)
# and checks its C ABI, installing what it needs (the Rust target, Debian's arm-none-eabi
# gcc and newlib, qemu-system-arm):
#   1. cargo build of flight-board and flight-board-capi for thumbv7m-none-eabi
#      -> target/thumbv7m-none-eabi/release/libflight_board_c.a, the library a vendor
#         project (PSoC Creator) links, with board/capi/include/flight_board.h;
#   2. board/capi/tests/caller.c compiled with the host gcc against the host build of the
#      library, and run (the header's layout and the board's behaviour from C);
#   3. the same caller compiled with arm-none-eabi-gcc for the Cortex-M3, linked against
#      the thumbv7m library for QEMU's lm3s6965evb (a Cortex-M3 board; newlib's semihosting
#      for printf and exit), and run there: the library's code on the paper's core.
set -euo pipefail
cd "$(dirname "$0")/.."

. scripts/common.sh

if ! rustup target list --installed | grep -qx thumbv7m-none-eabi; then
  log "rustup target add thumbv7m-none-eabi"
  rustup target add thumbv7m-none-eabi
fi
need=()
command -v arm-none-eabi-gcc >/dev/null || need+=(gcc-arm-none-eabi libnewlib-arm-none-eabi)
command -v gcc >/dev/null || need+=(gcc)
command -v qemu-system-arm >/dev/null || need+=(qemu-system-arm)
apt_install ${need[@]+"${need[@]}"}
log "cargo build --release --target thumbv7m-none-eabi -p flight-board -p flight-board-capi"
cargo build --release --quiet --target thumbv7m-none-eabi -p flight-board -p flight-board-capi
log "the C caller against the host library (gcc -std=c99 -Wall -Wextra -Werror -pedantic)"
cargo build --release --quiet -p flight-board-capi
mkdir -p target/board
gcc -std=c99 -Wall -Wextra -Werror -pedantic -Iboard/capi/include board/capi/tests/caller.c \
  target/release/libflight_board_c.a -lpthread -ldl -lm -o target/board/caller
target/board/caller
log "the C caller on a Cortex-M3 (arm-none-eabi-gcc -mcpu=cortex-m3, run on qemu-system-arm -M lm3s6965evb)"
m3=board/capi/tests/m3
arm-none-eabi-gcc -std=c99 -Wall -Wextra -Werror -mcpu=cortex-m3 -mthumb -Os \
  -Iboard/capi/include board/capi/tests/caller.c $m3/vectors.c \
  target/thumbv7m-none-eabi/release/libflight_board_c.a \
  --specs=rdimon.specs -T $m3/lm3s6965.ld -Wl,--gc-sections -Wl,--no-warn-execstack \
  -o target/board/caller-cortex-m3.elf
arm-none-eabi-size target/board/caller-cortex-m3.elf
# semihosting's exit status is the caller's: non-zero when a check fails
timeout 120 qemu-system-arm -M lm3s6965evb -nographic -monitor none -serial none \
  -semihosting-config enable=on,target=native -kernel target/board/caller-cortex-m3.elf
echo target/thumbv7m-none-eabi/release/libflight_board_c.a
