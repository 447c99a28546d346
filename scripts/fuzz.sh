#!/usr/bin/env bash
# Coverage-guided fuzzing of every parser (fuzz/, cargo-fuzz + libFuzzer).
#
#   scripts/fuzz.sh                 long campaign: every target for 600 s
#   scripts/fuzz.sh 3600 board      one target for an hour
#   scripts/fuzz.sh --smoke         the smoke run of scripts/test.sh: every target for 12 s
#
# Installs cargo-fuzz from crates.io if it is missing. Only a stable toolchain is needed:
# RUSTC_BOOTSTRAP=1 lets stable rustc take cargo-fuzz's -Z flags (sanitizer, coverage).
# Seeds are in fuzz/corpus/<target> (from the byte-vector tests) and are only read; what the
# fuzzer finds goes to fuzz/work/<target> (not tracked), crashes to fuzz/artifacts/<target>.
# Prints, per target, the executions run and whether it crashed; exits non-zero on a crash.
set -euo pipefail
cd "$(dirname "$0")/.."

secs=600
if [ "${1:-}" = "--smoke" ]; then
  secs=12
  shift
elif [[ "${1:-}" =~ ^[0-9]+$ ]]; then
  secs=$1
  shift
fi
if ! command -v cargo-fuzz >/dev/null; then
  echo "==> cargo install cargo-fuzz" >&2
  cargo install cargo-fuzz --locked
fi
export RUSTC_BOOTSTRAP=1
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  mapfile -t targets < <(cargo fuzz list)
fi
cargo fuzz build -O >&2
status=0
for t in "${targets[@]}"; do
  mkdir -p "fuzz/work/$t"
  log="fuzz/work/$t.log"
  if cargo fuzz run -O "$t" "fuzz/work/$t" "fuzz/corpus/$t" -- \
      -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 >"$log" 2>&1; then
    result=ok
  elif grep -qE 'Test unit written to|==ERROR|deadly signal|panicked at|stat::number_of_executed_units' "$log"; then
    result="CRASH (see $log and fuzz/artifacts/$t)"
    status=1
  else
    result="FAILED before fuzzing (build or start-up; see $log)"
    status=1
  fi
  execs=$(grep -o 'stat::number_of_executed_units: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*$' || echo '?')
  printf '%-14s %5s s %12s execs  %s\n' "$t" "$secs" "$execs" "$result"
done
exit $status
