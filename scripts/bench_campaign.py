#!/usr/bin/env python3
"""Campaign benchmarks (figures and ratios printed; nothing asserted on time).

1. Native engine: runs/s of the 15 s stabilisation (mass ~ N(4.7, 0.2)) on 1 and 2 threads,
   the 2-thread speed-up, and the time 10,000 runs take (measured with --native-runs 10000,
   else extrapolated from the measured rate: the output says which); then 2 threads with
   the spec's `h_max = 0.005`.
2. Distributed engine on a short spec (5 s stabilisations): the FMU loop run serially in this
   process (the compute floor), on a multiprocessing Pool of 1 and 2 processes, and on Dask
   LocalClusters of 1 and 2 workers with the same batches; parallel efficiency
   T(1) / (2 T(2)) and the per-task overhead (T - T_serial / workers) / tasks at two batch
   sizes.

The machine is shared: run it idle for clean figures, e.g.
  .venv/bin/python scripts/bench_campaign.py --native-runs 10000
"""
import argparse
import multiprocessing
import os
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)
import campaign  # noqa: E402

BIN = os.path.join(ROOT, "target", "release", "bicopter-sim")

NATIVE_SPEC = """scenario = "stabilise-geometric"
runs = {runs}
seed = 1
h_max = {h_max}
[params.m]
dist = "normal"
mean = 4.7
std = 0.2
"""

FMU_SPEC = """scenario = "stabilise-geometric"
runs = {runs}
seed = 2
duration = 5.0
[params.m]
dist = "normal"
mean = 4.7
std = 0.2
"""


def native(tmp, runs, threads, h_max=1e-3):
    spec = os.path.join(tmp, f"native{runs}-{h_max}.toml")
    with open(spec, "w") as f:
        f.write(NATIVE_SPEC.format(runs=runs, h_max=h_max))
    out = os.path.join(tmp, f"native-{runs}-{threads}-{h_max}")
    shutil.rmtree(out, ignore_errors=True)
    t0 = time.perf_counter()
    subprocess.run([BIN, "campaign", spec, "--out", out, "-q", "--threads", str(threads)], check=True,
                   capture_output=True)
    return time.perf_counter() - t0


def _pool_batch(args):
    rows, meta, paths = args
    fmus = {}
    for k, p in paths.items():
        with open(p, "rb") as f:
            fmus[k] = f.read()
    return campaign.run_batch(rows, meta, fmus)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--native-runs", type=int, default=2000, help="runs per native measurement (<= 100000)")
    ap.add_argument("--fmu-runs", type=int, default=48, help="runs per FMU measurement (<= 10000)")
    ap.add_argument("--controller", default=os.path.join(ROOT, "dist", "BicopterController.fmu"))
    ap.add_argument("--plant", default=os.path.join(ROOT, "dist", "BicopterPlant.fmu"))
    args = ap.parse_args(argv)
    if not (1 <= args.native_runs <= 100_000 and 2 <= args.fmu_runs <= 10_000):
        ap.error("--native-runs in [1, 100000], --fmu-runs in [2, 10000]")
    tmp = tempfile.mkdtemp(prefix="bench-campaign-")
    try:
        print(f"== native engine: {args.native_runs} runs of the 15 s stabilisation (h_max 1 ms, 50 Hz)")
        t1 = native(tmp, args.native_runs, 1)
        t2 = native(tmp, args.native_runs, 2)
        r1, r2 = args.native_runs / t1, args.native_runs / t2
        print(f"  1 thread : {t1:7.2f} s  {r1:7.1f} runs/s")
        print(f"  2 threads: {t2:7.2f} s  {r2:7.1f} runs/s  speed-up x{t1 / t2:.2f} (efficiency {t1 / (2 * t2):.0%})")
        how = "measured" if args.native_runs == 10_000 else "extrapolated"
        print(f"  10,000 runs on 2 threads: {10_000 / r2:6.1f} s ({how}; goal <= 30 s)")
        t5 = native(tmp, args.native_runs, 2, 5e-3)
        print(f"  2 threads, h_max = 5 ms (metrics within 5e-7 of 1 ms, docs/campaigns.md): {t5:7.2f} s "
              f"{args.native_runs / t5:7.1f} runs/s, x{t2 / t5:.1f} faster; 10,000 runs: "
              f"{10_000 * t5 / args.native_runs:6.1f} s")

        print(f"\n== FMU loop: {args.fmu_runs} runs of a 5 s stabilisation")
        spec = os.path.join(tmp, "fmu.toml")
        with open(spec, "w") as f:
            f.write(FMU_SPEC.format(runs=args.fmu_runs))
        a = campaign.parse_args([spec, "--out", os.path.join(tmp, "plan"), "--controller", args.controller,
                                 "--plant", args.plant, "--quiet"])
        meta, rows = campaign.plan(a)
        paths = {"controller": args.controller, "plant": args.plant}
        t0 = time.perf_counter()
        _pool_batch((rows, meta, paths))
        ts = time.perf_counter() - t0
        print(f"  serial, in process     : {ts:7.2f} s  {args.fmu_runs / ts:6.2f} runs/s  (compute floor)")
        results = {}
        for batch in (1, max(1, args.fmu_runs // 8)):
            batches = [rows[i:i + batch] for i in range(0, len(rows), batch)]
            for n in (1, 2):
                ctx = multiprocessing.get_context("spawn")
                t0 = time.perf_counter()
                with ctx.Pool(n) as pool:
                    pool.map(_pool_batch, [(b, meta, paths) for b in batches])
                results[("pool", batch, n)] = time.perf_counter() - t0
            from dask.distributed import Client, LocalCluster

            for n in (1, 2):
                with LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None) as c, \
                        Client(c) as client:
                    client.wait_for_workers(n)
                    out = os.path.join(tmp, f"dask-{batch}-{n}")
                    argv = [spec, "--out", out, "--controller", args.controller, "--plant", args.plant, "--quiet",
                            "--batch", str(batch)]
                    t0 = time.perf_counter()
                    campaign.main(argv, client=client)
                    results[("dask", batch, n)] = time.perf_counter() - t0
            tasks = len(batches)
            print(f"  batch {batch} run(s)/task, {tasks} tasks:")
            for eng in ("pool", "dask"):
                t1, t2 = results[(eng, batch, 1)], results[(eng, batch, 2)]
                o1 = (t1 - ts) / tasks
                o2 = (t2 - ts / 2) / tasks
                print(f"    {eng:<4} 1 worker {t1:7.2f} s, 2 workers {t2:7.2f} s: efficiency {t1 / (2 * t2):4.0%}, "
                      f"overhead/task {o1 * 1e3:7.1f} ms (1 w) {o2 * 1e3:7.1f} ms (2 w)")
            print(f"    dask / pool time, 2 workers: x{results[('dask', batch, 2)] / results[('pool', batch, 2)]:.2f}")
        print("\n(each Dask figure includes planning through bicopter-sim and the summary; the pool's includes "
              "process start-up; the machine is shared, so figures vary run to run)")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
