"""Distributed campaign engine: a campaign spec (docs/campaigns.md) run on Dask distributed,
through the two FMUs (BicopterController + BicopterPlant, closed by name by
`bicopter_tools.fmu.Pair`; the default, and the path for a user's own plant FMU) or, with
`--engine native`, through the native tool on each worker (`bicopter-sim campaign SPEC --runs
A..B` on contiguous run-id shards: every scenario, and the rows of a local native run byte for
byte; the workers need the binary at --bicopter-sim).

The spec is validated and resolved by the native tool (`bicopter-sim campaign SPEC
--plan-only`): every run's parameters come from the same plan the native engine runs, so
both engines write the same rows (same schema, same run ids, same parameters; metrics equal
to rounding). A bad spec fails there, before any worker starts.

  * A LocalCluster (--workers N processes, one thread each) is started by default; pass
    --scheduler ADDRESS to use an existing cluster.
  * The FMU archives are scattered once (unique keys, no broadcast: a broadcast scatter can
    hang forever, dask/distributed#4907, and did here when a second campaign scattered the
    same archives on the same client); a worker fetches them with its first task. A batch
    whose archives were lost (with a worker) is sent again with a fresh scatter, up to 3
    times. Each worker process extracts each FMU once (cached by content hash) and
    instantiates it per run.
  * A task is a batch of --batch runs. An FMU error fails its run only (success = false, the
    message in `error`). A task whose worker is lost is retried by the scheduler (Dask's
    allowed-failures) and, if it keeps failing, every run of the batch is recorded as failed
    with the reason: no run id is ever silently missing.
  * OUT/results.csv is appended and flushed row by row: a rerun resumes (run ids already
    there are skipped; rows of another spec, told by their spec_sha256, are refused); Ctrl-C cancels the pending tasks and keeps every completed row.
  * OUT/summary.json is written by `bicopter-sim campaign SPEC --summary-only --out OUT`.

Examples:
  .venv/bin/python scripts/campaign.py campaigns/small.toml --out out/campaign/small-dask
  .venv/bin/python scripts/campaign.py campaigns/small.toml --out out/c --workers 2 --batch 10
  .venv/bin/python scripts/campaign.py campaigns/small.toml --out out/c --scheduler tcp://10.0.0.5:8786
  .venv/bin/python scripts/campaign.py campaigns/robustness.toml --out out/c --engine native --workers 2
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys
import time

from bicopter_tools import ROOT, fmu, scenarios
from bicopter_tools.fmu import Pair
from bicopter_tools.scenarios import SCENARIOS

MAX_BATCH = 100_000
# the scenarios this engine runs: the attitude and altitude ones (a position scenario needs
# its initial position and reference set, which the plan does not carry)
ATTITUDE_SCENARIOS = [name for name, sc in SCENARIOS.items() if not sc.get("position")]

# ship the task functions and what they use by value: workers on other machines need not
# have this package installed
import cloudpickle  # noqa: E402

for _m in (sys.modules[__name__], fmu, scenarios):
    cloudpickle.register_pickle_by_value(_m)
NAN, INF = float("nan"), float("inf")

# ---------------------------------------------------------------- worker side

# the controller's logged Real outputs in a run
LOG = ["e_R[1]", "e_R[2]", "e_R[3]", "Psi", "f_l", "f_r", "beta_l", "beta_r", "P_l", "P_r"]


def _open(ctrl_data, plant_data, stop, plant_set, ctrl_set, inputs, ints, need=()):
    """The two FMUs of one run, connected by name (their Real signals), initialised; with the
    index of `z` among the plant's outputs and the value references of `LOG` and `ints`."""
    fm = Pair.open(ctrl_data, plant_data, need=need, discrete=False)
    try:
        fm.start(stop, plant_set, ctrl_set, inputs)
        if "z" not in fm.to_ctrl:
            raise fmu.FmuError("the plant does not give the controller `z`")
        return fm, fm.to_ctrl.index("z"), fm.ctrl.vr(LOG), fm.ctrl.vr(ints)
    except BaseException:
        fm.close()
        raise


