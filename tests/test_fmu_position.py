"""Position control in the FMUs, closed from FMPy: the controller's built-in
figure-eight (reference 4) and a master-fed step (reference 3) against the native
simulator, every logged column of every sample to 1e-9, and the tracking measured on the
plant's own position; the figure-eights sent by the master through reference 3 with every
flat derivative (computed in Python) against the built-in ones, at 10 s and 5 s periods, and
a heading turn sent with its rates."""
import math
import os
import subprocess

import numpy as np
import pytest

from bicopter_tools import ROOT
from bicopter_tools import closed_loop
from bicopter_tools import numpy_filter as nf
from bicopter_tools import scenarios

M = 4.7  # the paper's mass (kg), the plant's default
SCENARIOS = ["figure-eight", "position-step"]


@pytest.fixture(scope="module")
def native(tmp_path_factory):
    out = tmp_path_factory.mktemp("native")
    subprocess.run(["cargo", "build", "--release", "-q", "-p", "sim"], cwd=ROOT, check=True)
    for name in SCENARIOS:
        subprocess.run([os.path.join(ROOT, "target", "release", "bicopter-sim"), name, "--out-dir", str(out), "-q"],
                       check=True, capture_output=True)
    return out


@pytest.fixture(scope="module")
def runs(fmus, tmp_path_factory):
    out = tmp_path_factory.mktemp("fmu")
    paths = {}
    for name in SCENARIOS:
        rows = closed_loop.run(name, fmus["controller"], fmus["plant"], 0.02, progress=False)
        paths[name] = out / f"{name}.csv"
        closed_loop.write_csv(paths[name], rows, closed_loop.header_for(name))
    return paths


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_fmpy_position_loop_reproduces_the_native_simulator(runs, native, scenario):
    a, b = nf.read_csv(runs[scenario]), nf.read_csv(native / f"{scenario}.csv")
    # the same columns (bicopter-sim's csv_header_with + POSITION_COLUMNS), the same instants
    assert list(a) == list(b)
    assert len(a["t"]) == len(b["t"]) == {"figure-eight": 2001, "position-step": 501}[scenario]
    np.testing.assert_array_equal(a["t"], b["t"])
    worst = max(np.max(np.abs(a[c] - b[c])) for c in b)
    print(f"{scenario}: largest FMU - native difference over every column and sample: {worst:.1e}")
    for c in b:
        np.testing.assert_allclose(a[c], b[c], rtol=0, atol=1e-9, err_msg=c)
    for c in ["saturated", "faults", "force_limit"]:
        np.testing.assert_array_equal(a[c], b[c], err_msg=c)


def test_fmu_figure_eight_is_tracked_within_5_cm_rms(runs):
    a = nf.read_csv(runs["figure-eight"])
    t = a["t"]
    # the error from the plant's position and the reference the controller reports
    e = np.stack([a["x"] - a["x_d"], a["y"] - a["y_d"], a["z"] - a["z_d"]], axis=1)
    np.testing.assert_allclose(e, np.stack([a[f"e_x[{i}]"] for i in (1, 2, 3)], axis=1), atol=1e-15)
    after_ramp = t >= 10.0
    rms = math.sqrt(np.mean(np.sum(e[after_ramp] ** 2, axis=1)))
    rms_all = math.sqrt(np.mean(np.sum(e ** 2, axis=1)))
    print(f"figure-eight through the FMUs: RMS |e_x| {rms:.2e} m after the 10 s ramp, {rms_all:.2e} m over 40 s")
    assert rms < 0.05 and rms_all < 0.05
    # it flies the 2 m x 1 m figure at 0.6 m: the reference is the lemniscate of Gerono
    x, y = a["x"][after_ramp], a["y"][after_ramp]
    assert abs(np.ptp(x) - 2.0) < 0.02 and abs(np.ptp(y) - 1.0) < 0.02
    th = np.arcsin(np.clip(a["x_d"][after_ramp], -1, 1))
    np.testing.assert_allclose(np.abs(a["y_d"][after_ramp]), np.abs(0.5 * np.sin(2 * th)), atol=1e-12)
    np.testing.assert_allclose(a["z_d"], 0.6, atol=1e-15)
    assert not a["saturated"].any() and not a["force_limit"].any()


