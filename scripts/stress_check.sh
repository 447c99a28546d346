#!/usr/bin/env bash
# The README's two commands on a busy machine: scripts/run_all.sh (the main job) and then
# scripts/test.sh (every test), each with two CPU-bound processes running beside it, as a
# shared 2-core machine has them. Both must pass; their wall times are printed.
#
#   scripts/stress_check.sh            both, with 2 hogs
#   HOGS=4 scripts/stress_check.sh     with 4 hogs
#
# The hogs are plain busy loops at normal priority, started before and killed after each
# command (also on Ctrl-C or a failure). Nothing else changes: the commands are the ones a
# user runs.
set -euo pipefail
cd "$(dirname "$0")/.."
HOGS=${HOGS:-2}
if ! [[ "$HOGS" =~ ^[0-9]+$ ]] || [ "$HOGS" -gt 64 ]; then
  echo "HOGS=$HOGS: a whole number of busy processes, at most 64" >&2
  exit 2
fi

pids=()
stop_hogs() {
  for p in "${pids[@]:-}"; do
    [ -n "$p" ] && kill "$p" 2>/dev/null || true
  done
  pids=()
}
trap stop_hogs EXIT INT TERM

start_hogs() {
  for _ in $(seq 1 "$HOGS"); do
    (while :; do :; done) &
    pids+=($!)
  done
}

run_loaded() {
  local name=$1
  shift
  start_hogs
  local t0=$SECONDS
  printf '\033[1m==> %s with %s busy processes beside it\033[0m\n' "$name" "$HOGS" >&2
  if "$@"; then
    stop_hogs
    printf '\033[1m==> %s passed under load in %d s\033[0m\n' "$name" $((SECONDS - t0)) >&2
  else
    local rc=$?
    stop_hogs
    printf '\033[1m==> %s FAILED under load (exit %d) after %d s\033[0m\n' "$name" "$rc" $((SECONDS - t0)) >&2
    exit "$rc"
  fi
}

run_loaded "scripts/run_all.sh" scripts/run_all.sh
run_loaded "scripts/test.sh" scripts/test.sh
echo "stress check: both passed with $HOGS busy processes" >&2
