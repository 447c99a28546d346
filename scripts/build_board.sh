#!/usr/bin/env bash
# Builds the flight board's firmware core for the paper's Cortex-M3 (thumbv7m-none-eabi)
# and checks its C ABI, installing what it needs (the Rust target, Debian's arm-none-eabi
# gcc and newlib):
#   1. cargo build of flight-board and flight-board-capi for thumbv7m-none-eabi
#      -> target/thumbv7m-none-eabi/release/libflight_board_c.a, the library a vendor
#         project (PSoC Creator) links, with board/capi/include/flight_board.h;
#   2. board/capi/tests/caller.c compiled with the host gcc against the host build of the
#      library, and run (the header's layout and the board's behaviour from C);
#   3. the same caller compiled and linked for the Cortex-M3 with arm-none-eabi-gcc against
#      the thumbv7m library (the library links in a bare-metal C program).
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
apt_install ${need[@]+"${need[@]}"}
log "cargo build --release --target thumbv7m-none-eabi -p flight-board -p flight-board-capi"
cargo build --release --quiet --target thumbv7m-none-eabi -p flight-board -p flight-board-capi
log "the C caller against the host library (gcc -std=c99 -Wall -Wextra -Werror -pedantic)"
cargo build --release --quiet -p flight-board-capi
mkdir -p target/board
gcc -std=c99 -Wall -Wextra -Werror -pedantic -Iboard/capi/include board/capi/tests/caller.c \
  target/release/libflight_board_c.a -lpthread -ldl -lm -o target/board/caller
target/board/caller
log "the C caller linked for the Cortex-M3 (arm-none-eabi-gcc -mcpu=cortex-m3 -mthumb)"
arm-none-eabi-gcc -std=c99 -Wall -Wextra -Werror -mcpu=cortex-m3 -mthumb -Os \
  -Iboard/capi/include board/capi/tests/caller.c \
  target/thumbv7m-none-eabi/release/libflight_board_c.a \
  --specs=nosys.specs -Wl,--gc-sections -Wl,--no-warn-execstack -o target/board/caller-cortex-m3.elf
arm-none-eabi-size target/board/caller-cortex-m3.elf
echo target/thumbv7m-none-eabi/release/libflight_board_c.a
