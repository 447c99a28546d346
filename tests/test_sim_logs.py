"""Independent checks of the native simulator's logs, in numpy.

The Rust code is not imported: each check re-derives a quantity from the paper's equations
and compares it with what `bicopter-sim` logged.
"""
import math

import numpy as np
import pytest

from bicopter_tools.results import read_log

# The paper's parameters (section 6)
M, G = 4.7, 9.8
J = np.array([0.366, 0.171, 0.391])
L_M, L_P = 0.2539, 0.1483
C_T, C_D = 1.39e-6, 6.567e-8


read = read_log


def rot(d, k):
    return np.array([[d[f"R[{i},{j}]"][k] for j in (1, 2, 3)] for i in (1, 2, 3)])


def test_logged_wrench_is_the_eq11_image_of_the_logged_actuators(native):
    d = read(native / "track.csv")
    fl, fr, bl, br = d["f_l"], d["f_r"], d["beta_l"], d["beta_r"]
    # eq. (11b), written out independently
    tau1 = L_M * fl * np.cos(bl) - L_M * fr * np.cos(br)
    tau2 = L_P * fl * np.sin(bl) + L_P * fr * np.sin(br)
    tau3 = -L_M * fl * np.sin(bl) + L_M * fr * np.sin(br)
    fz = fl * np.cos(bl) + fr * np.cos(br)  # eq. (11a)
    unsat = d["saturated"] == 0
    assert unsat.sum() > 0.9 * len(unsat)
    for got, want in [(tau1, "tau[1]"), (tau2, "tau[2]"), (tau3, "tau[3]"), (fz, "F_z")]:
        np.testing.assert_allclose(got[unsat], d[want][unsat], rtol=1e-9, atol=1e-9)


def test_power_column_follows_the_section6_model(native):
    d = read(native / "stabilise-lmi.csv")
    f = d["f_l"]
    rpm = np.sqrt(f / C_T)
    p = f * C_D / C_T * rpm * 2 * math.pi / 60
    np.testing.assert_allclose(d["P_l"], p, rtol=1e-12)


def test_attitude_columns_are_rotations_and_zyx_euler_matches(native):
    d = read(native / "almost-global.csv")
    for k in range(0, len(d["t"]), 37):
        r = rot(d, k)
        assert np.abs(r.T @ r - np.eye(3)).max() < 1e-12
        assert abs(np.linalg.det(r) - 1) < 1e-12
        phi, theta, psi = d["phi"][k], d["theta"][k], d["psi"][k]
        cz, sz, cy, sy, cx, sx = (np.cos(psi), np.sin(psi), np.cos(theta), np.sin(theta), np.cos(phi), np.sin(phi))
        rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
        ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
        rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
        np.testing.assert_allclose(rz @ ry @ rx, r, atol=1e-12)


def test_eq36_reference_columns(native):
    d = read(native / "track.csv")
    a, w = math.pi / 6, 2 * math.pi / 5
    t = d["t"]
    yaw = (t > 4) & (t <= 16)
    roll = (t > 20) & (t <= 32)
    np.testing.assert_allclose(d["psi_d"][yaw], a * np.sin(w * t[yaw]), atol=1e-12)
    np.testing.assert_allclose(d["phi_d"][roll], a * np.sin(w * t[roll]), atol=1e-12)
    assert np.all(d["theta_d"][yaw | roll] == 0)


def test_vertical_motion_obeys_newton_eq6(native):
    # m dv_z/dt = -m g + e3^T R F_b, with F_b = (tau_2/l_p, 0, F_z) held over each 20 ms period
    d = read(native / "hover-drift.csv")
    dt = np.diff(d["t"])
    acc = np.diff(d["v_z"]) / dt
    k = np.arange(len(dt))
    fb_x = d["tau[2]"][k] / L_P
    thrust_z = d["R[3,1]"][k] * fb_x + d["R[3,3]"][k] * d["F_z"][k]
    model = -G + thrust_z / M
    # R changes within a period, so compare where the attitude has settled
    late = d["t"][k] > 3
    np.testing.assert_allclose(acc[late], model[late], atol=1e-3)


def test_plots_are_written(native, tmp_path):
    from bicopter_tools import plots

    plots.main([str(native), "--out", str(tmp_path)])
    for name in ["fig4_tracking.png", "fig5_attitude.png", "fig6_torques_actuators.png", "fig7_power.png",
                 "fig12_xy_drift.png", "prop2_almost_global.png"]:
        p = tmp_path / name
        assert p.exists() and p.stat().st_size > 10_000, name


def test_plots_name_the_bad_line(tmp_path):
    from bicopter_tools import plots

    bad = tmp_path / "track.csv"
    bad.write_text("t,z\n0,1\n0.02,oops\n")
    with pytest.raises(SystemExit) as e:
        plots.load(str(bad))
    assert "track.csv:3" in str(e.value) and "oops" in str(e.value)
