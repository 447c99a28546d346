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
import tempfile
import time

from bicopter_tools import ROOT, campaign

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


def native(tmp, runs, threads, h_max=1e-3, exe=BIN):
    spec = os.path.join(tmp, f"native{runs}-{h_max}.toml")
    with open(spec, "w") as f:
        f.write(NATIVE_SPEC.format(runs=runs, h_max=h_max))
    out = os.path.join(tmp, f"native-{runs}-{threads}-{h_max}")
    shutil.rmtree(out, ignore_errors=True)
    t0 = time.perf_counter()
    subprocess.run([exe, "campaign", spec, "--out", out, "-q", "--threads", str(threads)], check=True,
                   capture_output=True)
    return time.perf_counter() - t0


def _pool_batch(args):
    rows, meta, paths = args
    fmus = {}
    for k, p in paths.items():
        with open(p, "rb") as f:
            fmus[k] = f.read()
    return campaign.run_batch(rows, meta, fmus)


def spread(xs):
    """(min, median, max) of a list of times."""
    ys = sorted(xs)
    return ys[0], ys[len(ys) // 2] if len(ys) % 2 else 0.5 * (ys[len(ys) // 2 - 1] + ys[len(ys) // 2]), ys[-1]


def paired(a, b):
    """(min, max) over the rounds of the ratio a[k] / b[k] of two measurements of one round:
    a difference is claimed only when this range excludes 1."""
    r = [x / y for x, y in zip(a, b)]
    return min(r), max(r)


def fmt(xs):
    lo, med, hi = spread(xs)
    return f"min {lo:7.2f} s, median {med:7.2f} s (max {hi:.2f}, {len(xs)} rounds)"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--native-runs", type=int, default=2000, help="runs per native measurement (<= 100000)")
    ap.add_argument("--fmu-runs", type=int, default=48, help="runs per FMU measurement (<= 10000)")
    ap.add_argument("--rounds", type=int, default=3,
                    help="rounds; within a round the configurations alternate (1 to 20, default 3)")
    ap.add_argument("--skip-fmu", action="store_true", help="the native engine only")
    ap.add_argument("--baseline", metavar="EXE",
                    help="another bicopter-sim (e.g. built from an older commit) run side by side on 2 threads, "
                         "with the ratio of the two per round")
    ap.add_argument("--skip-native", action="store_true", help="the FMU engines only")
    ap.add_argument("--controller", default=os.path.join(ROOT, "dist", "BicopterController.fmu"))
    ap.add_argument("--plant", default=os.path.join(ROOT, "dist", "BicopterPlant.fmu"))
    args = ap.parse_args(argv)
    if not (1 <= args.native_runs <= 100_000 and 2 <= args.fmu_runs <= 10_000 and 1 <= args.rounds <= 20):
        ap.error("--native-runs in [1, 100000], --fmu-runs in [2, 10000], --rounds in [1, 20]")
    tmp = tempfile.mkdtemp(prefix="bench-campaign-")
    n = args.native_runs
    try:
        if not args.skip_native:
            if args.baseline and not os.path.isfile(args.baseline):
                ap.error(f"--baseline {args.baseline}: no such file")
            bench_native(tmp, n, args.rounds, args.baseline)
        if args.skip_fmu:
            return
        bench_fmu(tmp, args)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def bench_native(tmp, n, rounds, baseline=None):
    """1 thread, 2 threads and 2 threads at h_max 5 ms (and the baseline executable on 2
    threads), alternating over the rounds."""
    print(f"== native engine: {n} runs of the 15 s stabilisation (h_max 1 ms, 50 Hz), "
          f"{rounds} rounds of 1 thread / 2 threads / 2 threads at h_max 5 ms"
          + (f" / baseline {baseline} on 2 threads" if baseline else ""), flush=True)
    t1s, t2s, t5s, tbs = [], [], [], []
    configs = [(t1s, 1, 1e-3, BIN), (t2s, 2, 1e-3, BIN), (t5s, 2, 5e-3, BIN)]
    if baseline:
        configs.append((tbs, 2, 1e-3, baseline))
    c = len(configs)
    for k in range(rounds):
        # the order rotates from round to round, so no configuration always runs first
        for out, threads, h, exe in configs[k % c:] + configs[:k % c]:
            out.append(native(tmp, n, threads, h, exe))
        extra = f" / {tbs[-1]:.2f} s" if baseline else ""
        print(f"  round {k + 1}: {t1s[-1]:.2f} s / {t2s[-1]:.2f} s / {t5s[-1]:.2f} s{extra}", flush=True)
    (l1, m1, h1), (l2, m2, h2), (l5, m5, h5) = spread(t1s), spread(t2s), spread(t5s)
    print(f"  1 thread : {fmt(t1s)}  {n / m1:7.1f} runs/s (median)")
    print(f"  2 threads: {fmt(t2s)}  {n / m2:7.1f} runs/s (median)")
    lo, hi = paired(t1s, t2s)
    print(f"  speed-up 1 -> 2 threads: x{m1 / m2:.2f} of medians, x{lo:.2f} to x{hi:.2f} within a round "
          f"(efficiency {m1 / (2 * m2):.0%})")
    how = "measured" if n == 10_000 else "extrapolated"
    print(f"  10,000 runs on 2 threads: {10_000 * m2 / n:6.1f} s median, {10_000 * l2 / n:6.1f} s best "
          f"({how}; goal <= 30 s)")
    print(f"  2 threads, h_max = 5 ms (metrics within 5e-7 of 1 ms, docs/campaigns.md): {fmt(t5s)}, "
          f"x{m2 / m5:.1f} faster; 10,000 runs: {10_000 * m5 / n:6.1f} s median")
    if baseline:
        lo, hi = paired(tbs, t2s)
        mb = spread(tbs)[1]
        print(f"  baseline, 2 threads: {fmt(tbs)}; this build takes x{m2 / mb:.3f} of its time (medians), "
              f"x{1 / hi:.3f} to x{1 / lo:.3f} within a round")


def bench_fmu(tmp, args):
    """The FMU loop serially, on a Pool and on Dask, alternating over the rounds."""

    print(f"\n== FMU loop: {args.fmu_runs} runs of a 5 s stabilisation, {args.rounds} rounds", flush=True)
    spec = os.path.join(tmp, "fmu.toml")
    with open(spec, "w") as f:
        f.write(FMU_SPEC.format(runs=args.fmu_runs))
    a = campaign.parse_args([spec, "--out", os.path.join(tmp, "plan"), "--controller", args.controller,
                             "--plant", args.plant, "--quiet"])
    meta, rows = campaign.plan(a)
    paths = {"controller": args.controller, "plant": args.plant}
    from dask.distributed import Client, LocalCluster

    results = {}
    serial = []
    sizes = sorted({1, max(1, args.fmu_runs // 8)})
    for k in range(args.rounds):
        t0 = time.perf_counter()
        _pool_batch((rows, meta, paths))
        serial.append(time.perf_counter() - t0)
        for batch in sizes:
            batches = [rows[i:i + batch] for i in range(0, len(rows), batch)]
            for w in (1, 2):
                # the pool first in even rounds, Dask first in odd ones
                for eng in (("pool", "dask") if k % 2 == 0 else ("dask", "pool")):
                    if eng == "pool":
                        ctx = multiprocessing.get_context("spawn")
                        t0 = time.perf_counter()
                        with ctx.Pool(w) as pool:
                            pool.map(_pool_batch, [(b, meta, paths) for b in batches])
                        results.setdefault(("pool", batch, w), []).append(time.perf_counter() - t0)
                        continue
                    with LocalCluster(n_workers=w, threads_per_worker=1, processes=True,
                                      dashboard_address=None) as c, Client(c) as client:
                        client.wait_for_workers(w)
                        out = os.path.join(tmp, f"dask-{batch}-{w}-{k}")
                        argv = [spec, "--out", out, "--controller", args.controller, "--plant", args.plant,
                                "--quiet", "--batch", str(batch)]
                        t0 = time.perf_counter()
                        campaign.main(argv, client=client)
                        results.setdefault(("dask", batch, w), []).append(time.perf_counter() - t0)
        print(f"  round {k + 1} done", flush=True)
    ts = spread(serial)[1]
    print(f"  serial, in process: {fmt(serial)}  {args.fmu_runs / ts:6.2f} runs/s (compute floor)")
    for batch in sizes:
        tasks = -(-len(rows) // batch)
        print(f"  batch {batch} run(s)/task, {tasks} tasks:")
        for eng in ("pool", "dask"):
            r1, r2 = results[(eng, batch, 1)], results[(eng, batch, 2)]
            m1, m2 = spread(r1)[1], spread(r2)[1]
            print(f"    {eng:<4} 1 worker {fmt(r1)}")
            print(f"    {eng:<4} 2 workers {fmt(r2)}")
            print(f"    {eng:<4} efficiency {m1 / (2 * m2):4.0%} (medians), overhead/task "
                  f"{(m1 - ts) / tasks * 1e3:7.1f} ms (1 w) {(m2 - ts / 2) / tasks * 1e3:7.1f} ms (2 w)")
        d, q = results[("dask", batch, 2)], results[("pool", batch, 2)]
        lo, hi = paired(d, q)
        print(f"    dask / pool time, 2 workers: x{spread(d)[1] / spread(q)[1]:.2f} of medians, "
              f"x{lo:.2f} to x{hi:.2f} within a round")
    print("\n(each Dask figure includes planning through bicopter-sim and the summary; the pool's includes "
          "process start-up; a ratio whose range within the rounds contains 1 is not a difference)")


if __name__ == "__main__":
    main()