def _logged(fm, vr_log, vr_int):
    """The controller's logged Real outputs and the integer ones asked for."""
    return fm.ctrl.fmu.getReal(vr_log), fm.ctrl.fmu.getInteger(vr_int)


def _vehicle_settings(meta, p):
    """The plant's vehicle, initial state and h_max of one plan row."""
    return {"m": p["m"], "J[1]": p["J[1]"], "J[2]": p["J[2]"], "J[3]": p["J[3]"], "l_m": p["l_m"], "l_p": p["l_p"],
            "phi0": math.radians(p["initial_euler_deg[1]"]), "theta0": math.radians(p["initial_euler_deg[2]"]),
            "psi0": math.radians(p["initial_euler_deg[3]"]),
            "Omega0[1]": p["Omega0[1]"], "Omega0[2]": p["Omega0[2]"], "Omega0[3]": p["Omega0[3]"],
            "h_max": meta["h_max"]}


def fmu_settings(meta, p):
    """Plant and controller start values of one plan row (a dict column -> float)."""
    plant = _vehicle_settings(meta, p)
    plant.update({"servo_rate_max": math.radians(p["servo_rate_deg"]), "servo_tau": p["servo_tau"],
                  "motor_tau": p["motor_tau"]})
    ctrl = dict(SCENARIOS[meta["scenario"]]["controller"])
    if meta["controller_model"] == "matched":
        model = {k: p[k] for k in ["m", "J[1]", "J[2]", "J[3]", "l_m", "l_p"]}
    else:
        n = meta["nominal"]
        model = {"m": n["m"], "J[1]": n["J"][0], "J[2]": n["J"][1], "J[3]": n["J"][2], "l_m": n["l_m"],
                 "l_p": n["l_p"]}
    ctrl.update(model)
    for k in ["c_t", "c_d", "k_R[1]", "k_R[2]", "k_R[3]", "k_Omega[1]", "k_Omega[2]", "k_Omega[3]", "k_z", "k_v"]:
        ctrl[k] = p[k]
    return plant, ctrl


MASK64 = (1 << 64) - 1


def run_seed(seed, d):
    """`sim::campaign::run_seed` (docs/campaigns.md): the seed of draw `d`."""
    def mix(x):
        x = (x + 0x9E3779B97F4A7C15) & MASK64
        x = ((x ^ (x >> 30)) * 0xBF58476D1CE4E5B9) & MASK64
        x = ((x ^ (x >> 27)) * 0x94D049BB133111EB) & MASK64
        return x ^ (x >> 31)
    return mix(seed) ^ mix(((d + 1) * 0xD1B54A32D192ED03) & MASK64)


def _i32(x):
    """The 32-bit word `x` as an FMI Integer (two's complement)."""
    return x - (1 << 32) if x >= 1 << 31 else x


def realistic_settings(meta, p):
    """Plant and controller start values of one plan row of a realistic campaign: the plant
    in profile 1 (the unit drawn from its 64-bit seed, with the row's sensor errors), the
    controller in estimator mode on the arrivals, its reference clock from readiness."""
    rl = meta["realistic"]
    seed = run_seed(rl["unit_seed_base"], int(p["draw"]))
    plant = _vehicle_settings(meta, p)
    plant.update({"profile": 1, "seed": _i32(seed & 0xFFFFFFFF), "seed_hi": _i32(seed >> 32),
                  "realistic.gyro_sigma": p["gyro_sigma"], "realistic.gyro_turn_on_dps": p["gyro_turn_on_dps"],
                  "realistic.acc_sigma": p["acc_sigma"], "realistic.acc_offset_mg": p["acc_offset_mg"],
                  "realistic.imu_latency_s": p["imu_latency_s"], "realistic.drag[1]": p["drag"],
                  "realistic.drag[2]": p["drag"]})
    ctrl = dict(SCENARIOS[meta["scenario"]]["controller"])
    ctrl.update({k: p[k] for k in ["m", "J[1]", "J[2]", "J[3]", "l_m", "l_p"]})  # matched (checked natively)
    for k in ["c_t", "c_d", "k_R[1]", "k_R[2]", "k_R[3]", "k_Omega[1]", "k_Omega[2]", "k_Omega[3]", "k_z", "k_v",
              "k_p", "k_b"]:
        ctrl[k] = p[k]
    ctrl.update(rl["estimator"])
    ctrl.update({"use_estimator": True, "sensor_times": True})
    return plant, ctrl


