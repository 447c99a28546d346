"""Independent cross-checks of the Rust attitude estimator (controller::estimation):
TRIAD against ahrs.filters.TRIAD, the filter against a separate numpy implementation of
eq. (46) sample by sample, and its converged attitude and bias against ahrs.filters.Mahony.

The Rust code runs through `bicopter-estimate` (sim crate) on CSV files.
"""
import math
import os
import subprocess

import numpy as np
import pytest
from ahrs.common.orientation import q2R
from ahrs.filters import TRIAD, Mahony

from bicopter_tools import ROOT
from bicopter_tools import numpy_filter as nf

FIELD_NWU = np.array([0.40, 0.0, -0.10])


@pytest.fixture(scope="module")
def exe():
    subprocess.run(["cargo", "build", "--release", "-q", "-p", "sim", "--bin", "bicopter-estimate"], cwd=ROOT, check=True)
    return os.path.join(ROOT, "target", "release", "bicopter-estimate")


def rz(a):
    return np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])


def random_rotation(rng):
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    return nf.expm_so3(axis * rng.uniform(0, np.pi))


def test_triad_matches_ahrs_on_noisy_vectors(exe, tmp_path):
    rng = np.random.default_rng(5)
    n = 500
    rots = [random_rotation(rng) for _ in range(n)]
    acc = np.array([r.T @ [0, 0, 9.81] for r in rots]) + rng.normal(0, 0.05, (n, 3))
    mag = np.array([r.T @ FIELD_NWU for r in rots]) + rng.normal(0, 0.005, (n, 3))
    src = tmp_path / "vec.csv"
    np.savetxt(src, np.column_stack([acc, mag]), delimiter=",", comments="",
               header="acc_x,acc_y,acc_z,mag_x,mag_y,mag_z", fmt="%.17g")
    out = tmp_path / "triad.csv"
    subprocess.run([exe, "triad", str(src), "--out", str(out)], check=True)
    got = nf.read_csv(out)
    for k in range(n):
        r_rust = np.array([[got[f"R[{i},{j}]"][k] for j in (1, 2, 3)] for i in (1, 2, 3)])
        # ahrs returns A = R^T (reference vectors into the body frame); NWU references
        a = TRIAD(v1=np.array([0.0, 0.0, 1.0]), v2=FIELD_NWU / np.linalg.norm(FIELD_NWU)).estimate(acc[k], mag[k])
        np.testing.assert_allclose(a.T, r_rust, atol=1e-9)
        # noisy, so not the truth exactly, but close
        assert np.abs(r_rust - rots[k]).max() < 0.05


def test_triad_reports_degenerate_rows(exe, tmp_path):
    src = tmp_path / "bad.csv"
    src.write_text("acc_x,acc_y,acc_z,mag_x,mag_y,mag_z\n0,0,0,0.4,0,-0.1\n0,0,9.8,0,0,-0.3\n0,0,9.8,0.4,0,-0.1\n")
    out = tmp_path / "out.csv"
    subprocess.run([exe, "triad", str(src), "--out", str(out)], check=True)
    lines = out.read_text().splitlines()
    assert "accelerometer vector is zero" in lines[1]
    assert "parallel to gravity" in lines[2]
    assert lines[3].startswith("1,")  # level, north: identity


def test_filter_matches_numpy_eq46_sample_by_sample(exe, tmp_path):
    t, acc, gyro, mag, _, _ = nf.gimbal_data(seconds=20.0, rate=200.0, seed=3)
    src = tmp_path / "imu.csv"
    nf.write_csv(src, t, acc, gyro, mag)
    out = tmp_path / "est.csv"
    subprocess.run([exe, "replay", str(src), "--no-lowpass", "--kp", "4.0", "--kb", "0.3", "--out", str(out)], check=True)
    got = nf.read_csv(out)
    r_np, b_np = nf.replay(t, acc, gyro, mag, k_p=4.0, k_b=0.3)
    for i in (1, 2, 3):
        for j in (1, 2, 3):
            np.testing.assert_allclose(got[f"R_hat[{i},{j}]"], r_np[:, i - 1, j - 1], atol=1e-9)
    np.testing.assert_allclose(np.column_stack([got["bias_x"], got["bias_y"], got["bias_z"]]), b_np, atol=1e-9)


