"""Position control in estimator mode through the two FMUs: the realistic plant
(profile = 1) outputs its optical-flow + range module's readings, the controller estimates
attitude, altitude and (from the flow) horizontal position and velocity, with the pre-arm
calibration on the ground first. Closed from FMPy: a 60 s hold, the figure-eight, the
failsafe landing when the flow falls silent, and FMU state get/set in the loop."""

import numpy as np
import pytest

from bicopter_tools import tuned_gains
from bicopter_tools.fmu import Fmu

STEP = 0.005  # 200 Hz IMU on the communication grid; the flow module samples at 100 Hz
# the flight binary's filter gains (drone/flight.toml), the 2 s calibration at rest, and the
# realistic profile's nominal rotor drag fed forward (P10b), as `bicopter-sim --realistic`
CTRL = {"use_estimator": True, **tuned_gains(), "calibration.duration_s": 2.0,
        "position.gains.drag[1]": 0.5, "position.gains.drag[2]": 0.5, "eight_center[3]": 0.6}
LOG_P = ["xi[1]", "xi[2]", "xi[3]", "phi", "theta"]
LOG_C = ["xi_d[1]", "xi_d[2]", "xi_d[3]", "xy_hat[1]", "xy_hat[2]", "z_hat", "flow_fix_age", "f_l", "f_r"]
LOG_CI = ["failsafe", "prearm", "faults"]


def flow_loop(fmus, seed, reference, duration, lost_at=None, snapshot_at=None, serialise=False):
    """The loop, connected by name and type. `lost_at`: from then on the master holds the
    flow sample time (the source falls silent). `snapshot_at`: save both FMU states there,
    run on, restore them and run the rest again; returns (log, rerun log of the rest)."""
    ctrl, plant = Fmu(fmus["controller"], "c"), Fmu(fmus["plant"], "p")
    try:
        linked = [x for x in ctrl.names("input") if x in plant.names("output")]
        by_type = {ty: [x for x in linked if ctrl.vars[x].type == ty] for ty in ("Real", "Integer", "Boolean")}
        assert {"flow_rate[1]", "flow_rate[2]", "flow_range", "flow_time"} <= set(by_type["Real"])
        assert by_type["Integer"] == ["flow_quality"] and by_type["Boolean"] == ["flow_valid"]
        real = by_type["Real"]
        i_time = real.index("flow_time")
        to_plant = [x for x in plant.names("input") if x in ctrl.names("output")]
        plant.start(0.0, duration, {"profile": 1, "seed": seed})
        ctrl.start(0.0, duration, {**CTRL, "reference": reference})
        if reference == 3:
            ctrl.set({"x_d[1]": 0.0, "x_d[2]": 0.0, "x_d[3]": 0.6})
        pr, cr = plant.vr(real), ctrl.vr(real)
        pi_, ci = plant.vr(by_type["Integer"]), ctrl.vr(by_type["Integer"])
        pb, cb = plant.vr(by_type["Boolean"]), ctrl.vr(by_type["Boolean"])
        vo, vi = ctrl.vr(to_plant), plant.vr(to_plant)
        lp, lc, lci = plant.vr(LOG_P), ctrl.vr(LOG_C), ctrl.vr(LOG_CI)
        n = int(round(duration / STEP))

        def run(k0, k1):
            rows = []
            for k in range(k0, k1 + 1):
                t = k * STEP
                vals = list(plant.fmu.getReal(pr))
                if lost_at is not None and t >= lost_at:
                    vals[i_time] = lost_at
                ctrl.fmu.setReal(cr, vals)
                ctrl.fmu.setInteger(ci, plant.fmu.getInteger(pi_))
                ctrl.fmu.setBoolean(cb, plant.fmu.getBoolean(pb))
                u = ctrl.fmu.getReal(vo)
                rows.append([t] + list(plant.fmu.getReal(lp)) + list(ctrl.fmu.getReal(lc))
                            + list(ctrl.fmu.getInteger(lci)))
                if k == n:
                    break
                plant.fmu.setReal(vi, u)
                ctrl.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=STEP)
                plant.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=STEP)
            return rows

        if snapshot_at is None:
            return np.array(run(0, n))
        ks = int(round(snapshot_at / STEP))
        rows = run(0, ks - 1)
        saved = (ctrl.fmu.getFMUstate(), plant.fmu.getFMUstate())
        if serialise:
            # through bytes: serialise, free, deserialise (another process could restore them)
            blobs = (ctrl.fmu.serializeFMUstate(saved[0]), plant.fmu.serializeFMUstate(saved[1]))
            ctrl.fmu.freeFMUstate(saved[0])
            plant.fmu.freeFMUstate(saved[1])
            saved = (ctrl.fmu.deSerializeFMUstate(blobs[0]), plant.fmu.deSerializeFMUstate(blobs[1]))
        rows += run(ks, n)
        ctrl.fmu.setFMUstate(saved[0])
        plant.fmu.setFMUstate(saved[1])
        again = run(ks, n)
        ctrl.fmu.freeFMUstate(saved[0])
        plant.fmu.freeFMUstate(saved[1])
        return np.array(rows), np.array(again)
    finally:
        ctrl.close()
        plant.close()


