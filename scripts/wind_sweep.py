#!/usr/bin/env python3
"""A position hold in wind over many seeds, in the lockstep SIL (the flight binary on the
realistic vehicle): how far the gusts blow it and which seeds end in a failsafe.

    scripts/wind_sweep.py                                   # drone/flight.toml, 20 seeds, both sources
    scripts/wind_sweep.py --set position.gains.tilt_max=0.70 --set position.gains.xy_error_max=2.1 \\
        --set position.gains.max_thrust_to_weight=1.4 --set failsafe.max_tilt_deg=52

Each run: `bicopter-sil --lockstep --profile realistic --mission drone/missions/hold.toml
--wind W --turbulence T --seed S`; the figure is the largest horizontal distance of the
true position from the take-off point from 8 s to 64 s after arming (the 60 s hold).
Needs the release build (cargo build --release). Logs under --out (default out/wind-sweep).
"""
import argparse
import csv
import math
import os
import subprocess
import sys
import tomllib

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SIL = os.path.join(ROOT, "target", "release", "bicopter-sil")


def toml_value(text):
    """A --set value: a number or a boolean, else a string."""
    if text in ("true", "false"):
        return text == "true"
    try:
        return float(text)
    except ValueError:
        return text


def write_toml(d, prefix=()):
    """The flight configuration back as TOML (tables of scalars and arrays)."""
    lines = []
    scalars = {k: v for k, v in d.items() if not isinstance(v, dict)}
    if prefix and scalars:
        lines.append("[" + ".".join(prefix) + "]")
    for k, v in scalars.items():
        lines.append(f"{k} = {fmt(v)}")
    for k, v in d.items():
        if isinstance(v, dict):
            lines.extend(write_toml(v, prefix + (k,)))
    return lines


def fmt(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list):
        return "[" + ", ".join(fmt(x) for x in v) + "]"
    return repr(v)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--config", default=os.path.join(ROOT, "drone", "flight.toml"))
    ap.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=VALUE",
                    help="change one setting of the configuration (repeatable)")
    ap.add_argument("--wind", default="5,30", help="SPEED[,DIRECTION_DEG] (default 5,30)")
    ap.add_argument("--turbulence", default="moderate",
                    choices=["none", "light", "moderate", "severe"])
    ap.add_argument("--seeds", type=int, default=20, help="seeds 1..N (1 to 200, default 20)")
    ap.add_argument("--source", choices=["flow", "mocap", "both"], default="both")
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "wind-sweep"))
    a = ap.parse_args()
    if not 1 <= a.seeds <= 200:
        ap.error(f"--seeds {a.seeds}: must be in 1..200")
    if not os.path.exists(SIL):
        ap.error(f"{SIL} is missing: run cargo build --release first")
    with open(a.config, "rb") as f:
        cfg = tomllib.load(f)
    for s in a.set:
        key, sep, value = s.partition("=")
        path = key.split(".")
        if not sep or len(path) < 2:
            ap.error(f"--set {s!r}: write SECTION.KEY=VALUE, e.g. position.gains.tilt_max=0.6")
        table = cfg
        for p in path[:-1]:
            table = table.setdefault(p, {})
            if not isinstance(table, dict):
                ap.error(f"--set {s!r}: {p} is not a table of {a.config}")
        table[path[-1]] = toml_value(value)
    os.makedirs(a.out, exist_ok=True)
    cfg_path = os.path.join(a.out, "config.toml")
    # a mission path in the file is the SIL's --mission here
    cfg.get("position", {}).pop("mission", None)
    with open(cfg_path + ".tmp", "w") as f:
        f.write("\n".join(write_toml(cfg)) + "\n")
    os.replace(cfg_path + ".tmp", cfg_path)
    mission = os.path.join(ROOT, "drone", "missions", "hold.toml")
    sources = ["flow", "mocap"] if a.source == "both" else [a.source]
    for src in sources:
        worst, failsafes = [], []
        for seed in range(1, a.seeds + 1):
            out = os.path.join(a.out, f"{src}-{seed}")
            r = subprocess.run([SIL, "--lockstep", "--profile", "realistic", "--config", cfg_path,
                                "--position", src, "--mission", mission, "--wind", a.wind,
                                "--turbulence", a.turbulence, "--seed", str(seed),
                                "--duration", "75", "--out", out],
                               capture_output=True, text=True)
            if r.returncode not in (0, 3):
                sys.exit(f"seed {seed}: bicopter-sil failed ({r.returncode}):\n{r.stderr}")
            with open(os.path.join(out, "truth.csv"), newline="") as f:
                rows = list(csv.DictReader(f))
            armed = [float(x["t"]) for x in rows if x["armed"] == "1"]
            if not armed:
                sys.exit(f"seed {seed}: the vehicle never armed:\n{r.stderr}")
            t0 = armed[0]
            d = max(math.hypot(float(x["x"]), float(x["y"])) for x in rows
                    if t0 + 8 <= float(x["t"]) <= t0 + 64)
            fs = [ln.split(": ", 1)[1] for ln in r.stderr.splitlines()
                  if ln.startswith("t = ") and "FAILSAFE" in ln]
            worst.append(d)
            if fs:
                failsafes.append((seed, fs[0]))
            print(f"{src} seed {seed:3d}: {d:6.2f} m" + (f"  {fs[0]}" if fs else ""), flush=True)
        w = sorted(worst)
        print(f"{src}: {len(w)} seeds, largest distance min {w[0]:.2f} median {w[len(w) // 2]:.2f} "
              f"max {w[-1]:.2f} m; {len(failsafes)} failsafe(s)"
              + "".join(f"; seed {s}: {m}" for s, m in failsafes))


if __name__ == "__main__":
    main()
