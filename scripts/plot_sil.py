#!/usr/bin/env python3
"""Plots of drone SIL runs: the realistic hover with and without the pre-arm calibration.

Each run directory holds `truth.csv` (the simulated vehicle, with its true gyro bias) and
`flight.csv` (the flight binary's log: its estimates). The figure shows, per run, roll and
pitch truth against the estimate, the altitude, and the gyro-bias estimate against the
true bias.

Usage: python3 scripts/plot_sil.py --run LABEL=DIR [--run LABEL=DIR ...] --out FILE.png
"""
import argparse
import csv
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

DEG = 180.0 / math.pi


def load(path):
    """Columns by name; rows whose number fields do not parse (the final event row) are skipped."""
    with open(path, newline="") as f:
        r = csv.DictReader(f)
        cols = {h: [] for h in r.fieldnames}
        for row in r:
            try:
                vals = {h: float(row[h]) for h in r.fieldnames if h not in ("event",)}
            except (ValueError, TypeError):
                continue
            for h, v in vals.items():
                cols[h].append(v)
    return cols


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--run", action="append", required=True, help="LABEL=DIR with truth.csv and flight.csv")
    ap.add_argument("--out", required=True, help="PNG file to write")
    a = ap.parse_args(argv)
    runs = []
    for spec in a.run:
        if "=" not in spec:
            sys.exit(f"--run {spec!r}: expected LABEL=DIR")
        label, d = spec.split("=", 1)
        runs.append((label, load(f"{d}/truth.csv"), load(f"{d}/flight.csv")))
    fig, ax = plt.subplots(4, len(runs), figsize=(6 * len(runs), 11), squeeze=False, sharex="col")
    for c, (label, tr, fl) in enumerate(runs):
        for r, (true, est, name) in enumerate([("phi", "roll", "roll"), ("theta", "pitch", "pitch")]):
            ax[r][c].plot(tr["t"], [x * DEG for x in tr[true]], label=f"{name} truth")
            ax[r][c].plot(fl["t"], [x * DEG for x in fl[est]], "--", label=f"{name} estimate")
            ax[r][c].set_ylabel(f"{name} (deg)")
            ax[r][c].legend(loc="upper right", fontsize=8)
        ax[0][c].set_title(label)
        ax[2][c].plot(tr["t"], tr["z"], label="z truth")
        ax[2][c].plot(fl["t"], fl["z_est"], "--", label="z estimate")
        ax[2][c].set_ylabel("altitude (m)")
        ax[2][c].legend(loc="lower right", fontsize=8)
        for k, axis in enumerate("xyz"):
            line, = ax[3][c].plot(tr["t"], tr[f"bias_{axis}"], label=f"true bias {axis}")
            ax[3][c].plot(fl["t"], fl[f"b_hat_{axis}"], "--", color=line.get_color(), label=f"estimate {axis}")
        ax[3][c].set_ylabel("gyro bias (rad/s)")
        ax[3][c].set_xlabel("t (s)")
        ax[3][c].legend(loc="right", fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(a.out, dpi=90)
    print(a.out)


if __name__ == "__main__":
    main()