def col(name):
    names = ["t"] + LOG_P + LOG_C + LOG_CI
    return names.index(name)


def ready_time(a):
    flying = (a[:, col("prearm")] == 0) & (a[:, col("faults")].astype(int) & 4 == 0)
    assert flying.any(), "the estimator never became ready"
    return a[flying, 0][0]


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_a_60_s_flow_hold_from_the_ground_drifts_at_most_30_cm(fmus, seed):
    # Measured, seeds 1-5: largest horizontal distance from the take-off point over the
    # 60 s after the calibration 0.14, 0.065, 0.097, 0.11, 0.14 m.
    a = flow_loop(fmus, seed, 3, 62.5)
    t = a[:, 0]
    t_ready = ready_time(a)
    assert 1.9 < t_ready < 3.0, t_ready
    assert a[t < 1.9, col("f_l")].max() == 0.0  # motors off while calibrating
    hold = t >= t_ready
    assert t[-1] - t_ready >= 60.0 - 1e-9
    drift = np.hypot(a[hold, col("xi[1]")], a[hold, col("xi[2]")])
    late = t >= t_ready + 10
    z_err = np.abs(a[late, col("xi[3]")] - 0.6).max()
    print(f"seed {seed}: 60 s hold, drift max {drift.max():.3f} m, final {drift[-1]:.3f} m, |z - 0.6| <= {z_err:.3f} m")
    assert drift.max() <= 0.3, drift.max()
    assert z_err < 0.05, z_err
    assert (a[:, col("failsafe")] == 0).all()
    assert (a[late, col("flow_fix_age")] < 0.05).all()  # the flow is taken throughout


def test_the_figure_eight_on_flow_is_tracked(fmus):
    # Measured (seed 1): 11.8 cm RMS horizontal error after the 10 s ramp, 17 cm at most
    # (true position against the reference; the estimate itself drifts from the truth).
    a = flow_loop(fmus, 1, 4, 45.0)
    t = a[:, 0]
    t_ready = ready_time(a)
    late = t >= t_ready + 10
    e = np.hypot(a[late, col("xi[1]")] - a[late, col("xi_d[1]")], a[late, col("xi[2]")] - a[late, col("xi_d[2]")])
    rms = float(np.sqrt(np.mean(e ** 2)))
    span = np.ptp(a[late, col("xi[1]")])
    print(f"figure-eight with flow: RMS {rms:.3f} m, max {e.max():.3f} m, x span {span:.2f} m")
    assert rms < 0.2, rms
    assert span > 1.6, span  # it flies the 2 m figure, it does not just hover
    assert (a[:, col("failsafe")] == 0).all()


def test_flow_lost_mid_flight_lands_with_the_failsafe(fmus):
    a = flow_loop(fmus, 2, 3, 25.0, lost_at=12.0)
    t = a[:, 0]
    fs = a[:, col("failsafe")]
    assert (fs[t < 12.0] == 0).all()
    t_desc = t[fs == 1][0]
    # the fix age passes position.failsafe.timeout_s (0.5 s) after the last sample
    assert 12.4 < t_desc < 12.6, t_desc
    t_land = t[fs == 2][0]
    # 0.6 m at 0.3 m/s, landed below 5 cm
    assert 1.5 < t_land - t_desc < 3.0, t_land - t_desc
    landed = t > t_land + 0.1
    assert a[landed, col("f_l")].max() == 0.0 and a[landed, col("f_r")].max() == 0.0
    assert a[landed, col("xi[3]")].max() < 0.01
    tilt = np.degrees(np.abs(a[(t > t_desc)][:, [col("phi"), col("theta")]])).max()
    assert tilt < 5.0, tilt  # a level descent


@pytest.mark.parametrize("serialise", [False, True])
def test_fmu_state_get_and_set_in_the_loop_replay_identically(fmus, serialise):
    # restored mid-flight (from a copy, or through serialised bytes: the position filter,
    # its delayed-fix history and the failsafe included), both FMUs replay the rest bit for bit
    a, again = flow_loop(fmus, 3, 4, 16.0, snapshot_at=10.0, serialise=serialise)
    k = int(round(10.0 / STEP))
    np.testing.assert_array_equal(a[k:], again)
