#!/usr/bin/env bash
# The main job, end to end on the simulated defaults:
#   set-up, release build, the paper's scenarios on the native simulator, plots.
# Output: out/sim/*.csv, out/sim/summary.json, out/sim/plots/*.png
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${OUT:-out}

log() { printf '\033[1m==> %s\033[0m\n' "$*" >&2; }

scripts/setup.sh
log "cargo build --release"
cargo build --release --workspace --quiet
log "native simulator: the paper's scenarios -> $OUT/sim"
./target/release/bicopter-sim all --out-dir "$OUT/sim"
log "plots -> $OUT/sim/plots"
.venv/bin/python scripts/plots.py "$OUT/sim" --out "$OUT/sim/plots"
log "done: logs in $OUT/sim, figures in $OUT/sim/plots"