FAULT_ESTIMATOR_NOT_READY = 4


def simulate(meta, p, ctrl_data, plant_data):
    """One closed-loop run of the two FMUs; returns the metrics dict (docs/campaigns.md)."""
    if meta.get("profile", "paper") == "realistic":
        return simulate_realistic(meta, p, ctrl_data, plant_data)
    period, duration = meta["control_period"], meta["duration"]
    steps = int(round(duration / period))
    sc = SCENARIOS[meta["scenario"]]
    z_d = sc["inputs"]["z_d"]
    plant_set, ctrl_set = fmu_settings(meta, p)
    fm, iz, vr_log, vr_int = _open(ctrl_data, plant_data, duration, plant_set, ctrl_set, sc["inputs"],
                                   ["saturation_bits", "faults"])
    with fm:
        acc = _Metrics(z_d)
        for k in range(steps + 1):
            t = k * period
            y, u = fm.exchange(t)
            c, (sat, flt) = _logged(fm, vr_log, vr_int)
            acc.add(t, y[iz], c, sat, flt, period, hold=k < steps)
            if k == steps:
                break
            fm.step(u, t, period)
        return acc.finish()


class _Metrics:
    """The metrics of docs/campaigns.md over the control instants, accumulated in the native
    engine's order (`MetricAcc`)."""

    def __init__(self, z_d):
        self.z_d, self.n, self.sum_sq, self.last_above, self.times = z_d, 0, 0.0, None, []
        self.saturated = self.faults = 0
        self.m = dict(max_att_err=0.0, final_att_err=0.0, final_alt_err=0.0, max_alt_err=0.0, max_thrust=0.0,
                      max_tilt=0.0, energy=0.0)

    def add(self, t, z, c, sat, flt, period, hold=True):
        """One instant at time `t`: altitude `z`, the controller's logged outputs `c`
        (e_R, Psi, f_l, f_r, beta_l, beta_r, P_l, P_r) and integer flags; its power counts
        over the interval that follows when `hold`."""
        m = self.m
        # |log(R_d^T R)| from |e_R| = 2 sin(angle) and Psi = 1 - cos(angle), as the closed loop
        e = math.atan2(math.sqrt(c[0] ** 2 + c[1] ** 2 + c[2] ** 2) / 2.0, 1.0 - c[3] / 2.0)
        alt = abs(z - self.z_d)
        self.sum_sq += e * e
        if e >= 1e-3:
            self.last_above = self.n
        self.times.append(t)
        self.n += 1
        m["max_att_err"] = max(m["max_att_err"], e)
        m["final_att_err"] = e
        m["final_alt_err"] = alt
        m["max_alt_err"] = max(m["max_alt_err"], alt)
        m["max_thrust"] = max(m["max_thrust"], c[4], c[5])
        m["max_tilt"] = max(m["max_tilt"], abs(c[6]), abs(c[7]))
        self.saturated += sat != 0
        self.faults += flt != 0
        if hold:
            m["energy"] += (c[8] + c[9]) * period

    def finish(self):
        m, n = self.m, max(self.n, 1)
        m["rms_att_err"] = math.sqrt(self.sum_sq / n)
        m["saturated_fraction"] = self.saturated / n
        m["fault_fraction"] = self.faults / n
        if self.last_above is None:
            m["settle_time"] = 0.0
        elif self.last_above + 1 < self.n:
            m["settle_time"] = self.times[self.last_above + 1]
        else:
            m["settle_time"] = INF
        return m


