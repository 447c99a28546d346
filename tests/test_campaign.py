"""Campaigns: the distributed engine (Dask + the two FMUs) against the native one on the same
spec, per run id; FMU errors and a lost worker recorded, never missing; Ctrl-C on the native
engine keeps every completed row and a rerun completes the campaign."""
import csv
import hashlib
import json
import math
import os
import signal
import subprocess
import sys
import time

import pytest

from bicopter_tools import ROOT
from bicopter_tools import campaign, fmu

BIN = os.path.join(ROOT, "target", "release", "bicopter-sim")
SMALL = os.path.join(ROOT, "campaigns", "small.toml")


@pytest.fixture(scope="module")
def client():
    from dask.distributed import Client, LocalCluster

    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    c = Client(cluster)
    yield c
    c.close()
    cluster.close()


def load(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], {int(r[0]): r for r in rows[1:]}


def native(spec, out):
    subprocess.run([BIN, "campaign", str(spec), "--out", str(out), "-q"], check=True, capture_output=True)
    return load(os.path.join(out, "results.csv"))


def dask_args(fmus, spec, out, *extra):
    return [str(spec), "--out", str(out), "--quiet", "--controller", fmus["controller"], "--plant", fmus["plant"],
            *extra]


def assert_rows_equal(header, a, b, tol=1e-9):
    for c, name in enumerate(header):
        if name == "error":  # the engines word their errors differently; both fail or neither
            assert bool(a[c]) == bool(b[c]), (a[0], a[c], b[c])
        elif name in ("success", "spec_sha256"):
            assert a[c] == b[c], (a[0], name)
        else:
            x, y = float(a[c]), float(b[c])
            if math.isnan(x) or math.isinf(x):
                assert (math.isnan(x) and math.isnan(y)) or x == y, (a[0], name, x, y)
            else:
                assert abs(x - y) <= tol * max(1.0, abs(x)), (a[0], name, x, y)
            # one value, one text (shortest round trip, as Python's repr): files compare with cmp
            if x == y or (math.isnan(x) and math.isnan(y)):
                assert a[c] == b[c], (a[0], name, a[c], b[c])


def both_engines(fmus, client, spec, tmp_path):
    """A 200-run spec on both engines: the same rows per run id (metrics to 1e-9)."""
    h_n, nat = native(spec, tmp_path / "native")
    completed, lost = campaign.main(dask_args(fmus, spec, tmp_path / "dask", "--batch", "10"), client=client)
    assert (completed, lost) == (200, 0)
    h_d, dsk = load(tmp_path / "dask" / "results.csv")
    assert h_n == h_d
    assert sorted(nat) == sorted(dsk) == list(range(200))
    for i in nat:
        assert_rows_equal(h_n, nat[i], dsk[i])
    return h_n, nat, dsk


def test_dask_fmu_engine_equals_the_native_engine_per_run_id(fmus, client, tmp_path):
    h_n, nat, _ = both_engines(fmus, client, SMALL, tmp_path)
    # the spec varies things that matter: not every run is the same, and some saturate
    settle = {nat[i][h_n.index("settle_time")] for i in nat}
    assert len(settle) > 10
    assert any(float(nat[i][h_n.index("saturated_fraction")]) > 0 for i in nat)
    # both summaries come from the same code
    assert os.path.exists(tmp_path / "dask" / "summary.json")


def test_an_fmu_error_fails_its_run_and_not_the_batch(fmus, tmp_path):
    meta, rows = campaign.plan(campaign.parse_args(dask_args(fmus, SMALL, tmp_path)))
    with open(fmus["controller"], "rb") as f:
        ctrl = f.read()
    with open(fmus["plant"], "rb") as f:
        plant = f.read()
    # a plant FMU without the plant's variables: every run fails with the FMU's complaint
    out = campaign.run_batch(rows[:2], meta, {"controller": ctrl, "plant": ctrl})
    h = meta["results_header"]
    assert len(out) == 2
    for r in out:
        assert r[h.index("success")] == "false"
        assert "has no variable" in r[h.index("error")]
        assert r[h.index("energy")] == "NaN"
    # the good FMUs in the same process (extracted once, cached) still run
    good = campaign.run_batch(rows[:2], meta, {"controller": ctrl, "plant": plant})
    assert [r[h.index("error")] for r in good] == ["", ""]
    assert len(fmu.cached_archives()) == 2


