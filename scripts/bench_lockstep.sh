#!/usr/bin/env bash
# Lockstep SIL real-time factor: a realistic 40 s flight (take-off, hover) of the native
# bicopter-flight and of the aarch64 build under qemu-aarch64, alternated over ROUNDS rounds
# (default 5); prints min and median wall time and the real-time factor of each, and their
# ratio. A benchmark, not a test: run it on a quiet machine.
#   usage: scripts/bench_lockstep.sh [ROUNDS]
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=${1:-5}
case "$rounds" in ''|*[!0-9]*) echo "ROUNDS must be a positive integer, got '$rounds'" >&2; exit 2;; esac
[ "$rounds" -ge 1 ] && [ "$rounds" -le 100 ] || { echo "ROUNDS must be in [1, 100]" >&2; exit 2; }
cargo build --release -q -p drone -p sil
scripts/build_drone.sh >/dev/null
duration=40
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
wall() { # prints the wall time the SIL reports
  "$@" --config drone/flight.toml --profile realistic --lockstep --duration "$duration" --seed 1 --out "$out/run" 2>/dev/null \
    | sed -n 's/.* simulated in \([0-9.]*\) s wall/\1/p'
}
native=(); qemu=()
for ((k = 1; k <= rounds; k++)); do
  native+=("$(wall ./target/release/bicopter-sil)")
  qemu+=("$(BICOPTER_FLIGHT=target/aarch64-unknown-linux-gnu/release/bicopter-flight \
    BICOPTER_QEMU="qemu-aarch64 -L /usr/aarch64-linux-gnu" wall ./target/release/bicopter-sil)")
  echo "round $k: native ${native[-1]} s, qemu ${qemu[-1]} s" >&2
done
python3 - "$duration" "${native[*]}" "${qemu[*]}" <<'PY'
import statistics, sys
d = float(sys.argv[1])
n = [float(x) for x in sys.argv[2].split()]
q = [float(x) for x in sys.argv[3].split()]
for name, v in (("native", n), ("aarch64 under qemu", q)):
    print(f"{name:>20}: wall min {min(v):.3f} s, median {statistics.median(v):.3f} s -> "
          f"{d / statistics.median(v):.0f}x real time ({d:.0f} s simulated)")
print(f"{'qemu / native':>20}: {statistics.median(q) / statistics.median(n):.2f}x (medians; spread "
      f"native {min(n):.3f}-{max(n):.3f} s, qemu {min(q):.3f}-{max(q):.3f} s)")
PY