def simulate_realistic(meta, p, ctrl_data, plant_data):
    """One realistic run (bicopter-sim's realistic loop, docs/campaigns.md) through the two
    FMUs: stepped at the IMU period, the vehicle on the ground with the motors off until the
    estimator is ready, then `duration` s of flight, the metrics over the flight's control
    instants with its time counted from readiness."""
    rl = meta["realistic"]
    period, duration = meta["control_period"], meta["duration"]
    n_imu = rl["imu_samples_per_tick"]
    dt = period / n_imu
    inputs = SCENARIOS[meta["scenario"]]["inputs"]
    z_d = inputs["z_d"]
    plant_set, ctrl_set = realistic_settings(meta, p)
    stop = rl["ground_limit"] + duration + 1.0
    fm, iz, vr_log, vr_int = _open(ctrl_data, plant_data, stop, plant_set, ctrl_set, inputs,
                                   ["saturation_bits", "faults", "prearm"], need=("imu_time", "lidar_time"))
    with fm:
        acc = _Metrics(z_d)
        t_ready = None
        last_power = 0.0
        k = 0
        t = 0.0  # advances by the steps, as the FMUs' own time does (the native loop's clock)
        while True:
            for i in range(n_imu):
                tick = k * period  # the control instants
                y, u = fm.exchange(t)
                if i == 0:
                    c, (sat, flt, prearm) = _logged(fm, vr_log, vr_int)
                    if t_ready is None and not flt & FAULT_ESTIMATOR_NOT_READY:
                        t_ready = tick
                    if t_ready is None and tick > rl["ground_limit"]:
                        raise RuntimeError(f"the vehicle did not arm on the ground within "
                                           f"{rl['ground_limit']} s (prearm code {prearm})")
                    if t_ready is not None:
                        acc.add(tick - t_ready, y[iz], c, sat, flt, period)
                        last_power = (c[8] + c[9]) * period
                        if tick - t_ready >= duration - 1e-9:
                            # the last instant's power is not held over an interval
                            acc.m["energy"] -= last_power
                            return acc.finish()
                fm.step(u, t, dt)
                t += dt
            k += 1


def fmt(x):
    """A float as both engines write it: the shortest round trip, as Python's repr writes it
    (the native engine's sim::campaign::num writes the same text)."""
    if isinstance(x, bool):
        return "true" if x else "false"
    if math.isnan(x):
        return "NaN"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return repr(float(x))


FINITE = ["rms_att_err", "max_att_err", "final_att_err", "max_alt_err", "max_thrust", "max_tilt", "energy"]


def result_row(meta, plan_row, metrics, error):
    """The results row of a plan row (strings, the native schema)."""
    if metrics is not None and not all(math.isfinite(metrics[k]) for k in FINITE):
        error = "non-finite metric"
    success = (error == "" and metrics["final_att_err"] < meta["success_threshold"]
               and metrics["fault_fraction"] == 0.0)
    out = list(plan_row)
    for name in meta["metrics"]:
        if name == "success":
            out.append(fmt(success))
        else:
            out.append(fmt(NAN if metrics is None else metrics[name]))
    out.append(error.replace("\n", " ").replace("\r", " "))
    out.append(meta["spec_sha256"])
    return out


def run_batch(rows, meta, fmus):
    """A task: the runs of `rows` (plan rows as strings); every run gives one results row."""
    header = meta["plan_header"]
    out = []
    for r in rows:
        p = {h: float(v) for h, v in zip(header[3:], r[3:])}
        p["draw"] = int(r[2])
        try:
            m, err = simulate(meta, p, fmus["controller"], fmus["plant"]), ""
        except Exception as e:  # noqa: BLE001 - an FMU error fails its run, not the campaign
            m, err = None, f"{type(e).__name__}: {e}"
        out.append(result_row(meta, r, m, err))
    return out


# ---------------------------------------------------------------- client side