def test_a_lost_worker_leaves_no_run_missing(fmus, client, tmp_path):
    spec = tmp_path / "s.toml"
    spec.write_text('scenario = "stabilise-geometric"\nruns = 40\nseed = 3\nduration = 3.0\n'
                    '[params.m]\ndist = "uniform"\nlo = 4.0\nhi = 5.5\n')
    h, nat = native(spec, tmp_path / "native")
    pids = client.run(os.getpid)
    killed = []

    def kill_one(done):
        if not killed and done >= 4:
            pid = list(pids.values())[0]
            os.kill(pid, signal.SIGKILL)
            killed.append(pid)

    completed, lost = campaign.main(dask_args(fmus, spec, tmp_path / "dask", "--batch", "4"), client=client,
                                    on_result=kill_one)
    assert killed, "the worker was not killed"
    _, dsk = load(tmp_path / "dask" / "results.csv")
    assert sorted(dsk) == list(range(40)), "a run id is missing or duplicated"
    for i in dsk:
        err = dsk[i][h.index("error")]
        if err:  # recorded as failed with its reason
            assert err.startswith("task failed") and dsk[i][h.index("success")] == "false"
        else:  # retried on the surviving or restarted worker: the native result
            assert_rows_equal(h, nat[i], dsk[i])
    print(f"worker {killed[0]} killed: {completed} runs recorded, {lost} as failed")


def test_a_bad_spec_fails_before_any_worker_starts(fmus, tmp_path):
    spec = tmp_path / "bad.toml"
    spec.write_text('scenario = "stabilise-geometric"\nruns = 5\nseed = 1\n[params.m]\ndist = "normal"\n'
                    'mean = 4.7\nstd = -1.0\n')
    with pytest.raises(SystemExit) as e:
        campaign.main(dask_args(fmus, spec, tmp_path / "out"))
    assert "[params.m] std = -1" in str(e.value)
    assert not (tmp_path / "out" / "results.csv").exists()
    spec.write_text('scenario = "stabilise-geometric"\nruns = 5\nseed = 1\n[grid]\nk_R = []\n')
    with pytest.raises(SystemExit) as e:
        campaign.main(dask_args(fmus, spec, tmp_path / "out"))
    assert "[grid] k_R" in str(e.value)
    for scenario in ["almost-global", "position-step", "figure-eight"]:
        # a direct-wrench scenario, and the position scenarios the plan does not carry
        spec.write_text(f'scenario = "{scenario}"\nruns = 5\nseed = 1\n')
        with pytest.raises(SystemExit) as e:
            campaign.main(dask_args(fmus, spec, tmp_path / "out2"))
        assert "use the native engine" in str(e.value), scenario
    # the realistic profile's own rules are the native tool's: refused before any worker starts
    spec.write_text('scenario = "hover-drift"\nruns = 5\nseed = 1\nprofile = "realistic"\n')
    with pytest.raises(SystemExit) as e:
        campaign.main(dask_args(fmus, spec, tmp_path / "out3"))
    assert 'controller_model = "matched"' in str(e.value)
    assert not (tmp_path / "out3" / "results.csv").exists()


