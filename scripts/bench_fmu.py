#!/usr/bin/env python3
"""FMU benchmarks, measured side by side in one run:

1. Per-call cost: one controller round through FMPy (setReal of the plant signals,
   getReal of the actuator commands, doStep) for BicopterController against the same round
   on NullController, which has the same interface and computes nothing (the FMPy + FFI
   overhead floor). The round is timed at a control tick (every step computes).
2. A 60 s closed loop with a 1 ms communication step (60 000 steps, plant at 1 kHz, control
   at 50 Hz) through FMPy, against `bicopter-sim track` doing the same natively.

Usage: .venv/bin/python scripts/bench_fmu.py [--rounds 20000] [--skip-closed-loop]
"""
import argparse
import os
import subprocess
import tempfile
import time

from bicopter_tools import ROOT, closed_loop
from bicopter_tools.fmu import Fmu

HERE = os.path.join(ROOT, "scripts")


def round_cost(path, rounds):
    f = Fmu(path, "bench")
    try:
        f.start(0.0, rounds * 0.02 + 1.0, {})
        ins = [n for n in f.names("input") if n.startswith(("R[", "Omega[")) or n in ("z", "v_z")]
        outs = ["f_l", "f_r", "beta_l", "beta_r"]
        vr_in, vr_out = f.vr(ins), f.vr(outs)
        vals = [1.0 if n in ("R[1,1]", "R[2,2]", "R[3,3]") else 0.0 for n in ins]
        h = 0.02  # every step is a control tick: the controller computes each round
        t0 = time.perf_counter()
        for k in range(rounds):
            vals[-2] = 0.5 + 1e-6 * k  # z changes, so the law really recomputes
            f.fmu.setReal(vr_in, vals)
            f.fmu.getReal(vr_out)
            f.fmu.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
        return (time.perf_counter() - t0) / rounds
    finally:
        f.close()


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rounds", type=int, default=20000)
    ap.add_argument("--skip-closed-loop", action="store_true")
    args = ap.parse_args()
    subprocess.run([os.path.join(HERE, "build_fmus.sh")], check=True, stdout=subprocess.DEVNULL)
    subprocess.run(["cargo", "build", "--release", "-q", "-p", "bicopter-null-fmu", "-p", "sim"], cwd=ROOT, check=True)
    bench_dir = tempfile.mkdtemp()
    subprocess.run([os.path.join(ROOT, "target", "release", "fmu-pack"), "--bench", "--out", bench_dir], check=True,
                   stdout=subprocess.DEVNULL)
    ctrl = os.path.join(ROOT, "dist", "BicopterController.fmu")
    null = os.path.join(bench_dir, "NullController.fmu")
    c_null = round_cost(null, args.rounds)
    c_ctrl = round_cost(ctrl, args.rounds)
    print(f"one round (setReal 14 + getReal 4 + doStep) through FMPy, {args.rounds} rounds:")
    print(f"  NullController (overhead floor)  {c_null * 1e6:8.2f} us")
    print(f"  BicopterController               {c_ctrl * 1e6:8.2f} us")
    print(f"  ratio controller / floor         {c_ctrl / c_null:8.2f}x   (controller's own work: {(c_ctrl - c_null) * 1e6:.2f} us)")
    if args.skip_closed_loop:
        return
    out = tempfile.mkdtemp()
    t0 = time.perf_counter()
    closed_loop.run("track", ctrl, os.path.join(ROOT, "dist", "BicopterPlant.fmu"), 0.001, progress=False)
    fmpy_s = time.perf_counter() - t0
    exe = os.path.join(ROOT, "target", "release", "bicopter-sim")
    t0 = time.perf_counter()
    subprocess.run([exe, "track", "--out-dir", out, "-q"], check=True, stdout=subprocess.DEVNULL)
    native_s = time.perf_counter() - t0
    print("60 s closed loop, 1 ms steps (plant 1 kHz, control 50 Hz):")
    print(f"  FMPy master, two FMUs            {fmpy_s:8.2f} s  ({60 / fmpy_s:6.1f}x real time)")
    print(f"  native bicopter-sim (incl. CSV)  {native_s:8.3f} s  ({60 / native_s:6.0f}x real time)")
    print(f"  ratio FMPy / native              {fmpy_s / native_s:8.0f}x")


if __name__ == "__main__":
    main()