def step_figures(a):
    """Settle time after the 2 s step (within 5 cm of (1, 0) for good), overshoot along x,
    the fastest tilt servo (rad/s over a 20 ms tick) and the largest rotor thrust (N)."""
    t, e = a["t"], np.hypot(a["x"] - 1.0, a["y"])
    out = t[e > 0.05]
    settle = (out.max() + 0.02 - 2.0) if out.size else 0.0
    servo = max(np.max(np.abs(np.diff(a[b]))) for b in ("beta_l", "beta_r")) / 0.02
    return settle, max(a["x"].max() - 1.0, 0.0), servo, max(a["f_l"].max(), a["f_r"].max())


def test_fmu_step_is_shaped_within_the_servos_and_settles_by_2_2_s(runs, fmus, tmp_path):
    """The master steps x_d by 1 m at 2 s (reference 3, at rest): the controller shapes it
    (position.shaping, P17): xi_d rises smoothly from 0 to 1, the vehicle is within 5 cm by
    2.2 s after the step with at most 3 cm of overshoot, the servos within the AX-12A's
    6.18 rad/s, rotors within 28 N, nothing saturated. Flown raw, the servos are asked for
    several times their speed."""
    a = nf.read_csv(runs["position-step"])
    t = a["t"]
    assert np.all(a["x_d"][t <= 2.0] == 0.0) and np.all(np.diff(a["x_d"]) >= -1e-12)
    assert a["x_d"][-1] == 1.0 and a["x_d"][np.argmax(t >= 2.1)] < 0.01
    settle, over, servo, rotor = step_figures(a)
    rows = closed_loop.run("position-step", fmus["controller"], fmus["plant"], 0.02, progress=False,
                           extra_ctrl={"position.shaping.enabled": False})
    path = tmp_path / "raw.csv"
    closed_loop.write_csv(path, rows, closed_loop.header_for("position-step"))
    r_settle, r_over, r_servo, r_rotor = step_figures(nf.read_csv(path))
    print(f"1 m x step through the FMUs: within 5 cm {settle:.2f} s after, overshoot {over * 1e3:.1f} mm, "
          f"servo up to {servo:.2f} rad/s, rotor up to {rotor:.2f} N; raw: {r_settle:.2f} s, {r_over * 1e3:.1f} mm, "
          f"{r_servo:.2f} rad/s, {r_rotor:.2f} N")
    assert settle <= 2.2 and over <= 0.03 and servo <= 6.18 and rotor <= 28.0
    assert not a["saturated"].any()
    assert r_servo > 6.18


FED = {10.0: ("figure-eight", "figure-eight-master", "figure-eight-master-no-jerk"),
       5.0: ("figure-eight-5s", "figure-eight-master-5s", "figure-eight-master-5s-no-jerk")}


def rms_after(rows, name, t0):
    a = np.array(rows, dtype=float)
    h = closed_loop.header_for(name)
    e = a[:, [h.index(f"e_x[{i}]") for i in (1, 2, 3)]]
    late = a[:, h.index("t")] >= t0
    return math.sqrt(np.mean(np.sum(e[late] ** 2, axis=1))), a, h


@pytest.fixture(scope="module")
def fed(fmus):
    """Per period: the built-in figure-eight, the master's with every derivative, and the
    master's without jerk and snap (what reference 3 could take before they were inputs)."""
    return {period: {kind: closed_loop.run(name, fmus["controller"], fmus["plant"], 0.02, progress=False)
                     for kind, name in zip(["built-in", "master", "no-jerk"], names)}
            for period, names in FED.items()}


@pytest.mark.parametrize("period", sorted(FED))
def test_a_master_sending_every_flat_derivative_flies_the_built_in_figure_eight(fed, period):
    built_in, master, _ = FED[period]
    _, a, h = rms_after(fed[period]["built-in"], built_in, period)
    _, b, _ = rms_after(fed[period]["master"], master, period)
    assert a.shape == b.shape
    worst = np.max(np.abs(a - b))
    print(f"period {period} s: master-fed (reference 3) - built-in (reference 4), every column: {worst:.1e}")
    np.testing.assert_allclose(b, a, rtol=0, atol=1e-9)


