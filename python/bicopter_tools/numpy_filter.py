"""A straightforward numpy implementation of the paper's estimator (eqs. 43-46), written
independently of the Rust code: TRIAD, then the passive complementary filter integrated
with the exact exponential map, no low-pass filtering. It is the baseline of
scripts/bench_estimator.py and a sample-by-sample cross-check in tests/.
"""
import numpy as np

from bicopter_tools import results


def hat(w):
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def vee_antisym(a):
    """(A - A^T)^vee"""
    return np.array([a[2, 1] - a[1, 2], a[0, 2] - a[2, 0], a[1, 0] - a[0, 1]])


def expm_so3(w):
    """Rodrigues' formula for exp(hat(w))."""
    t = np.linalg.norm(w)
    k = hat(w)
    if t < 1e-4:
        t2 = t * t
        a, b = 1 - t2 / 6 + t2 * t2 / 120, 0.5 - t2 / 24 + t2 * t2 / 720
    else:
        a, b = np.sin(t) / t, (1 - np.cos(t)) / (t * t)
    return np.eye(3) + a * k + b * (k @ k)


def triad(acc, mag):
    """R_1 = [r1 r2 r3]^T with r3 = acc/|acc| (specific force), West = r3 x m, North = West x r3."""
    r3 = acc / np.linalg.norm(acc)
    m = mag / np.linalg.norm(mag)
    west = np.cross(r3, m)
    p = west / np.linalg.norm(west)
    r1 = np.cross(p, r3)
    r2 = np.cross(r3, r1)
    return np.vstack([r1, r2, r3])


def replay(t, acc, gyro, mag, k_p=1.6 * np.pi, k_b=0.05):
    """Eq. (46) over arrays of shape (n,) and (n, 3); returns R_hat (n, 3, 3), b_hat (n, 3)."""
    n = len(t)
    r_hat = np.empty((n, 3, 3))
    b_hat = np.empty((n, 3))
    r = triad(acc[0], mag[0])
    b = np.zeros(3)
    r_hat[0], b_hat[0] = r, b
    for k in range(1, n):
        dt = t[k] - t[k - 1]
        r1 = triad(acc[k], mag[k])
        innov = vee_antisym(r.T @ r1)
        r = r @ expm_so3((gyro[k] - b + k_p * innov) * dt)
        b = b - k_b * innov * dt
        r_hat[k], b_hat[k] = r, b
    return r_hat, b_hat


def gimbal_data(seconds=60.0, rate=200.0, amp_deg=20.0, freq=1.0, seed=1,
                bias=(0.01, -0.02, 0.015), field=(0.40, 0.0, -0.10)):
    """Noisy IMU samples of a +/-amp two-axis sinusoid (roll, and pitch a quarter period
    behind), no lever arm: columns t, acc, gyro, mag, and the true roll and pitch."""
    rng = np.random.default_rng(seed)
    t = np.arange(int(seconds * rate)) / rate
    a, w = np.radians(amp_deg), 2 * np.pi * freq
    phi, theta = a * np.sin(w * t), a * np.sin(w * t - np.pi / 2)
    phid, thetad = a * w * np.cos(w * t), a * w * np.cos(w * t - np.pi / 2)
    n = len(t)
    acc, gyro, mag = np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 3))
    for k in range(n):
        cf, sf, ct, st = np.cos(phi[k]), np.sin(phi[k]), np.cos(theta[k]), np.sin(theta[k])
        ry = np.array([[ct, 0, st], [0, 1, 0], [-st, 0, ct]])
        rx = np.array([[1, 0, 0], [0, cf, -sf], [0, sf, cf]])
        r = ry @ rx
        # body rates of ZYX angles with psi = 0
        gyro[k] = [phid[k] - st * 0, cf * thetad[k], -sf * thetad[k]]
        acc[k] = r.T @ np.array([0, 0, 9.8])
        mag[k] = r.T @ np.array(field)
    acc += rng.normal(0, 0.02, acc.shape)
    gyro += np.array(bias) + rng.normal(0, 0.01, gyro.shape)
    mag += rng.normal(0, 0.003, mag.shape)
    return t, acc, gyro, mag, phi, theta


def write_csv(path, t, acc, gyro, mag):
    cols = ["t", "acc_x", "acc_y", "acc_z", "gyro_x", "gyro_y", "gyro_z", "mag_x", "mag_y", "mag_z"]
    data = np.column_stack([t, acc, gyro, mag])
    np.savetxt(path, data, delimiter=",", header=",".join(cols), comments="", fmt="%.17g")


def read_csv(path):
    """A CSV log (quoted headers such as "R[1,1]" allowed) as a dict of column -> array."""
    return results.read_log(path)
