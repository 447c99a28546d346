"""Plots of bicopter run logs in the layout of the paper's figures.

Reads the CSV logs written by `bicopter-sim` (and, with the same columns, by the FMU
closed loop) and writes PNG figures:

  track.csv                              -> fig4_tracking.png   (fig. 4)
  stabilise-geometric.csv + -lmi.csv     -> fig5_attitude.png, fig6_torques_actuators.png,
                                            fig7_power.png       (figs. 5-7)
  hover-drift.csv                        -> fig12_xy_drift.png  (figs. 11-12)
  almost-global.csv                      -> prop2_almost_global.png

Usage: python3 scripts/plots.py LOG_DIR [--out DIR]
"""
import argparse
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from bicopter_tools.results import read_log as load  # noqa: E402

DEG = 180.0 / math.pi


def fig_tracking(d, out):
    """Fig. 4: Euler angles vs desired, altitude, torques, actuator commands."""
    t = d["t"]
    fig, ax = plt.subplots(4, 2, figsize=(12, 11), sharex=True)
    for i, (a, label) in enumerate([("phi", "roll"), ("theta", "pitch"), ("psi", "yaw")]):
        ax[i, 0].plot(t, [x * DEG for x in d[a + "_d"]], "r--", label="desired")
        ax[i, 0].plot(t, [x * DEG for x in d[a]], "b", label="actual")
        ax[i, 0].set_ylabel(f"{label} (deg)")
        ax[i, 0].legend(loc="upper right", fontsize=8)
    ax[3, 0].plot(t, d["z_d"], "r--", label="z_d")
    ax[3, 0].plot(t, d["z"], "b", label="z")
    ax[3, 0].set_ylabel("altitude (m)")
    ax[3, 0].legend(loc="lower right", fontsize=8)
    for k in (1, 2, 3):
        ax[0, 1].plot(t, d[f"tau[{k}]"], label=f"tau_{k}")
    ax[0, 1].set_ylabel("torque (N m)")
    ax[0, 1].legend(fontsize=8)
    ax[1, 1].plot(t, d["f_l"], label="f_l")
    ax[1, 1].plot(t, d["f_r"], label="f_r")
    ax[1, 1].set_ylabel("thrust (N)")
    ax[1, 1].legend(fontsize=8)
    ax[2, 1].plot(t, [x * DEG for x in d["beta_l"]], label="beta_l")
    ax[2, 1].plot(t, [x * DEG for x in d["beta_r"]], label="beta_r")
    ax[2, 1].set_ylabel("tilt (deg)")
    ax[2, 1].legend(fontsize=8)
    ax[3, 1].semilogy(t, [max(x, 1e-12) for x in d["att_err"]])
    ax[3, 1].set_ylabel("|log(R_d^T R)| (rad)")
    for a in ax[3]:
        a.set_xlabel("t (s)")
    fig.suptitle("Attitude and altitude tracking, eq. (36) (paper fig. 4)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig4_tracking.png"), dpi=110)
    plt.close(fig)


def fig_stabilisation(g, l, out):
    """Figs. 5-7: geometric vs LMI stabilisation from (pi/6, -pi/6, pi/6)."""
    runs = [("geometric", g, "b"), ("LMI", l, "r")]
    fig, ax = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    for name, d, c in runs:
        for i, (a, label) in enumerate([("phi", "roll"), ("theta", "pitch"), ("psi", "yaw")]):
            ax[i].plot(d["t"], [x * DEG for x in d[a]], c, label=name)
            ax[i].set_ylabel(f"{label} (deg)")
    ax[0].legend()
    ax[2].set_xlabel("t (s)")
    fig.suptitle("Attitude stabilisation: LMI vs geometric (paper fig. 5)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig5_attitude.png"), dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(3, 2, figsize=(12, 8), sharex=True)
    for name, d, c in runs:
        for k in (1, 2, 3):
            ax[k - 1, 0].plot(d["t"], d[f"tau[{k}]"], c, label=name)
            ax[k - 1, 0].set_ylabel(f"tau_{k} (N m)")
        ax[0, 1].plot(d["t"], d["f_l"], c, label=f"{name} f_l")
        ax[0, 1].plot(d["t"], d["f_r"], c + "--", label=f"{name} f_r")
        ax[1, 1].plot(d["t"], [x * DEG for x in d["beta_l"]], c, label=f"{name} beta_l")
        ax[1, 1].plot(d["t"], [x * DEG for x in d["beta_r"]], c + "--", label=f"{name} beta_r")
        ax[2, 1].semilogy(d["t"], [max(x, 1e-12) for x in d["att_err"]], c, label=name)
    ax[0, 0].legend()
    ax[0, 1].set_ylabel("thrust (N)")
    ax[0, 1].legend(fontsize=7)
    ax[1, 1].set_ylabel("tilt (deg)")
    ax[1, 1].legend(fontsize=7)
    ax[2, 1].set_ylabel("attitude error (rad)")
    ax[2, 1].legend()
    for a in ax[2]:
        a.set_xlabel("t (s)")
    fig.suptitle("Torques and actuator commands: LMI vs geometric (paper fig. 6)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig6_torques_actuators.png"), dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for name, d, c in runs:
        ax[0].plot(d["t"], d["P_l"], c, label=name)
        ax[1].plot(d["t"], d["P_r"], c, label=name)
    ax[0].set_ylabel("P_l (W)")
    ax[1].set_ylabel("P_r (W)")
    ax[0].legend()
    ax[1].set_xlabel("t (s)")
    fig.suptitle("Power per thruster: LMI vs geometric (paper fig. 7)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig7_power.png"), dpi=110)
    plt.close(fig)


