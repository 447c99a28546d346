#!/usr/bin/env bash
# The main job, end to end on the simulated defaults:
#   1. set-up (Rust targets, Python venv), release build
#   2. the paper's scenarios on the native simulator, plots      -> out/sim/
#      position control: fig. 12 redone, the figure-eight ideal / flow / mocap, a failsafe
#      landing, plots                                            -> out/position/
#   3. the FMUs built and packaged                               -> dist/*.fmu, modelDescription/
#   4. the FMPy closed loop of the two FMUs, plots               -> out/fmu/
#   5. the simulated gimbal rig: magnetometer calibration, a 60 s real-time sinusoid run
#      (servos on a pty), k_p/k_b tuning and the HTML report      -> out/rig/
#   6. the drone in software in the loop: take-off to 0.6 m (paper case 1), 12 s -> out/sil/;
#      the realistic vehicle in lockstep with and without the pre-arm calibration, plotted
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
log "position control (docs/position-control.md): fig. 12 redone, the figure-eight ideal and realistic -> $OUT/position"
./target/release/bicopter-sim hover-drift --duration 60 --out-dir "$OUT/position/drift" -q
./target/release/bicopter-sim position-hold --duration 60 --out-dir "$OUT/position/hold" -q
./target/release/bicopter-sim figure-eight --profile realistic --out-dir "$OUT/position/flow" -q
./target/release/bicopter-sim figure-eight --profile realistic --position-source mocap --out-dir "$OUT/position/mocap" -q
./target/release/bicopter-sim position-hold --profile realistic --source-lost-at 20 --duration 40 --out-dir "$OUT/position/flow-lost" -q
.venv/bin/python scripts/plot_position.py --drift "$OUT/position/drift/hover-drift.csv" \
  --hold "$OUT/position/hold/position-hold.csv" \
  --eight "ideal plant, true state=$OUT/sim/figure-eight.csv" \
  --eight "realistic, optical flow=$OUT/position/flow/figure-eight.csv" \
  --eight "realistic, motion capture=$OUT/position/mocap/figure-eight.csv" \
  --out "$OUT/position/plots"
log "FMUs -> dist/"
scripts/build_fmus.sh
log "FMPy closed loop (BicopterController + BicopterPlant) -> $OUT/fmu"
.venv/bin/python scripts/closed_loop.py all --out-dir "$OUT/fmu"
.venv/bin/python scripts/plot_position.py --out "$OUT/fmu/plots/figure-eight-5s" \
  --eight "built-in (reference 4, eight_period 5 s)=$OUT/fmu/figure-eight-5s.csv" \
  --eight "sent by the master with jerk and snap (reference 3)=$OUT/fmu/figure-eight-master-5s.csv" \
  --eight "sent by the master without jerk and snap=$OUT/fmu/figure-eight-master-5s-no-jerk.csv"
log "gimbal rig (simulated): calibrate-mag, run, tune, report -> $OUT/rig"
RIG=./target/release/gimbal_rig
$RIG calibrate-mag --fast --out "$OUT/rig/mag.toml"
$RIG run --out "$OUT/rig/run.csv" --mag-cal "$OUT/rig/mag.toml"
$RIG tune "$OUT/rig/run.csv" --out "$OUT/rig/gains.toml"
$RIG report "$OUT/rig/run.csv" --gains "$OUT/rig/gains.toml" --out "$OUT/rig/report"
log "drone SIL: bicopter-flight on three ptys against the simulated vehicle -> $OUT/sil/case1"
./target/release/bicopter-sil --config drone/flight.toml --z-d 0.6 --out "$OUT/sil/case1"
log "drone SIL, realistic vehicle (LSM9DS1 errors, drag, lags, AX-12A), lockstep: with and without the pre-arm calibration"
./target/release/bicopter-sil --config drone/flight.toml --profile realistic --lockstep --duration 35 --seed 3 --out "$OUT/sil/realistic"
./target/release/bicopter-sil --config drone/flight.toml --profile realistic --lockstep --duration 35 --seed 3 --no-calibration --out "$OUT/sil/realistic-nocal" || true
.venv/bin/python scripts/plot_sil.py --run "calibrated at rest=$OUT/sil/realistic" --run "no calibration=$OUT/sil/realistic-nocal" --out "$OUT/sil/realistic-hover.png"
log "done: native runs in $OUT/sim, FMU closed loop in $OUT/fmu (FMUs in dist/), rig report $OUT/rig/report/index.html, drone SIL logs in $OUT/sil"
# 7. a small campaign (docs/campaigns.md): 200 runs of a 5 s stabilisation over mass, inertia,
#    l_p, initial roll, yaw rate, motor lag, servo slew limit and two k_R values, on every core; plots -> out/campaign/small
log "campaign: campaigns/small.toml (200 runs, native engine) -> $OUT/campaign/small"
rm -rf "$OUT/campaign/small"
./target/release/bicopter-sim campaign campaigns/small.toml --out "$OUT/campaign/small" --quiet
.venv/bin/python scripts/plot_campaign.py "$OUT/campaign/small"
