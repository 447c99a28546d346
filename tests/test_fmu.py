"""The FMUs from an FMI importer's side: validators, fmpy.simulate_fmu with asserted physics,
the FMPy closed loop against the native simulator, and the controller's estimator mode."""
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from bicopter_tools import ROOT
from bicopter_tools import closed_loop, tuned_gains
from bicopter_tools.fmu import FmuError
from bicopter_tools import numpy_filter as nf

M, G = 4.7, 9.8


@pytest.mark.parametrize("which", ["controller", "plant"])
def test_fmpy_validate_finds_no_problem(fmus, which):
    from fmpy.validation import validate_fmu

    assert validate_fmu(fmus[which]) == []


@pytest.mark.parametrize("which", ["controller", "plant"])
def test_fmutool_check_passes(fmus, which):
    exe = os.path.join(os.path.dirname(sys.executable), "fmutool")
    r = subprocess.run([exe, "-input", fmus[which], "-check"], capture_output=True, text=True)
    out = r.stdout + r.stderr
    assert r.returncode == 0, out
    assert "compliant with FMI-2.0" in out and "No semantic error" in out, out


def test_checked_in_model_descriptions_are_current():
    r = subprocess.run(["cargo", "run", "--release", "-q", "-p", "fmu-pack", "--bin", "fmu-pack", "--", "--check"],
                       cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


def test_fmu_archives_have_the_fmi_layout(fmus):
    import zipfile

    for ident, path in [("BicopterController", fmus["controller"]), ("BicopterPlant", fmus["plant"])]:
        names = zipfile.ZipFile(path).namelist()
        assert set(names) == {"modelDescription.xml", f"binaries/linux64/{ident}.so", "documentation/index.html"}
        doc = zipfile.ZipFile(path).read("documentation/index.html").decode()
        assert "<table>" in doc and "R[1,1]" in doc or "f_l" in doc


def test_plant_alone_in_free_fall(fmus):
    from fmpy import simulate_fmu

    r = simulate_fmu(fmus["plant"], stop_time=3.0, output_interval=0.01, output=["z", "v_z", "acc[3]", "R[1,1]"])
    t = r["time"]
    np.testing.assert_allclose(r["z"], -G * t * t / 2, atol=1e-9)
    np.testing.assert_allclose(r["v_z"], -G * t, atol=1e-9)
    # specific force of a falling body is zero; attitude untouched
    np.testing.assert_allclose(r["acc[3]"], 0.0, atol=1e-12)
    assert np.all(r["R[1,1]"] == 1.0)


def test_plant_alone_at_hover_thrust_stays_put(fmus):
    from fmpy import simulate_fmu

    f = M * G / 2
    inp = np.array([(0.0, f, f, 0.0, 0.0), (10.0, f, f, 0.0, 0.0)],
                   dtype=[("time", float), ("f_l", float), ("f_r", float), ("beta_l", float), ("beta_r", float)])
    r = simulate_fmu(fmus["plant"], stop_time=10.0, output_interval=0.02, input=inp,
                     start_values={"xi0[3]": 0.6},
                     output=["xi[1]", "xi[2]", "z", "acc[3]", "lidar_h", "Omega[1]"])
    np.testing.assert_allclose(r["z"], 0.6, atol=1e-9)
    np.testing.assert_allclose(r["xi[1]"], 0.0, atol=1e-12)
    np.testing.assert_allclose(r["acc[3]"][1:], G, atol=1e-12)  # +g e3 at rest
    np.testing.assert_allclose(r["lidar_h"], 0.6, atol=1e-9)


def test_plant_tilted_rotors_give_the_eq11_body_force(fmus):
    from fmpy import simulate_fmu

    # both rotors tilted by b: F_x = 2 f sin(b), tau_2 = l_p F_x -> pitch acceleration
    f, b = 20.0, 0.1
    inp = np.array([(0.0, f, f, b, b)], dtype=[("time", float), ("f_l", float), ("f_r", float), ("beta_l", float), ("beta_r", float)])
    r = simulate_fmu(fmus["plant"], stop_time=0.01, output_interval=0.01, input=inp, output=["Omega[2]", "v[1]"])
    tau2 = 0.1483 * 2 * f * math.sin(b)
    assert abs(r["Omega[2]"][-1] - tau2 / 0.171 * 0.01) < 1e-6


def test_plant_external_wrench_is_newtons_and_eulers_law(fmus):
    from fmpy import simulate_fmu

    # rotors off: the body falls under g and the master's inertial force; the body torque
    # about y spins it up at tau / J_2 (no other rate, so no gyroscopic term)
    fx, fy, tau2 = 2.0, -1.0, 0.05
    r = simulate_fmu(fmus["plant"], stop_time=1.0, output_interval=0.01, output=["xi[1]", "xi[2]", "z", "Omega[2]", "acc[1]"],
                     start_values={"f_ext[1]": fx, "f_ext[2]": fy, "tau_ext[2]": tau2})
    t = r["time"]
    np.testing.assert_allclose(r["xi[1]"], fx / M * t * t / 2, atol=1e-9)
    np.testing.assert_allclose(r["xi[2]"], fy / M * t * t / 2, atol=1e-9)
    np.testing.assert_allclose(r["z"], -G * t * t / 2, atol=1e-9)
    np.testing.assert_allclose(r["Omega[2]"], tau2 / 0.171 * t, atol=1e-9)
    # the accelerometer senses the push (a non-gravitational force), in body axes
    np.testing.assert_allclose(r["acc[1]"][1], fx / M, atol=1e-4)


def test_plant_refuses_an_external_wrench_beyond_its_range_by_name(fmus):
    # over ctypes on the built cdylib, as tests/test_fmu_misuse.py: the step is refused
    # (fmi2Discard, logged as a warning, as any step the plant cannot take) and the state
    # stays at t
    import test_fmu_misuse as mis

    ident = "BicopterPlant"
    lib = mis.Lib(os.path.join(ROOT, "target", "release", "libbicopter_plant_fmu.so"), mis.guid_of(ident))
    d = lib.dll
    for name, x in [("f_ext[3]", 101.0), ("tau_ext[1]", -10.5)]:
        c = lib.instantiate()
        assert d.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0) == mis.OK
        assert d.fmi2EnterInitializationMode(c) == mis.OK
        assert d.fmi2ExitInitializationMode(c) == mis.OK
        assert d.fmi2SetReal(c, mis.vrs(mis.vr_of(ident, name)), 1, mis.reals(x)) == mis.OK
        assert d.fmi2DoStep(c, 0.0, 0.02, 1) == mis.DISCARD
        status, _, msg = lib.last()
        assert status == mis.WARNING and f"`{name}`" in msg and "within +/-" in msg, msg
        z = mis.reals(1.0)
        assert d.fmi2GetReal(c, mis.vrs(mis.vr_of(ident, "v_z")), 1, z) == mis.OK and z[0] == 0.0
        d.fmi2FreeInstance(c)