@pytest.mark.parametrize("period,floor", [(10.0, 1e-3), (5.0, 5e-3)])
def test_master_fed_figure_eight_tracking_floors(fed, period, floor):
    _, master, no_jerk = FED[period]
    rms, a, h = rms_after(fed[period]["master"], master, period)
    rms_no_jerk, _, _ = rms_after(fed[period]["no-jerk"], no_jerk, period)
    print(f"period {period} s through reference 3: RMS |e_x| after the ramp {rms * 1e3:.3f} mm with jerk and snap, "
          f"{rms_no_jerk * 1e3:.1f} mm without ({rms_no_jerk / rms:.0f}x)")
    assert rms <= floor
    assert rms_no_jerk > 10 * rms
    assert not a[:, h.index("saturated")].any() and not a[:, h.index("force_limit")].any()
    # it flies the whole 2 m x 1 m figure
    late = a[:, h.index("t")] >= period
    assert abs(np.ptp(a[late, h.index("x")]) - 2.0) < 0.02 and abs(np.ptp(a[late, h.index("y")]) - 1.0) < 0.02


def test_the_5_s_figure_eight_is_the_native_one_and_needs_the_fx_feedforward(fed, fmus, native, tmp_path):
    """`bicopter-sim figure-eight --eight-period 5` and the FMUs with `eight_period = 5` fly the
    same run; through the FMU, without the F_x feed-forward (P11) the error is several times
    larger."""
    subprocess.run([os.path.join(ROOT, "target", "release", "bicopter-sim"), "figure-eight", "--eight-period", "5",
                    "--duration", "25", "--out-dir", str(tmp_path), "-q"], check=True, capture_output=True)
    b = nf.read_csv(tmp_path / "figure-eight.csv")
    name = "figure-eight-5s"
    h = closed_loop.header_for(name)
    a = np.array(fed[5.0]["built-in"], dtype=float)
    assert list(b) == h and len(b["t"]) == len(a)
    for i, c in enumerate(h):
        np.testing.assert_allclose(a[:, i], b[c], rtol=0, atol=1e-9, err_msg=c)
    with_ff, _, _ = rms_after(fed[5.0]["built-in"], name, 5.0)
    rows = closed_loop.run(name, fmus["controller"], fmus["plant"], 0.02, progress=False,
                           extra_ctrl={"position.gains.fx_feedforward": False})
    without, _, _ = rms_after(rows, name, 5.0)
    print(f"5 s figure-eight: RMS |e_x| after the ramp {with_ff * 1e3:.2f} mm with the F_x feed-forward, "
          f"{without * 1e3:.2f} mm without (native = FMU)")
    assert without > 3 * with_ff


def test_a_side_force_from_the_master_is_rejected_by_the_integral(fmus):
    """The plant's f_ext input pushes a hold at 0.6 m with 4.7 N along y from t = 5 s. Without
    the integral the law settles where its spring balances the push, e = F / (m k_x); with it
    the error returns to zero."""
    from fmpy import read_model_description

    md = {v.name: v for v in read_model_description(fmus["controller"]).modelVariables}
    k_x = float(md["position.gains.k_x[2]"].start)
    name = "position-hold-side-force"
    h = closed_loop.header_for(name)
    out = {}
    for integral in (True, False):
        extra = {} if integral else {f"position.gains.k_i[{i}]": 0.0 for i in (1, 2, 3)}
        a = np.array(closed_loop.run(name, fmus["controller"], fmus["plant"], 0.02, progress=False, extra_ctrl=extra),
                     dtype=float)
        t, e = a[:, 0], a[:, [h.index(f"e_x[{i}]") for i in (1, 2, 3)]]
        assert np.all(e[t <= 5.0] == 0.0)
        out[integral] = (t, e)
    t, e = out[False]
    np.testing.assert_allclose(e[-1, 1], 4.7 / (M * k_x), rtol=1e-3)
    t, e = out[True]
    norm = np.linalg.norm(e, axis=1)
    print(f"4.7 N side force from 5 s: peak {norm.max() * 100:.1f} cm, {norm[t >= 35.0].max() * 1000:.1f} mm at most "
          f"30 s after, {norm[-1] * 1000:.2f} mm at 60 s; without the integral {out[False][1][-1, 1] * 100:.1f} cm "
          f"(F / (m k_x))")
    assert norm[-1] < 2e-3 and norm[t >= 35.0].max() < 0.02