def read_results(path, header, sha256):
    """Run ids already in `path` (a last row cut short is dropped from the file); a row
    written by another spec (its last column, `spec_sha256`, is not `sha256`) is refused."""
    done = set()
    if not os.path.exists(path):
        return done
    with open(path, newline="") as f:
        text = f.read()
    lines = text.splitlines(keepends=True)
    if not lines:
        return done
    if next(csv.reader([lines[0]])) != header:
        raise SystemExit(f"{path}: its columns differ from this spec's results: choose another --out")
    good = len(lines[0])
    for i, line in enumerate(lines[1:], 1):
        rec = next(csv.reader([line]), [])
        if len(rec) == len(header) and line.endswith("\n") and rec[0].isdigit():
            if rec[-1] != sha256:
                raise SystemExit(f"{path}: run {rec[0]} was written by the spec with sha256 {rec[-1]}..., not this one "
                                 f"({sha256}...): choose another --out, or remove the directory")
            done.add(int(rec[0]))
            good += len(line)
        elif i == len(lines) - 1:
            with open(path, "r+b") as f:
                f.truncate(len(text[:good].encode()))
            print(f"{path}: dropped a last record cut short", file=sys.stderr)
        else:
            raise SystemExit(f"{path}: malformed record on line {i + 1}: not a file this engine wrote")
    return done


def native_tool(args):
    exe = args.bicopter_sim
    if not os.path.exists(exe):
        raise SystemExit(f"{exe}: not built (cargo build --release -p sim)")
    return exe