def test_controller_alone_at_hover_outputs_half_weight_and_no_tilt(fmus):
    from fmpy import simulate_fmu

    inp = np.array([(0.0, 0.6, 0.6), (2.0, 0.6, 0.6)], dtype=[("time", float), ("z", float), ("z_d", float)])
    r = simulate_fmu(fmus["controller"], stop_time=2.0, output_interval=0.02, input=inp,
                     start_values={"reference": 2},
                     output=["f_l", "f_r", "beta_l", "beta_r", "F_z", "tau[1]", "saturated", "P_l"])
    np.testing.assert_allclose(r["f_l"], M * G / 2, rtol=1e-15)
    np.testing.assert_allclose(r["f_r"], M * G / 2, rtol=1e-15)
    assert np.all(r["beta_l"] == 0) and np.all(r["beta_r"] == 0) and np.all(r["tau[1]"] == 0)
    np.testing.assert_allclose(r["F_z"], M * G, rtol=1e-15)
    assert not r["saturated"].any()
    # section 6 power model: 462.9 W at 23 N scales as f^1.5
    np.testing.assert_allclose(r["P_l"], 462.9 * (M * G / 2 / 23.0) ** 1.5, atol=0.2)


def test_controller_alone_follows_an_altitude_error_with_eq33(fmus):
    from fmpy import simulate_fmu

    # 10 cm low, at rest: F_z = m (g + k_z 0.1)
    inp = np.array([(0.0, 0.5, 0.6)], dtype=[("time", float), ("z", float), ("z_d", float)])
    r = simulate_fmu(fmus["controller"], stop_time=0.1, output_interval=0.02, input=inp,
                     start_values={"reference": 2}, output=["F_z"])
    np.testing.assert_allclose(r["F_z"], M * (G + 2.5 * 0.1), rtol=1e-12)


STATE_COLUMNS = ["x", "y", "z", "v_x", "v_y", "v_z"] + [f"R[{i},{j}]" for i in (1, 2, 3) for j in (1, 2, 3)] + \
    ["Omega[1]", "Omega[2]", "Omega[3]", "tau[1]", "tau[2]", "tau[3]", "F_z", "f_l", "f_r", "beta_l", "beta_r",
     "P_l", "P_r", "phi_d", "theta_d", "psi_d"]


@pytest.mark.parametrize("scenario", ["track", "stabilise-geometric", "stabilise-lmi", "hover-drift"])
def test_fmpy_closed_loop_reproduces_the_native_simulator(fmus, native, tmp_path, scenario):
    rows = closed_loop.run(scenario, fmus["controller"], fmus["plant"], 0.02, progress=False)
    path = tmp_path / f"{scenario}.csv"
    closed_loop.write_csv(path, rows)
    a, b = nf.read_csv(path), nf.read_csv(native / f"{scenario}.csv")
    assert len(a["t"]) == len(b["t"])
    np.testing.assert_array_equal(a["t"], b["t"])
    for c in STATE_COLUMNS:
        np.testing.assert_allclose(a[c], b[c], rtol=0, atol=1e-9, err_msg=c)
    np.testing.assert_array_equal(a["saturated"], b["saturated"])


