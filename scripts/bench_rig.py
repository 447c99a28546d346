#!/usr/bin/env python3
"""Gimbal rig benchmarks, measured side by side in one run:

1. Loop rate and jitter: `gimbal_rig run` on the simulated rig in real time (servos on a
   pseudo-terminal speaking Protocol 1.0, two position reads, a sync write and three IMU
   burst reads per cycle) at the requested rate; the period's p50 / p99 / max and overruns.
2. Tuning a 50 x 50 (k_p, k_b) grid over 60 s of 200 Hz data: `gimbal_rig tune` (Rust,
   all cores, wall time, refinement included) against the numpy implementation of the
   same eq. (46) filter (bicopter_tools.numpy_filter) timed on a few grid points and
   extrapolated to 2500 (numpy has no low-pass stage, so it does a little less work).

Usage: .venv/bin/python scripts/bench_rig.py [--rate 100] [--seconds 20] [--numpy-points 3]
"""
import argparse
import os
import re
import subprocess
import tempfile
import time

from bicopter_tools import ROOT
from bicopter_tools import numpy_filter as nf


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rate", type=float, default=100.0)
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--numpy-points", type=int, default=3)
    args = ap.parse_args()
    subprocess.run(["cargo", "build", "--release", "-q", "-p", "gimbal_rig"], cwd=ROOT, check=True)
    exe = os.path.join(ROOT, "target", "release", "gimbal_rig")
    d = tempfile.mkdtemp()
    r = subprocess.run([exe, "run", "--rate", str(args.rate), "--duration", str(args.seconds), "--freq", "1",
                        "--out", os.path.join(d, "rt.csv")], capture_output=True, text=True, check=True)
    m = re.search(r"(\d+) samples .*p50 ([\d.]+) ms, p99 ([\d.]+) ms, max ([\d.]+) ms, (\d+) overruns", r.stderr)
    n, p50, p99, mx, over = m.groups()
    print(f"real-time loop on the simulated rig (pty), requested {args.rate:g} Hz for {args.seconds:g} s:")
    print(f"  {n} cycles, period p50 {p50} ms, p99 {p99} ms, max {mx} ms, {over} overruns "
          f"(achieved {float(n) / args.seconds:.1f} Hz)")

    log = os.path.join(d, "tune.csv")
    subprocess.run([exe, "run", "--fast", "--rate", "200", "--duration", "60", "--freq", "1", "--out", log],
                   capture_output=True, check=True)
    t0 = time.perf_counter()
    r = subprocess.run([exe, "tune", log, "--grid", "50", "--out", os.path.join(d, "g.toml")],
                       capture_output=True, text=True, check=True)
    rust_s = time.perf_counter() - t0
    evals = int(re.search(r"(\d+) evaluations", r.stderr).group(1))
    cols = nf.read_csv(log)
    import numpy as np

    t = cols["t"]
    acc = np.column_stack([cols["acc_x"], cols["acc_y"], cols["acc_z"]])
    gyro = np.column_stack([cols["gyro_x"], cols["gyro_y"], cols["gyro_z"]])
    mag = np.column_stack([cols["mag_x"], cols["mag_y"], cols["mag_z"]])
    t1 = time.perf_counter()
    for k in range(args.numpy_points):
        nf.replay(t, acc, gyro, mag, k_p=1.0 + k, k_b=0.02)
    per_point = (time.perf_counter() - t1) / args.numpy_points
    numpy_s = per_point * 2500
    print(f"tuning a 50 x 50 grid over 60 s of 200 Hz data ({len(t)} samples):")
    print(f"  Rust gimbal_rig tune (all cores, {evals} evaluations incl. refinement)  {rust_s:8.2f} s")
    print(f"  numpy eq. (46), {per_point:.2f} s per point x 2500 (extrapolated from {args.numpy_points})  {numpy_s:8.0f} s")
    print(f"  ratio numpy / Rust  {numpy_s / rust_s:8.0f}x")


if __name__ == "__main__":
    main()