def test_one_campaign_per_out_dir_and_no_rows_without_their_spec(fmus, tmp_path):
    """The Dask engine takes the native engine's lock (OUT/.lock): while the native engine
    holds it, a Dask campaign on the directory is refused before any worker starts; and
    rows of another spec are refused by the hash they carry (on both engines)."""
    import fcntl

    spec = tmp_path / "s.toml"
    spec.write_text('scenario = "stabilise-geometric"\nruns = 4\nseed = 1\nduration = 1.0\n')
    out = tmp_path / "out"
    out.mkdir()
    with open(out / ".lock", "a") as held:
        fcntl.flock(held.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        with pytest.raises(SystemExit) as e:
            campaign.main(dask_args(fmus, spec, out))
        assert "in use by another campaign" in str(e.value)
        assert not (out / "results.csv").exists()
        # and the lock the Dask engine takes is the one the native engine respects
        r = subprocess.run([BIN, "campaign", str(spec), "-q", "--out", str(out)], capture_output=True, text=True)
        assert r.returncode != 0 and "in use by another campaign" in r.stderr, r.stderr
    subprocess.run([BIN, "campaign", str(spec), "-q", "--out", str(out)], check=True, capture_output=True)
    (out / "spec.toml").unlink()
    other = tmp_path / "other.toml"
    other.write_text('scenario = "stabilise-geometric"\nruns = 4\nseed = 2\nduration = 1.0\n')
    with pytest.raises(SystemExit) as e:
        campaign.main(dask_args(fmus, other, out))
    assert "written by the spec with sha256" in str(e.value)
    # nor when the copy is edited into the new spec: the rows carry the spec they came from
    (out / "spec.toml").write_text(other.read_text())
    with pytest.raises(SystemExit) as e:
        campaign.main(dask_args(fmus, other, out))
    assert "written by the spec with sha256" in str(e.value)
    # the hash is that of `sha256sum spec.toml`, in every row
    rows = list(csv.reader(open(out / "results.csv")))
    assert rows[0][-1] == "spec_sha256"
    assert {r[-1] for r in rows[1:]} == {hashlib.sha256(spec.read_bytes()).hexdigest()[:16]}


def test_a_scheduler_without_workers_is_an_error_that_says_so(fmus, tmp_path):
    """A cluster that never gets a worker: the client gives up after --worker-timeout with a
    message naming the scheduler, instead of waiting at 0 %."""
    from dask.distributed import Client, LocalCluster

    spec = tmp_path / "s.toml"
    spec.write_text('scenario = "stabilise-geometric"\nruns = 4\nseed = 1\nduration = 1.0\n')
    with LocalCluster(n_workers=0, processes=True, dashboard_address=None) as cluster, Client(cluster) as c:
        t0 = time.perf_counter()
        with pytest.raises(SystemExit) as e:
            campaign.main(dask_args(fmus, spec, tmp_path / "out", "--worker-timeout", "2"), client=c)
        waited = time.perf_counter() - t0
    assert "no Dask worker joined the scheduler" in str(e.value) and cluster.scheduler_address in str(e.value)
    assert waited < 60, waited


def test_workers_extract_the_fmus_in_their_own_local_directory(fmus, tmp_path):
    """Each worker extracts the FMU archives under its --local-directory (which it removes
    when it closes), not in the system temp directory."""
    import tempfile

    from dask.distributed import Client, LocalCluster

    def ours():
        return {d for d in os.listdir(tempfile.gettempdir()) if d.startswith("bicopter-fmu-")}

    before = ours()
    spec = tmp_path / "s.toml"
    spec.write_text('scenario = "stabilise-geometric"\nruns = 8\nseed = 1\nduration = 1.0\n')
    local = tmp_path / "workers"
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                      local_directory=str(local)) as cluster, Client(cluster) as c:
        assert campaign.main(dask_args(fmus, spec, tmp_path / "out", "--batch", "2"), client=c) == (8, 0)
        inside = [p for p in local.rglob("bicopter-fmu-*") if p.is_dir()]
        assert len(inside) >= 2, inside  # both archives, in some worker's directory
    assert ours() == before, ours() - before
    assert not [p for p in local.rglob("bicopter-fmu-*")], "left behind after the workers closed"