def test_a_plant_heavier_than_the_model_is_flown_by_the_hover_estimate(fmus):
    """The plant's m set 20 % above the controller's, released in a hover at 0.6 m: the
    controller's hover_ratio output converges to 1.2, the vehicle stays above 0.3 m and is
    within 5 cm from 30 s on. With position.gains.hover_estimator off it sinks below the
    ground before the integral catches it. At 35 % (beyond the 1.3 m g thrust cap, a plant
    with a ground) the controller reports failsafe 1 (the shortfall's descent) within 1 s,
    descends at no more than 0.5 m/s and stops the motors on the ground (failsafe 2)."""
    h = closed_loop.header_for("position-hold-heavy")
    col = lambda a, name: a[:, h.index(name)]  # noqa: E731
    low = {}
    for estimate in (True, False):
        a = np.array(closed_loop.run("position-hold-heavy", fmus["controller"], fmus["plant"], 0.02, progress=False,
                                     extra_ctrl={"position.gains.hover_estimator": estimate}), dtype=float)
        t, z = a[:, 0], col(a, "z")
        low[estimate] = z.min()
        if estimate:
            e = np.linalg.norm(a[:, [h.index(f"e_x[{i}]") for i in (1, 2, 3)]], axis=1)
            ratio = col(a, "hover_ratio")
            print(f"plant mass x1.2 from a hover through the FMUs: lowest {z.min():.3f} m, "
                  f"largest error from 30 s {e[t >= 30.0].max() * 1000:.2f} mm, hover_ratio {ratio[-1]:.4f}")
            assert abs(ratio[-1] - 1.2) < 0.005
            assert z.min() >= 0.3 and e[t >= 30.0].max() <= 0.05
    print(f"estimate off: lowest {low[False]:.3f} m")
    assert low[False] < 0.0
    # too heavy for the cap: a controlled landing
    failsafe = []

    def watch(t, ctrl, plant):
        failsafe.append(ctrl.fmu.getInteger(ctrl.vr(["failsafe"]))[0])

    rows = closed_loop.run("position-hold-overweight", fmus["controller"], fmus["plant"], 0.02, progress=False,
                           on_sample=watch)
    a = np.array(rows, dtype=float)
    t, z, vz = a[:, 0], col(a, "z"), col(a, "v_z")
    fs = np.array(failsafe)
    start, landed = t[np.argmax(fs == 1)], t[np.argmax(fs == 2)]
    assert (fs == 1).any() and (fs == 2).any()
    flying = (t < landed) & (z > 0.05)
    print(f"plant mass x1.35: shortfall descent from {start:.2f} s, motors off at {landed:.2f} s, "
          f"fastest sink {-vz[flying].min():.3f} m/s")
    assert start <= 1.0 and -vz[flying].min() <= 0.5
    assert np.all(col(a, "f_l")[t > landed + 0.02] == 0.0)


def run_hold_with(fmus, inputs_at, duration, extra_ctrl):
    """A hold at 0.6 m from a hover (reference 3) with the master's inputs `inputs_at(t)`:
    the log rows and their header."""
    scenarios.SCENARIOS["_hold"] = dict(duration=duration, controller={"reference": 3}, inputs={},
                                        plant={"xi0[3]": 0.6}, position=True, inputs_at=inputs_at)
    try:
        rows = closed_loop.run("_hold", fmus["controller"], fmus["plant"], 0.02, progress=False,
                               extra_ctrl=extra_ctrl)
        return np.array(rows, dtype=float), closed_loop.header_for("_hold")
    finally:
        del scenarios.SCENARIOS["_hold"]