def fig_drift(d, out):
    """Figs. 11-12: altitude and attitude during take-off; XY position and velocity drift."""
    t = d["t"]
    fig, ax = plt.subplots(2, 2, figsize=(11, 7))
    ax[0, 0].plot(t, d["z_d"], "r--", label="z_d")
    ax[0, 0].plot(t, d["z"], "b", label="z")
    ax[0, 0].set_ylabel("altitude (m)")
    ax[0, 0].legend()
    for a, label in [("phi", "roll"), ("theta", "pitch"), ("psi", "yaw")]:
        ax[0, 1].plot(t, [x * DEG for x in d[a]], label=label)
    ax[0, 1].set_ylabel("attitude (deg)")
    ax[0, 1].legend()
    ax[1, 0].plot(t, d["x"], label="x")
    ax[1, 0].plot(t, d["y"], label="y")
    ax[1, 0].set_ylabel("position (m)")
    ax[1, 0].legend()
    ax[1, 1].plot(t, d["v_x"], label="v_x")
    ax[1, 1].plot(t, d["v_y"], label="v_y")
    ax[1, 1].set_ylabel("velocity (m/s)")
    ax[1, 1].legend()
    for a in ax[1]:
        a.set_xlabel("t (s)")
    fig.suptitle("Take-off and hover with R_d = I: altitude held, XY drifts (paper figs. 11-12)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig12_xy_drift.png"), dpi=110)
    plt.close(fig)


def fig_almost_global(d, out):
    """Proposition 2: the error function decays from a 170 deg initial error."""
    fig, ax = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    ax[0].plot(d["t"], [x * DEG for x in d["att_err"]])
    ax[0].set_ylabel("attitude error (deg)")
    ax[1].semilogy(d["t"], [max(x, 1e-16) for x in d["Psi"]])
    ax[1].set_ylabel("Psi = tr(I - R_e)")
    ax[1].set_xlabel("t (s)")
    fig.suptitle("Almost-global convergence from 170 deg (Proposition 2, torque applied directly)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "prop2_almost_global.png"), dpi=110)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("log_dir", help="directory holding the CSV logs")
    ap.add_argument("--out", help="directory for the PNG files (default: LOG_DIR/plots)")
    args = ap.parse_args(argv)
    out = args.out or os.path.join(args.log_dir, "plots")
    os.makedirs(out, exist_ok=True)
    path = lambda name: os.path.join(args.log_dir, name)  # noqa: E731
    made = []
    if os.path.exists(path("track.csv")):
        fig_tracking(load(path("track.csv")), out)
        made.append("fig4_tracking.png")
    if os.path.exists(path("stabilise-geometric.csv")) and os.path.exists(path("stabilise-lmi.csv")):
        fig_stabilisation(load(path("stabilise-geometric.csv")), load(path("stabilise-lmi.csv")), out)
        made += ["fig5_attitude.png", "fig6_torques_actuators.png", "fig7_power.png"]
    if os.path.exists(path("hover-drift.csv")):
        fig_drift(load(path("hover-drift.csv")), out)
        made.append("fig12_xy_drift.png")
    if os.path.exists(path("almost-global.csv")):
        fig_almost_global(load(path("almost-global.csv")), out)
        made.append("prop2_almost_global.png")
    if not made:
        sys.exit(f"no known logs (track.csv, stabilise-*.csv, hover-drift.csv, almost-global.csv) in {args.log_dir}")
    for m in made:
        print(os.path.join(out, m))


if __name__ == "__main__":
    main()
