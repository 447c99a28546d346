#!/usr/bin/env bash
# One-time (idempotent) set-up: Rust targets, the Python virtual environment.
# Everything the main job and the tests need is installed here, nothing by hand.
set -euo pipefail
cd "$(dirname "$0")/.."

log() { printf '\033[1m==> %s\033[0m\n' "$*" >&2; }

if ! command -v cargo >/dev/null; then
  echo "error: cargo not found; install Rust with rustup (https://rustup.rs) first" >&2
  exit 1
fi

for comp in rustfmt clippy; do
  if ! rustup component list --installed 2>/dev/null | grep -q "^$comp"; then
    log "rustup component add $comp"
    rustup component add "$comp"
  fi
done

# bare-metal target: proves the control crate stays no_std (the flight board's MCU path)
if ! rustup target list --installed | grep -qx thumbv7em-none-eabihf; then
  log "rustup target add thumbv7em-none-eabihf"
  rustup target add thumbv7em-none-eabihf
fi

PY=${PYTHON:-python3}
if [ ! -x .venv/bin/python ]; then
  log "creating Python virtual environment .venv"
  "$PY" -m venv .venv
fi
stamp=.venv/.requirements.sha
want=$(cat scripts/requirements.txt scripts/requirements-nodeps.txt | sha256sum | cut -d' ' -f1)
if [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
  log "pip install -r scripts/requirements.txt"
  .venv/bin/python -m pip install --quiet --upgrade pip
  .venv/bin/python -m pip install --quiet -r scripts/requirements.txt
  .venv/bin/python -m pip install --quiet --no-deps -r scripts/requirements-nodeps.txt
  echo "$want" > "$stamp"
fi
# the project's own Python package, editable: the tools, the tests and the scripts import it
if ! .venv/bin/python -c "import bicopter_tools" 2>/dev/null; then
  log "pip install -e python (bicopter_tools)"
  .venv/bin/python -m pip install --quiet --no-deps -e python
fi
log "set-up complete"