def test_closed_loop_at_1khz_communication_matches_the_native_loop(fmus, native):
    # the controller holds its output between its 50 Hz ticks; the plant steps 1 ms per call
    rows = closed_loop.run("stabilise-lmi", fmus["controller"], fmus["plant"], 0.001, duration=5.0, progress=False)
    a = np.array(rows, dtype=float)
    b = nf.read_csv(native / "stabilise-lmi.csv")
    # compare at the control instants t = k 0.02
    idx = np.arange(0, len(rows), 20)
    for c in ["z", "R[1,2]", "Omega[3]", "f_l", "beta_r"]:
        k = closed_loop.HEADER.index(c)
        np.testing.assert_allclose(a[idx, k], b[c][: len(idx)], atol=1e-9, err_msg=c)


def test_estimator_mode_closes_the_loop_on_sensor_signals(fmus):
    # Noisy LSM9DS1-like sensors and a lidar; the controller estimates attitude (TRIAD +
    # eq. 46) and altitude (lidar + accelerometer) from them, taking off from the ground.
    # (A constant gyro bias is not used here: in thrust-only flight the specific force is
    # along body z whatever the tilt, so the filter cannot see a bias-driven tilt; see
    # the README, "Estimator mode".)
    noisy = {"acc_sigma": 0.02, "gyro_sigma": 0.005, "mag_sigma": 0.002, "lidar_sigma": 0.005, "seed": 7,
             "ground": True, "phi0": 0.0, "theta0": 0.0}  # standing level on the ground, as the drone does
    rows = closed_loop.run("hover-drift", fmus["controller"], fmus["plant"], 0.01, duration=20.0, progress=False,
                           extra_plant=noisy, extra_ctrl={"use_estimator": True, "k_b": 0.3})
    a = np.array(rows, dtype=float)
    h = closed_loop.HEADER
    late = a[:, 0] > 10
    z_err = a[late, h.index("z")] - 0.6
    assert np.abs(z_err).max() < 0.03, np.abs(z_err).max()
    tilt = np.degrees(np.abs(a[late][:, [h.index("phi"), h.index("theta")]]))
    assert tilt.max() < 1.5, tilt.max()


def test_user_plant_without_the_interface_is_rejected_by_name(fmus, tmp_path):
    with pytest.raises(FmuError) as e:
        closed_loop.run("track", fmus["controller"], fmus["controller"], 0.02, progress=False)
    assert "has no input `f_l`" in str(e.value)
    with pytest.raises(FmuError) as e:
        closed_loop.run("track", fmus["controller"], str(tmp_path / "missing.fmu"), 0.02, progress=False)
    assert "no such FMU" in str(e.value)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_realistic_profile_hover_in_estimator_mode_with_the_ground_phase(fmus, seed):
    # The plant's realistic profile (profile = 1): a unit drawn from the seed with the
    # LSM9DS1's gyro turn-on bias (up to 30 dps), accelerometer offset and scale error,
    # rotor drag, motor lag, AX-12A servos, ground contact. The controller runs the flight
    # binary's estimator (k_p, k_b as drone/flight.toml) with the 2 s pre-arm calibration
    # on the ground, then takes off and hovers 30 s. (Before the calibration existed, a
    # constant bias tilted the vehicle about 20 deg and it landed.)
    real = {"profile": 1, "seed": seed, "phi0": 0.0, "theta0": 0.0}
    ctrl = {"use_estimator": True, **tuned_gains(), "calibration.duration_s": 2.0}
    rows = closed_loop.run("hover-drift", fmus["controller"], fmus["plant"], 0.005, duration=40.0, progress=False,
                           extra_plant=real, extra_ctrl=ctrl)
    a = np.array(rows, dtype=float)
    h = closed_loop.HEADER
    t = a[:, 0]
    assert a[t < 1.9, h.index("f_l")].max() == 0.0  # motors off while calibrating
    late = t > 10
    z_err = a[late, h.index("z")] - 0.6
    assert np.abs(z_err).max() < 0.05, np.abs(z_err).max()
    tilt = np.degrees(np.abs(a[t > 3][:, [h.index("phi"), h.index("theta")]]))
    assert tilt.max() < 3.0, tilt.max()
    # without the ground phase the same unit tilts by the bias over 2 k_p
    rows = closed_loop.run("hover-drift", fmus["controller"], fmus["plant"], 0.005, duration=20.0, progress=False,
                           extra_plant=real, extra_ctrl={**ctrl, "calibration.duration_s": 0.0})
    b = np.array(rows, dtype=float)
    tilt_nc = np.degrees(np.abs(b[b[:, 0] > 3][:, [h.index("phi"), h.index("theta")]])).max()
    print(f"seed {seed}: tilt {tilt.max():.2f} deg with the ground phase, {tilt_nc:.1f} deg without")
    assert tilt_nc > 2 * tilt.max()