def test_a_master_turning_the_heading_with_its_rates_is_followed_closely(fmus):
    """A 180 deg heading turn in a hold at 0.6 m, sent through reference 3 as a degree-7 smooth
    step over 3 s: with psi_rate and psi_accel the attitude follows within a few mrad; with
    the heading alone (rates 0) the law lags the turn by tens of degrees. Both flown as sent
    (shaping off)."""
    sigma = scenarios._SIGMA

    def turn(t, rates, t0=2.0, span=3.0, d=math.pi):
        u = min(max((t - t0) / span, 0.0), 1.0)
        inner = rates and 0.0 < u < 1.0
        return {"x_d[1]": 0.0, "x_d[2]": 0.0, "x_d[3]": 0.6, "psi_ref": d * sigma(u),
                "psi_rate": d * sigma.deriv(1)(u) / span if inner else 0.0,
                "psi_accel": d * sigma.deriv(2)(u) / span ** 2 if inner else 0.0}

    worst = {}
    for rates in (True, False):
        # flown as sent (a heading at rest would otherwise be shaped, P17)
        a, h = run_hold_with(fmus, lambda t, r=rates: turn(t, r), 8.0, {"position.shaping.enabled": False})
        worst[rates] = a[:, h.index("att_err")].max()
        assert abs(abs(a[-1, h.index("psi")]) - math.pi) < 1e-3
        assert np.max(np.abs(a[:, [h.index(f"e_x[{i}]") for i in (1, 2, 3)]])) < 1e-3
    print(f"180 deg heading turn in 3 s: largest attitude error {worst[True]:.1e} rad with psi_rate and psi_accel, "
          f"{worst[False]:.2f} rad without")
    assert worst[True] < 5e-3 and worst[False] > 100 * worst[True]


def test_a_heading_step_in_a_hold_is_shaped_and_keeps_the_position(fmus):
    """The master steps psi_ref in a hold at 0.6 m at 2 s (reference 3, no rates). Shaped
    (P17), the vehicle turns within the heading's rate limit, with a small attitude error,
    and stays within 5 cm of the hold, for 172 deg and for exactly 180 deg. Flown raw, the
    attitude law meets the whole step at once (an attitude error of the step's size), and
    exactly 180 deg starts on the antipodal equilibrium, from which it leaves only slowly:
    12 s later it is still tens of degrees short. (On this plant a yaw torque is a
    differential tilt with no net force, so the position holds either way.)"""
    worst, att, final = {}, {}, {}
    for shaped, d in ((True, math.pi), (True, 3.0), (False, 3.0), (False, math.pi)):
        a, h = run_hold_with(fmus, lambda t, d=d: {"x_d[3]": 0.6, "psi_ref": d if t >= 2.0 else 0.0}, 14.0,
                             {"position.shaping.enabled": shaped})
        e = np.linalg.norm(a[:, [h.index(f"e_x[{i}]") for i in (1, 2, 3)]], axis=1)
        k = (shaped, d)
        worst[k], att[k], final[k] = e.max(), a[:, h.index("att_err")].max(), a[-1, h.index("psi")]
        print(f"heading step of {math.degrees(d):.0f} deg in a hold, {'shaped' if shaped else 'raw'}: largest "
              f"position error {worst[k] * 100:.2f} cm, attitude error {att[k]:.3f} rad, final heading "
              f"{math.degrees(final[k]):.1f} deg")
    for d in (math.pi, 3.0):
        assert worst[(True, d)] <= 0.05 and att[(True, d)] < 1e-3
        assert abs(math.remainder(final[(True, d)] - d, 2 * math.pi)) < 1e-3
    assert att[(False, 3.0)] > 2.5
    assert abs(math.remainder(final[(False, math.pi)] - math.pi, 2 * math.pi)) > 0.3


def test_a_figure_eight_period_out_of_range_or_beyond_the_tilt_limit_is_refused_by_name(fmus):
    from fmpy import simulate_fmu

    for period in (0.1, 2.0, float("nan")):
        with pytest.raises(Exception) as e:
            simulate_fmu(fmus["controller"], stop_time=0.1, output_interval=0.02,
                         start_values={"reference": 4, "eight_period": period})
        print(f"eight_period = {period}: {e.value}")
    # the master's logger carries the message naming the parameter
    import ctypes as C

    import test_fmu_misuse as mis

    ident = "BicopterController"
    lib = mis.Lib(os.path.join(ROOT, "target", "release", "libbicopter_controller_fmu.so"), mis.guid_of(ident))
    d = lib.dll
    for period, why in [(0.1, "[0.5, 1e4]"), (2.0, "`position.gains.tilt_max` = 25.0 deg")]:
        c = lib.instantiate()
        assert d.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0) == mis.OK
        ref = C.c_int(4)
        assert d.fmi2SetInteger(c, mis.vrs(mis.vr_of(ident, "reference")), 1, C.byref(ref)) == mis.OK
        assert d.fmi2SetReal(c, mis.vrs(mis.vr_of(ident, "eight_period")), 1, mis.reals(period)) == mis.OK
        assert d.fmi2EnterInitializationMode(c) == mis.OK
        assert d.fmi2ExitInitializationMode(c) == mis.ERROR
        status, _, msg = lib.last()
        assert status == mis.ERROR and "`eight_period`" in msg and why in msg, msg
        d.fmi2FreeInstance(c)