def test_converged_attitude_and_bias_agree_with_ahrs_mahony(exe, tmp_path):
    # Static attitude, constant gyro bias, light noise. ahrs' Mahony is the explicit filter
    # with an ENU magnetometer reference: R_NWU = Rz(-90 deg) R_ENU (docs/control-notes.md 2).
    rng = np.random.default_rng(9)
    r_true = nf.expm_so3(np.array([0.2, -0.3, 0.8]))
    bias = np.array([0.01, -0.02, 0.015])
    rate, seconds = 100.0, 400.0
    n = int(rate * seconds)
    t = np.arange(n) / rate
    acc = np.tile(r_true.T @ [0, 0, 9.8], (n, 1)) + rng.normal(0, 0.01, (n, 3))
    mag = np.tile(r_true.T @ FIELD_NWU, (n, 1)) + rng.normal(0, 0.0005, (n, 3))
    gyro = np.tile(bias, (n, 1)) + rng.normal(0, 0.002, (n, 3))
    src = tmp_path / "static.csv"
    nf.write_csv(src, t, acc, gyro, mag)
    out = tmp_path / "est.csv"
    subprocess.run([exe, "replay", str(src), "--kb", "0.5", "--out", str(out)], check=True)
    got = nf.read_csv(out)
    tail = t > seconds - 50
    b_rust = np.array([got["bias_x"][tail].mean(), got["bias_y"][tail].mean(), got["bias_z"][tail].mean()])
    k = n - 1
    r_rust = np.array([[got[f"R_hat[{i},{j}]"][k] for j in (1, 2, 3)] for i in (1, 2, 3)])

    m = Mahony(frequency=rate, k_P=1.0, k_I=0.3)
    q = np.array([1.0, 0.0, 0.0, 0.0])
    b_ahrs = []
    for i in range(n):
        q = m.updateMARG(q, gyr=gyro[i], acc=acc[i], mag=mag[i] * 1000)
        if tail[i]:
            b_ahrs.append(m.b.copy())
    r_ahrs = rz(-np.pi / 2) @ q2R(q)
    b_ahrs = np.mean(b_ahrs, axis=0)

    def angle(a, b):
        c = (np.trace(a.T @ b) - 1) / 2
        return math.acos(max(-1.0, min(1.0, c)))

    assert angle(r_rust, r_true) < math.radians(0.1)
    assert angle(r_ahrs, r_true) < math.radians(0.1)
    assert angle(r_rust, r_ahrs) < math.radians(0.1)
    np.testing.assert_allclose(b_rust, bias, atol=5e-4)
    np.testing.assert_allclose(b_ahrs, bias, atol=5e-4)
    np.testing.assert_allclose(b_rust, b_ahrs, atol=5e-4)


def test_malformed_log_names_file_and_line(exe, tmp_path):
    src = tmp_path / "broken.csv"
    src.write_text("t,acc_x,acc_y,acc_z,gyro_x,gyro_y,gyro_z,mag_x,mag_y,mag_z\n"
                   "0,0,0,9.8,0,0,0,0.4,0,-0.1\n0.01,0,0,9.8,0,x,0,0.4,0,-0.1\n")
    r = subprocess.run([exe, "replay", str(src), "--out", str(tmp_path / "o.csv")], capture_output=True, text=True)
    assert r.returncode != 0
    assert "broken.csv:3" in r.stderr and "gyro_y" in r.stderr, r.stderr
    src.write_text("t,acc_x\n0,1\n")
    r = subprocess.run([exe, "replay", str(src), "--out", str(tmp_path / "o.csv")], capture_output=True, text=True)
    assert r.returncode != 0 and "missing column `acc_y`" in r.stderr, r.stderr