def test_a_batch_is_released_once_its_rows_are_written(fmus, client, tmp_path):
    """The client holds a batch's future only until its rows are written: a worker lost
    later makes the scheduler recompute only batches not yet written (before, every batch
    stayed held to the end, and a lost worker's already written batches ran again)."""
    spec = tmp_path / "s.toml"
    spec.write_text('scenario = "stabilise-geometric"\nruns = 16\nseed = 1\nduration = 1.0\n')
    held = []

    def count(completed):
        held.append((completed, sum(1 for k in client.futures if str(k).startswith("run_batch"))))

    assert campaign.main(dask_args(fmus, spec, tmp_path / "out", "--batch", "2"), client=client,
                         on_result=count) == (16, 0)
    # after each batch of 2 runs is written, the client holds only the batches still to come
    # (and perhaps the one just written: a release reaches the client's loop asynchronously)
    assert all(h <= (16 - c) // 2 + 1 for c, h in held), held
    assert held[-1][1] <= 1, held


def test_the_native_engine_on_dask_writes_the_rows_of_a_local_native_run(fmus, client, tmp_path):
    """`--engine native`: the plan in contiguous run-id shards, each a `bicopter-sim campaign
    --runs A..B` on a worker; 10^4 runs, byte for byte the rows of the local native engine
    (header included), and a position scenario, which the FMU loop refuses, runs too."""
    spec = tmp_path / "s.toml"
    spec.write_text('scenario = "stabilise-geometric"\nruns = 5000\nseed = 3\nduration = 1.0\n'
                    '[grid]\nk_Omega = [1.5, 2.5]\n[params.m]\ndist = "normal"\nmean = 4.7\nstd = 0.4\n'
                    '[params."initial_euler_deg[1]"]\ndist = "uniform"\nlo = -60.0\nhi = 60.0\n')
    subprocess.run([BIN, "campaign", str(spec), "--out", str(tmp_path / "local"), "-q"], check=True, capture_output=True)
    completed, lost = campaign.main([str(spec), "--out", str(tmp_path / "dask"), "--quiet", "--engine", "native"],
                                    client=client)
    assert (completed, lost) == (10_000, 0)

    def lines(d):
        text = (d / "results.csv").read_text().splitlines()
        return text[0], sorted(text[1:], key=lambda line: int(line.split(",", 1)[0]))

    assert lines(tmp_path / "dask") == lines(tmp_path / "local")
    session = json.loads((tmp_path / "dask" / "session.json").read_text())
    assert session["engine"] == "dask-native" and session["runs_now"] == 10_000 and session["workers"] == 2
    pos = tmp_path / "pos.toml"
    pos.write_text('scenario = "position-step"\nruns = 4\nseed = 1\nduration = 4.0\n')
    assert campaign.main([str(pos), "--out", str(tmp_path / "pos"), "--quiet", "--engine", "native"],
                         client=client) == (4, 0)


def test_native_ctrl_c_keeps_every_completed_row_and_a_rerun_completes(fmus, tmp_path):
    spec = tmp_path / "s.toml"
    spec.write_text('scenario = "stabilise-geometric"\nruns = 3000\nseed = 9\nduration = 3.0\n'
                    '[params.l_p]\ndist = "uniform"\nlo = 0.1\nhi = 0.2\n')
    out = tmp_path / "out"
    p = subprocess.Popen([BIN, "campaign", str(spec), "--out", str(out), "-q", "--threads", "2"],
                         stderr=subprocess.PIPE, text=True)
    results = out / "results.csv"
    deadline = time.time() + 60
    while time.time() < deadline and (not results.exists() or results.stat().st_size < 20_000):
        time.sleep(0.05)
    p.send_signal(signal.SIGINT)
    err = p.communicate(timeout=60)[1]
    assert p.returncode == 130, err
    assert "interrupted" in err
    text = results.read_text()
    assert text.endswith("\n")
    h, part = load(results)
    assert 0 < len(part) < 3000, len(part)
    assert all(len(r) == len(h) for r in part.values())
    r = subprocess.run([BIN, "campaign", str(spec), "--out", str(out), "-q"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert f"{len(part)} resumed" in r.stderr
    _, full = load(results)
    assert sorted(full) == list(range(3000))
    with open(results) as f:
        assert sum(1 for _ in f) == 3001  # no duplicates
    for i in part:
        assert part[i] == full[i]


def test_dask_engine_resumes_to_the_rows_of_an_uninterrupted_run(fmus, client, tmp_path):
    spec = tmp_path / "s.toml"
    spec.write_text('scenario = "hover-drift"\nruns = 24\nseed = 4\nduration = 2.0\n'
                    '[params.motor_tau]\ndist = "uniform"\nlo = 0.0\nhi = 0.05\n')
    h, nat = native(spec, tmp_path / "native")
    out = tmp_path / "dask"
    completed, _ = campaign.main(dask_args(fmus, spec, out, "--batch", "3", "--max-runs", "10"), client=client)
    assert completed == 10
    with open(out / "results.csv", "a") as f:
        f.write("23,0,23,4.7,0.36")  # a row cut short by a kill
    completed, _ = campaign.main(dask_args(fmus, spec, out, "--batch", "3"), client=client)
    assert completed == 14
    _, dsk = load(out / "results.csv")
    assert sorted(dsk) == list(range(24))
    for i in nat:
        assert_rows_equal(h, nat[i], dsk[i])


def test_a_task_whose_worker_dies_past_the_allowed_failures_is_recorded_as_failed(fmus, tmp_path):
    import dask
    from dask.distributed import Client, LocalCluster

    spec = tmp_path / "s.toml"
    spec.write_text('scenario = "stabilise-geometric"\nruns = 24\nseed = 8\nduration = 3.0\n'
                    '[params.m]\ndist = "uniform"\nlo = 4.0\nhi = 5.5\n')
    h, nat = native(spec, tmp_path / "native")
    # no second chance: the scheduler gives up on a task the first time its worker dies
    with dask.config.set({"distributed.scheduler.allowed-failures": 0}):
        with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
                Client(cluster) as c:
            pids = list(c.run(os.getpid).values())
            killed = []

            def kill_one(done):
                if not killed:
                    os.kill(pids[0], signal.SIGKILL)
                    killed.append(pids[0])

            completed, lost = campaign.main(dask_args(fmus, spec, tmp_path / "dask", "--batch", "3"), client=c,
                                            on_result=kill_one)
    _, dsk = load(tmp_path / "dask" / "results.csv")
    assert sorted(dsk) == list(range(24)), "a run id is missing or duplicated"
    failed = [i for i in dsk if dsk[i][h.index("error")]]
    assert lost == len(failed) > 0, (lost, failed)
    for i in dsk:
        if i in failed:
            assert "task failed" in dsk[i][h.index("error")] and "KilledWorker" in dsk[i][h.index("error")]
            assert dsk[i][h.index("success")] == "false"
        else:
            assert_rows_equal(h, nat[i], dsk[i])
    print(f"{lost} runs recorded as failed with their killed task")


def test_dask_engine_ctrl_c_keeps_every_completed_row_and_a_rerun_completes(fmus, tmp_path):
    # 10 s runs (about 0.1 s each through FMPy): the interrupt after 8 rows comes with most
    # of the 60 still to run, however fast the host
    spec = tmp_path / "s.toml"
    spec.write_text('scenario = "stabilise-geometric"\nruns = 60\nseed = 12\nduration = 10.0\n'
                    '[params.l_p]\ndist = "uniform"\nlo = 0.1\nhi = 0.2\n')
    h, nat = native(spec, tmp_path / "native")
    out = tmp_path / "dask"
    cmd = [sys.executable, os.path.join(ROOT, "scripts", "campaign.py"),
           *dask_args(fmus, spec, out, "--workers", "1", "--batch", "2")]
    # SIGINT back to its default in the child: Python ignores Ctrl-C for good when it starts
    # with SIGINT ignored, as under a shell that runs the suite in the background
    p = subprocess.Popen(cmd, stderr=subprocess.PIPE, stdout=subprocess.DEVNULL, text=True,
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    results = out / "results.csv"
    deadline = time.time() + 90
    while time.time() < deadline and (not results.exists() or results.read_text().count("\n") < 8):
        time.sleep(0.05)
    p.send_signal(signal.SIGINT)
    err = p.communicate(timeout=90)[1]
    assert p.returncode == 130, err
    _, part = load(results)
    assert 0 < len(part) < 60, len(part)
    assert results.read_text().endswith("\n")
    r = subprocess.run(cmd, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    _, full = load(results)
    assert sorted(full) == list(range(60))
    with open(results) as f:
        assert sum(1 for _ in f) == 61  # no duplicates
    for i in full:
        assert_rows_equal(h, nat[i], full[i])


REALISTIC = """
scenario = "hover-drift"
runs = 200
seed = 77
duration = 3.0
profile = "realistic"
controller_model = "matched"

[params.m]
dist = "uniform"
lo = 4.3
hi = 5.1

[params.l_p]
dist = "normal"
mean = 0.1483
std = 0.01

[params.k_p]
dist = "log-uniform"
lo = 0.2
hi = 2.0

[params.k_b]
dist = "uniform"
lo = 0.005
hi = 0.05

[params.gyro_sigma]
dist = "uniform"
lo = 0.002
hi = 0.03

[params.gyro_turn_on_dps]
dist = "uniform"
lo = 0.0
hi = 30.0

[params.acc_sigma]
dist = "uniform"
lo = 0.005
hi = 0.05

[params.acc_offset_mg]
dist = "uniform"
lo = 0.0
hi = 40.0

[params.imu_latency_s]
dist = "uniform"
lo = 0.0
hi = 0.0039

[params.drag]
dist = "uniform"
lo = 0.0
hi = 1.5
"""


def test_realistic_units_through_the_fmus_equal_the_native_realistic_loop(fmus, client, tmp_path):
    # 200 realistic units (their sensor errors, latency, drag and filter gains drawn) through
    # the plant FMU's profile 1 and the controller FMU's estimator mode, stepped at 5 ms: the
    # native realistic loop's metrics per run id to 1e-9
    spec = tmp_path / "realistic.toml"
    spec.write_text(REALISTIC)
    h_n, nat, dsk = both_engines(fmus, client, spec, tmp_path)
    # a gyro noise near 0.03 rad/s fails the pre-arm calibration ("moved"): both engines
    # fail those units; every other unit differs and climbs to within 10 cm of 0.6 m in 3 s
    failed = [i for i in nat if nat[i][h_n.index("error")]]
    assert 0 < len(failed) < 10, failed
    assert all("did not arm on the ground" in nat[i][h_n.index("error")] for i in failed)
    assert all("did not arm on the ground" in dsk[i][h_n.index("error")] for i in failed)
    flew = [i for i in nat if i not in failed]
    for name in ("rms_att_err", "energy", "max_thrust"):
        assert len({nat[i][h_n.index(name)] for i in flew}) == len(flew), name
    assert all(float(nat[i][h_n.index("final_alt_err")]) < 0.1 for i in flew)


def test_an_imu_latency_sweep_across_the_step_agrees_on_both_engines(fmus, client, tmp_path):
    # imu_latency_s from 0 to 12 ms: with the 1 ms jitter, latencies in (4, 5) and (9, 10) ms
    # make two samples arrive together at times, and both loops read the newest
    spec = tmp_path / "latency.toml"
    spec.write_text('scenario = "hover-drift"\nruns = 24\nseed = 3\nduration = 2.0\nprofile = "realistic"\n'
                    'controller_model = "matched"\n[params.imu_latency_s]\ndist = "list"\n'
                    'values = [0.0, 0.002, 0.0041, 0.0045, 0.0049, 0.007, 0.0093, 0.0098, 0.012]\n')
    h_n, nat = native(spec, tmp_path / "native")
    completed, lost = campaign.main(dask_args(fmus, spec, tmp_path / "dask", "--batch", "4"), client=client)
    assert (completed, lost) == (24, 0)
    h_d, dsk = load(tmp_path / "dask" / "results.csv")
    lat = h_n.index("imu_latency_s")
    straddling = [i for i in nat if any(k * 5e-3 - 1e-3 < float(nat[i][lat]) < k * 5e-3 for k in (1, 2))]
    assert len(straddling) >= 3, straddling
    for i in nat:
        assert nat[i][h_n.index("error")] == "", nat[i]
        assert_rows_equal(h_n, nat[i], dsk[i])


def test_fmus_without_the_realistic_variables_are_refused_before_any_worker_starts(fmus, tmp_path, monkeypatch):
    # a stale build would fail every run (and a rerun would skip those rows): refused up front
    spec = tmp_path / "r.toml"
    spec.write_text('scenario = "hover-drift"\nruns = 2\nseed = 3\nduration = 1.0\nprofile = "realistic"\n'
                    'controller_model = "matched"\n')
    monkeypatch.setitem(campaign.REALISTIC_NEEDS, "plant", campaign.REALISTIC_NEEDS["plant"] + ["no_such_output"])
    with pytest.raises(SystemExit) as e:
        campaign.main(dask_args(fmus, spec, tmp_path / "out"))
    assert "no variable no_such_output" in str(e.value) and "build_fmus.sh" in str(e.value)
    assert not (tmp_path / "out" / "results.csv").exists()