def test_binary_logs_bad_gains_by_name_and_keeps_the_integral_in_its_state(fmus):
    # over ctypes on the built cdylib (no FMPy in between), as tests/test_fmu_misuse.py
    import ctypes as C

    import test_fmu_misuse as mis

    ident = "BicopterController"
    lib = mis.Lib(os.path.join(ROOT, "target", "release", "libbicopter_controller_fmu.so"), mis.guid_of(ident))
    d = lib.dll
    vr = lambda name: mis.vr_of(ident, name)  # noqa: E731

    def position_instance(changes):
        c = lib.instantiate()
        assert d.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0) == mis.OK
        ref = C.c_int(3)
        assert d.fmi2SetInteger(c, mis.vrs(vr("reference")), 1, C.byref(ref)) == mis.OK
        for name, x in changes.items():
            assert d.fmi2SetReal(c, mis.vrs(vr(name)), 1, mis.reals(x)) == mis.OK
        # the setpoint as given (not shaped from where the vehicle is)
        off = C.c_int(0)
        assert d.fmi2SetBoolean(c, mis.vrs(vr("position.shaping.enabled")), 1, C.byref(off)) == mis.OK
        assert d.fmi2EnterInitializationMode(c) == mis.OK
        return c

    for name, bad in [("position.gains.k_v[2]", 0.0), ("position.gains.tilt_max", 2.0),
                      ("position.gains.max_thrust_to_weight", 9.0)]:
        c = position_instance({name: bad})
        assert d.fmi2ExitInitializationMode(c) == mis.ERROR
        status, _, msg = lib.last()
        assert status == mis.ERROR and f"`{name}`" in msg, msg
        d.fmi2FreeInstance(c)

    # 5 cm off in x at rest: the integral grows; a serialised state carries it
    c = position_instance({"xi[1]": 0.05, "xi[3]": 0.6, "x_d[3]": 0.6})
    assert d.fmi2ExitInitializationMode(c) == mis.OK
    for k in range(10):
        assert d.fmi2DoStep(c, k * 0.02, 0.02, 1) == mis.OK
    state, size = C.c_void_p(), C.c_size_t()
    assert d.fmi2GetFMUstate(c, C.byref(state)) == mis.OK
    assert d.fmi2SerializedFMUstateSize(c, state, C.byref(size)) == mis.OK
    buf = C.create_string_buffer(size.value)
    assert d.fmi2SerializeFMUstate(c, state, buf, size.value) == mis.OK
    out, out2 = mis.reals(0.0, 0.0, 0.0), mis.reals(0.0, 0.0, 0.0)
    ints = mis.vrs(vr("int_e_x[1]"), vr("int_e_x[2]"), vr("int_e_x[3]"))
    for k in range(10, 20):
        assert d.fmi2DoStep(c, k * 0.02, 0.02, 1) == mis.OK
    d.fmi2GetReal(c, ints, 3, out)
    assert abs(out[0] - 21 * 0.05 * 0.02) < 1e-12  # one update per tick, 21 ticks (t = 0 .. 0.4)
    c2 = position_instance({"xi[1]": 0.05, "xi[3]": 0.6, "x_d[3]": 0.6})
    assert d.fmi2ExitInitializationMode(c2) == mis.OK
    s2 = C.c_void_p()
    assert d.fmi2DeSerializeFMUstate(c2, buf, size.value, C.byref(s2)) == mis.OK
    assert d.fmi2SetFMUstate(c2, s2) == mis.OK
    for k in range(10, 20):
        assert d.fmi2DoStep(c2, k * 0.02, 0.02, 1) == mis.OK
    d.fmi2GetReal(c2, ints, 3, out2)
    assert list(out2) == list(out)
    for h in (c, c2):
        d.fmi2FreeInstance(h)
