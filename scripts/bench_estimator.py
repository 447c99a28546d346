#!/usr/bin/env python3
"""Side-by-side timing: the Rust replay (controller::estimation::filter::replay, timed
in-process by `bicopter-estimate bench-replay`) against the numpy implementation of the same
eq. (46) filter (bicopter_tools.numpy_filter), on the same 60 s of 200 Hz data. Both run here,
now, on this machine; the ratio is what to report.

Usage: .venv/bin/python scripts/bench_estimator.py [--seconds 60] [--rate 200]
"""
import argparse
import json
import os
import subprocess
import tempfile
import time

import numpy as np

from bicopter_tools import ROOT
from bicopter_tools import numpy_filter as nf


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seconds", type=float, default=60.0)
    ap.add_argument("--rate", type=float, default=200.0)
    ap.add_argument("--repeat", type=int, default=3, help="numpy replays to time (median)")
    args = ap.parse_args()

    subprocess.run(["cargo", "build", "--release", "-q", "-p", "sim", "--bin", "bicopter-estimate"], cwd=ROOT, check=True)
    exe = os.path.join(ROOT, "target", "release", "bicopter-estimate")
    t, acc, gyro, mag, _, _ = nf.gimbal_data(args.seconds, args.rate)
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "imu.csv")
        nf.write_csv(path, t, acc, gyro, mag)
        out = subprocess.run([exe, "bench-replay", path, "--no-lowpass"], check=True, capture_output=True, text=True)
        rust = json.loads(out.stdout)
        # agreement first: the two implementations compute the same numbers
        est_path = os.path.join(d, "est.csv")
        subprocess.run([exe, "replay", path, "--no-lowpass", "--out", est_path], check=True)
        est = nf.read_csv(est_path)
    times = []
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        r_np, b_np = nf.replay(t, acc, gyro, mag)
        times.append(time.perf_counter() - t0)
    numpy_s = sorted(times)[len(times) // 2]
    diff = max(abs(est["bias_x"][-1] - b_np[-1, 0]), abs(est["R_hat[1,1]"][-1] - r_np[-1, 0, 0]))
    n = len(t)
    print(f"samples                 {n} ({args.seconds:g} s at {args.rate:g} Hz)")
    print(f"numpy eq. (46) replay   {numpy_s * 1e3:10.2f} ms  ({numpy_s / n * 1e6:.2f} us/sample)")
    print(f"Rust replay             {rust['seconds_per_replay'] * 1e3:10.3f} ms  ({rust['seconds_per_replay'] / n * 1e6:.3f} us/sample)")
    print(f"ratio numpy / Rust      {numpy_s / rust['seconds_per_replay']:10.0f}x")
    print(f"final-state difference  {diff:.1e}")


if __name__ == "__main__":
    main()