def plan(args):
    """Validates the spec and writes OUT/plan/plan.{csv,json} through the native tool."""
    d = os.path.join(args.out, "plan")
    r = subprocess.run([native_tool(args), "campaign", args.spec, "--plan-only", "--out", d],
                       capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit(r.stderr.strip() or f"bicopter-sim campaign --plan-only failed ({r.returncode})")
    with open(os.path.join(d, "plan.json")) as f:
        meta = json.load(f)
    with open(os.path.join(d, "plan.csv"), newline="") as f:
        rd = csv.reader(f)
        meta["plan_header"] = next(rd)
        rows = list(rd)
    fmu_engine = getattr(args, "engine", "fmu") == "fmu"
    if fmu_engine and (meta["direct_wrench"] or meta["scenario"] not in ATTITUDE_SCENARIOS):
        raise SystemExit(f"scenario `{meta['scenario']}`: the FMU loop runs {', '.join(ATTITUDE_SCENARIOS)} "
                         "(no direct-wrench input on the plant FMU, no position scenarios); use the native engine "
                         "(--engine native)")
    if len(rows) != meta["total_runs"]:
        raise SystemExit(f"plan has {len(rows)} rows, expected {meta['total_runs']}")
    return meta, rows


REALISTIC_NEEDS = {
    "plant": ["profile", "seed_hi", "imu_time", "lidar_time", "realistic.imu_latency_s", "realistic.drag[1]"],
    "controller": ["use_estimator", "sensor_times", "imu_time", "lidar_time", "k_p", "k_b"],
}


def check_realistic(args, meta):
    """A realistic campaign needs the plan's `realistic` block and FMUs with the realistic
    loop's variables: checked once before any worker starts (a stale build would otherwise
    fail every run, and a rerun would skip those failed rows)."""
    if meta.get("profile", "paper") != "realistic" or args.engine == "native":
        return
    if "realistic" not in meta:
        raise SystemExit(f"{args.bicopter_sim}: its plan has no `realistic` block; rebuild it "
                         "(cargo build --release -p sim)")
    from fmpy import read_model_description

    for kind, path in (("plant", args.plant), ("controller", args.controller)):
        names = {v.name for v in read_model_description(path).modelVariables}
        missing = [n for n in REALISTIC_NEEDS[kind] if n not in names]
        if missing:
            raise SystemExit(f"{path}: no variable {', '.join(missing)} for the realistic loop; rebuild the FMUs "
                             "(scripts/build_fmus.sh)")


def lock_out_dir(out):
    """The out directory's advisory lock, OUT/.lock (flock, the native engine's too), held
    while the returned file is open: a second campaign on the directory is refused."""
    import fcntl

    os.makedirs(out, exist_ok=True)
    path = os.path.join(out, ".lock")
    f = open(path, "a")
    try:
        fcntl.flock(f.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        f.close()
        raise SystemExit(f"{out} is in use by another campaign (it holds {path}): wait for it to end, "
                         "or choose another --out") from None
    return f


def check_spec_copy(args, meta):
    """Refuses an out directory of another spec: its spec.toml differs, or its rows carry
    another spec's hash; copies the spec there if it is missing."""
    os.makedirs(args.out, exist_ok=True)
    # bytes, not text: the copy must hash as the spec does (CRLF kept)
    with open(args.spec, "rb") as f:
        text = f.read()
    path = os.path.join(args.out, "spec.toml")
    results = os.path.join(args.out, "results.csv")
    if os.path.exists(path):
        with open(path, "rb") as f:
            if f.read() != text:
                raise SystemExit(f"{args.out} holds a campaign of another spec ({path} differs): "
                                 "choose another --out, or remove the directory (its results belong to the old spec)")
    else:
        # every row there (if any) is this spec's: the copy was lost, not the spec changed
        read_results(results, meta["results_header"], meta["spec_sha256"])
        tmp = path + f".tmp{os.getpid()}"
        with open(tmp, "wb") as f:
            f.write(text)
        os.replace(tmp, path)


def run_native_shard(batch, spec_text, tool):
    """A task of `--engine native`: the plan rows `batch` run by the native tool on this
    worker (`bicopter-sim campaign SPEC --runs A..B`, one call per run of consecutive ids),
    their results rows in order. The spec travels as text, written to the worker's own
    local directory for the call."""
    import tempfile

    from bicopter_tools.fmu import _scratch_dir

    ids = [int(r[0]) for r in batch]
    ranges, start = [], ids[0]
    for a, b in zip(ids, ids[1:] + [None]):
        if b != a + 1:
            ranges.append((start, a + 1))
            start = b
    with tempfile.NamedTemporaryFile("w", suffix=".toml", dir=_scratch_dir(), delete=False) as f:
        f.write(spec_text)
        path = f.name
    try:
        out = []
        for a, b in ranges:
            r = subprocess.run([tool, "campaign", path, "--runs", f"{a}..{b}", "--threads", "1"],
                               capture_output=True, text=True)
            if r.returncode != 0:
                raise RuntimeError(f"{tool} campaign --runs {a}..{b}: {r.stderr.strip()}")
            out.extend(csv.reader(r.stdout.splitlines()))
        return out
    finally:
        os.unlink(path)


# how many times a batch whose FMU archives were lost is sent again before its runs fail
MAX_RESUBMIT = 3


def run_campaign(client, args, meta, rows, on_result=None):
    """Submits the pending runs as batches, appends every result row as it arrives.
    Returns (completed now, runs recorded as failed because their task failed)."""
    from dask.distributed import as_completed

    results = os.path.join(args.out, "results.csv")
    header = meta["results_header"]
    done = read_results(results, header, meta["spec_sha256"])
    pending = [r for r in rows if int(r[0]) not in done]
    if args.max_runs is not None:
        pending = pending[: args.max_runs]
    batches = [pending[i:i + args.batch] for i in range(0, len(pending), args.batch)]
    fresh = not os.path.exists(results) or os.path.getsize(results) == 0
    f = open(results, "a", newline="")
    w = csv.writer(f, lineterminator="\n")
    if fresh:
        w.writerow(header)
        f.flush()
    bar = None
    if not args.quiet:
        from tqdm import tqdm
        bar = tqdm(total=len(rows), initial=len(done), unit="run", desc=meta["scenario"], file=sys.stderr)
    completed = lost = 0
    # the batches in flight; a batch's future is released once its rows are written, so
    # that a worker lost later makes the scheduler recompute nothing already written
    live = set()
    archives = {}

    def scatter():
        # unique keys (hash=False): a second campaign on the same client must not meet the
        # keys of the first one's archives while the scheduler releases them; no broadcast
        # (it can hang forever replicating, dask/distributed#4907): a worker fetches them
        return client.scatter(archives, hash=False)

    try:
        if args.engine == "native":
            # the native tool on each worker, on contiguous run ids: the rows of a local run
            with open(args.spec) as fs:
                spec_text = fs.read()
            futures = client.map(run_native_shard, batches, spec_text=spec_text, tool=os.path.abspath(native_tool(args)),
                                 retries=args.retries, pure=False)
        else:
            with open(args.controller, "rb") as fc, open(args.plant, "rb") as fp:
                archives.update(controller=fc.read(), plant=fp.read())
            fmus = scatter()
            futures = client.map(run_batch, batches, meta=meta, fmus=fmus, retries=args.retries, pure=False)
        index = {fut.key: (b, 0) for fut, b in zip(futures, batches)}
        live.update(futures)
        pending_futures = as_completed(futures)
        del futures
        for fut in pending_futures:
            batch, resubmitted = index.pop(fut.key)
            live.discard(fut)
            try:
                out = fut.result()
            except Exception as e:  # noqa: BLE001 - a lost worker or a crash: the batch's runs fail
                if args.engine == "fmu" and "lost dependencies" in str(e) and resubmitted < MAX_RESUBMIT:
                    # the archives were lost with a worker (or released under it): send them
                    # again and run the batch anew; its rows are not written twice
                    print(f"a batch of {len(batch)} runs lost its FMU archives; sending it again "
                          f"({resubmitted + 1}/{MAX_RESUBMIT})", file=sys.stderr)
                    fmus = scatter()
                    again = client.submit(run_batch, batch, meta=meta, fmus=fmus, retries=args.retries, pure=False)
                    index[again.key] = (batch, resubmitted + 1)
                    live.add(again)
                    pending_futures.add(again)
                    fut.release()
                    continue
                out = [result_row(meta, r, None, f"task failed: {type(e).__name__}: {e}") for r in batch]
                lost += len(out)
            for row in out:
                w.writerow(row)
            f.flush()
            fut.release()
            del fut
            completed += len(out)
            if bar is not None:
                bar.update(len(out))
            if on_result is not None:
                on_result(completed)
    except KeyboardInterrupt:
        print(f"interrupt: cancelling; {completed} runs of this session are in {results}; rerun to resume",
              file=sys.stderr)
        client.cancel(list(live))
        raise
    finally:
        f.close()
        if bar is not None:
            bar.close()
    return completed, lost


def summarise(args):
    r = subprocess.run([native_tool(args), "campaign", args.spec, "--summary-only", "--out", args.out],
                       capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit(r.stderr.strip())


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("spec", help="campaign spec (TOML, docs/campaigns.md)")
    ap.add_argument("--out", required=True, help="output directory (results.csv, summary.json, plan/)")
    ap.add_argument("--scheduler", help="address of an existing Dask scheduler (default: a LocalCluster)")
    ap.add_argument("--engine", choices=["fmu", "native"], default="fmu",
                    help="fmu: the two FMUs closed by FMPy on each worker (default; a user's own plant FMU); "
                         "native: bicopter-sim campaign --runs A..B on each worker (every scenario, the rows of a "
                         "local native run; the workers need the bicopter-sim binary at --bicopter-sim)")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="LocalCluster worker processes")
    ap.add_argument("--worker-timeout", type=float, default=60.0,
                    help="seconds to wait for a first worker to join --scheduler before giving up (default 60)")
    ap.add_argument("--batch", type=int, default=0, help="runs per task (default: about 4 tasks per worker)")
    ap.add_argument("--retries", type=int, default=2, help="retries of a task that raised (Dask retries=)")
    ap.add_argument("--max-runs", type=int, help="stop after this many new runs (rerun to resume)")
    ap.add_argument("--controller", default=os.path.join(ROOT, "dist", "BicopterController.fmu"))
    ap.add_argument("--plant", default=os.path.join(ROOT, "dist", "BicopterPlant.fmu"))
    ap.add_argument("--bicopter-sim", default=os.path.join(ROOT, "target", "release", "bicopter-sim"))
    ap.add_argument("--quiet", action="store_true", help="no progress bar")
    args = ap.parse_args(argv)
    if not 1 <= args.workers <= 256:
        ap.error(f"--workers {args.workers}: must be in [1, 256]")
    if not (math.isfinite(args.worker_timeout) and 0.1 <= args.worker_timeout <= 86400):
        ap.error(f"--worker-timeout {args.worker_timeout}: must be in [0.1, 86400] s")
    if not 0 <= args.batch <= MAX_BATCH:
        ap.error(f"--batch {args.batch}: must be in [0, {MAX_BATCH}]")
    if not 0 <= args.retries <= 10:
        ap.error(f"--retries {args.retries}: must be in [0, 10]")
    if args.max_runs is not None and args.max_runs < 0:
        ap.error("--max-runs must be >= 0")
    for p in (args.controller, args.plant) if args.engine == "fmu" else ():
        if not os.path.isfile(p):
            ap.error(f"{p}: no such FMU (build ours with scripts/build_fmus.sh)")
    return args


def main(argv=None, client=None, on_result=None):
    args = parse_args(argv)
    meta, rows = plan(args)  # the spec is validated here, before any worker starts
    check_realistic(args, meta)
    lock = lock_out_dir(args.out)  # held until the campaign and its summary are written
    try:
        check_spec_copy(args, meta)
        return run_locked(args, meta, rows, client, on_result)
    finally:
        lock.close()


def wait_for_a_worker(client, timeout):
    """Returns once the cluster has a worker; a scheduler that gets none within `timeout`
    seconds is an error that says so (a client would otherwise wait at 0 % without a word)."""
    try:
        client.wait_for_workers(1, timeout=timeout)
    except TimeoutError:
        raise SystemExit(f"no Dask worker joined the scheduler {client.scheduler.address} within {timeout:g} s: "
                         "start workers (`dask worker ADDRESS`), check the address, or raise --worker-timeout") from None


def run_locked(args, meta, rows, client, on_result):
    """The campaign on a cluster (`client`, or a LocalCluster of --workers), then its summary."""
    own = None
    if client is None:
        from dask.distributed import Client, LocalCluster

        if args.scheduler:
            client = own = Client(args.scheduler)
        else:
            cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                                   dashboard_address=None)
            client = own = Client(cluster)
    t0 = time.perf_counter()
    try:
        wait_for_a_worker(client, args.worker_timeout)
        if args.batch == 0:  # about 4 tasks per worker of the cluster we got
            workers = max(1, len(client.scheduler_info().get("workers", {})) or args.workers)
            args.batch = max(1, min(MAX_BATCH, math.ceil(len(rows) / (4 * workers))))
        completed, lost = run_campaign(client, args, meta, rows, on_result)
    finally:
        if own is not None:
            cluster = own.cluster
            own.close()
            if cluster is not None and not args.scheduler:
                cluster.close()
    dt = time.perf_counter() - t0
    summarise(args)
    import platform

    if own is None:  # the caller's client, still open
        workers = len(client.scheduler_info().get("workers", {}))
    else:
        workers = None if args.scheduler else args.workers
    session = {"engine": f"dask-{args.engine}", "host": platform.node(), "workers": workers,
               "cores": os.cpu_count(), "seconds": dt, "runs_now": completed, "recorded_failed": lost}
    tmp = os.path.join(args.out, f"session.json.tmp{os.getpid()}")
    with open(tmp, "w") as f:
        json.dump(session, f, indent=2)
    os.replace(tmp, os.path.join(args.out, "session.json"))
    print(f"{completed} runs in {dt:.2f} s ({completed / max(dt, 1e-9):.1f} runs/s), {lost} recorded as failed "
          f"with their task -> {os.path.join(args.out, 'results.csv')}", file=sys.stderr)
    return completed, lost


def cli():
    """The command line: `main`, with Ctrl-C exiting 130 once the completed rows are kept."""
    try:
        main()
    except KeyboardInterrupt:
        sys.exit(130)


if __name__ == "__main__":
    cli()
