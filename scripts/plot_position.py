#!/usr/bin/env python3
"""Plots of position control (docs/position-control.md) from `bicopter-sim` logs.

  --drift hover-drift.csv --hold position-hold.csv
        -> fig12_position_control.png: the paper's fig. 12 redone, XY position and velocity
           of the same take-off from a 2 deg tilt without position control (the paper's laws)
           and with it
  --eight LABEL=figure-eight.csv (repeatable: ideal, realistic flow, realistic mocap, ...)
        -> figure_eight_xy.png (XY tracking) and position_error.png (error over time)

Usage: python3 scripts/plot_position.py --drift A.csv --hold B.csv --eight ideal=C.csv --out DIR
"""
import argparse
import math
import os

from bicopter_tools.plots import load, plt


def fig12(drift, hold, out):
    fig, ax = plt.subplots(2, 2, figsize=(11, 7))
    for d, name, style in [(drift, "attitude + altitude laws (paper)", "r"),
                           (hold, "position control on SE(3)", "b")]:
        t = d["t"]
        ax[0, 0].plot(t, d["x"], style, label=f"x, {name}")
        ax[0, 0].plot(t, d["y"], style + "--", label=f"y, {name}")
        ax[0, 1].plot(t, d["v_x"], style, label=f"v_x, {name}")
        ax[0, 1].plot(t, d["v_y"], style + "--", label=f"v_y, {name}")
        ax[1, 0].plot(d["x"], d["y"], style, label=name)
        ax[1, 1].plot(t, d["z"], style, label=name)
    ax[0, 0].set_ylabel("position (m)")
    ax[0, 1].set_ylabel("velocity (m/s)")
    ax[1, 0].set_xlabel("x (m)")
    ax[1, 0].set_ylabel("y (m)")
    ax[1, 0].set_aspect("equal", adjustable="datalim")
    ax[1, 1].set_ylabel("altitude (m)")
    for a in (ax[0, 0], ax[0, 1], ax[1, 1]):
        a.set_xlabel("t (s)")
    for a in ax.flat:
        a.legend(fontsize=7)
        a.grid(alpha=0.3)
    end = lambda d: math.hypot(d["x"][-1], d["y"][-1])  # noqa: E731
    fig.suptitle(f"Paper fig. 12 redone: XY drift {end(drift):.2f} m without position control, "
                 f"{end(hold) * 1000:.1f} mm with it (t = {drift['t'][-1]:.0f} s)")
    fig.tight_layout()
    path = os.path.join(out, "fig12_position_control.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def eight(runs, out):
    fig, ax = plt.subplots(figsize=(8, 5))
    first = runs[0][1]
    ax.plot(first["x_d"], first["y_d"], "k--", lw=1, label="reference")
    for label, d in runs:
        ax.plot(d["x"], d["y"], lw=1, label=label)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    ax.set_title("Figure-eight, 2 m x 1 m: XY tracking")
    fig.tight_layout()
    p1 = os.path.join(out, "figure_eight_xy.png")
    fig.savefig(p1, dpi=110)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(9, 4.5))
    for label, d in runs:
        e = [math.sqrt((x - xd) ** 2 + (y - yd) ** 2 + (z - zd) ** 2) if not math.isnan(xd) else math.nan
             for x, y, z, xd, yd, zd in zip(d["x"], d["y"], d["z"], d["x_d"], d["y_d"], d["z_d"])]
        ax.semilogy(d["t"], [max(v, 1e-6) for v in e], lw=1, label=label)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("|x - x_d| (m)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    ax.set_title("Position error over time (true position against the reference)")
    fig.tight_layout()
    p2 = os.path.join(out, "position_error.png")
    fig.savefig(p2, dpi=110)
    plt.close(fig)
    return [p1, p2]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--drift", help="hover-drift.csv (the paper's laws)")
    ap.add_argument("--hold", help="position-hold.csv (position control), same duration")
    ap.add_argument("--eight", action="append", default=[], metavar="LABEL=CSV",
                    help="a figure-eight run to plot (repeatable)")
    ap.add_argument("--out", required=True, help="output directory")
    a = ap.parse_args()
    if bool(a.drift) != bool(a.hold):
        ap.error("--drift and --hold go together")
    runs = []
    for spec in a.eight:
        if "=" not in spec:
            ap.error(f"--eight {spec!r}: expected LABEL=CSV")
        label, path = spec.split("=", 1)
        d = load(path)
        for c in ("x_d", "y_d", "x", "y", "z", "z_d"):
            if c not in d:
                ap.error(f"{path}: no column {c!r}: not a position-control log")
        runs.append((label, d))
    os.makedirs(a.out, exist_ok=True)
    made = []
    if a.drift:
        made.append(fig12(load(a.drift), load(a.hold), a.out))
    if runs:
        made += eight(runs, a.out)
    if not made:
        ap.error("nothing to plot: give --drift/--hold and/or --eight")
    for p in made:
        print(p)


if __name__ == "__main__":
    main()
