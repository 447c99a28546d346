#!/usr/bin/env bash
# Builds the FMU cdylibs in release mode, regenerates modelDescription/*.xml from the
# variable tables, and packages dist/BicopterController.fmu and dist/BicopterPlant.fmu.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet -p fmu-pack -p bicopter-controller-fmu -p bicopter-plant-fmu
./target/release/fmu-pack --lib-dir target/release --xml-dir modelDescription --out "${DIST:-dist}"
