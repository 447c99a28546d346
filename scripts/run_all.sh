#!/usr/bin/env bash
# The main job, end to end on the simulated defaults:
#   1. set-up (Rust targets, Python venv), release build
#   2. the paper's scenarios on the native simulator, plots      -> out/sim/
#   3. the FMUs built and packaged                               -> dist/*.fmu, modelDescription/
#   4. the FMPy closed loop of the two FMUs, plots               -> out/fmu/
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${OUT:-out}

log() { printf '\033[1m==> %s\033[0m\n' "$*" >&2; }

scripts/setup.sh
log "cargo build --release"
cargo build --release --workspace --quiet
log "native simulator: the paper's scenarios -> $OUT/sim"
./target/release/bicopter-sim all --out-dir "$OUT/sim"
.venv/bin/python scripts/plots.py "$OUT/sim" --out "$OUT/sim/plots"
log "FMUs -> dist/"
scripts/build_fmus.sh
log "FMPy closed loop (BicopterController + BicopterPlant) -> $OUT/fmu"
.venv/bin/python scripts/closed_loop.py all --out-dir "$OUT/fmu"
log "done: native logs and figures in $OUT/sim, FMU closed-loop logs and figures in $OUT/fmu, FMUs in dist/"
