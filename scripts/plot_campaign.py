#!/usr/bin/env python3
"""Plots of a campaign directory (either engine's results.csv): a histogram per metric, a
success map over two parameters, and for a gain sweep the Pareto front of settle time
against rotor energy (the median over each grid point's draws, successful runs only).

Writes OUT/plots/hist_<metric>.png, OUT/plots/success_map.png, and with a grid
OUT/plots/pareto.png and OUT/pareto.csv (every grid point, `front` = 1 on the front).
Each file is written to a temporary name and renamed.

The success map's axes are the spec's [plot] success_map, else --map X,Y, else the first two
varied parameters.

Examples:
  .venv/bin/python scripts/plot_campaign.py out/campaign/small
  .venv/bin/python scripts/plot_campaign.py out/campaign/robustness --map m,l_p
"""
import argparse
import csv
import json
import math
import os
import sys
import tomllib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

GAINS = ["k_R[1]", "k_R[2]", "k_R[3]", "k_Omega[1]", "k_Omega[2]", "k_Omega[3]", "k_z", "k_v"]


def save(fig, path):
    tmp = path + f".tmp{os.getpid()}.png"
    fig.savefig(tmp, dpi=110)
    plt.close(fig)
    os.replace(tmp, path)


def load(d):
    with open(os.path.join(d, "results.csv"), newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise SystemExit(f"{d}/results.csv is empty")
    h = rows[0]
    return h, rows[1:]


def median(v):
    v = sorted(v)
    return v[len(v) // 2] if v else math.nan


def pareto(points):
    """Indices of the non-dominated (settle, energy) points (both minimised)."""
    front = []
    for i, (s, e) in enumerate(points):
        if not (math.isfinite(s) and math.isfinite(e)):
            continue
        if not any((s2 <= s and e2 <= e) and (s2 < s or e2 < e) for j, (s2, e2) in enumerate(points) if j != i):
            front.append(i)
    return front


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dir", help="campaign output directory (results.csv, summary.json, spec.toml)")
    ap.add_argument("--map", help="success-map axes X,Y (parameter columns)")
    args = ap.parse_args(argv)
    h, rows = load(args.dir)
    col = {n: i for i, n in enumerate(h)}
    with open(os.path.join(args.dir, "summary.json")) as f:
        summary = json.load(f)
    with open(os.path.join(args.dir, "spec.toml"), "rb") as f:
        spec = tomllib.load(f)
    out = os.path.join(args.dir, "plots")
    os.makedirs(out, exist_ok=True)
    def good(r):  # without a success column (a metrics subset), a run without error counts
        return r[col["success"]] == "true" if "success" in col else r[col["error"]] == ""

    ok = [r for r in rows if good(r)]
    metrics = [m for m in summary["metrics"]]
    for m in metrics:
        v = [float(r[col[m]]) for r in ok]
        v = [x for x in v if math.isfinite(x)]
        fig, ax = plt.subplots(figsize=(5, 3.4))
        ax.hist(v, bins=40, color="tab:blue")
        ax.set_xlabel(m)
        ax.set_ylabel("runs")
        ax.set_title(f"{m}: {len(v)} successful runs of {len(rows)}", fontsize=9)
        fig.tight_layout()
        save(fig, os.path.join(out, f"hist_{m}.png"))
    axes = None
    if args.map:
        axes = args.map.split(",")
    elif spec.get("plot", {}).get("success_map"):
        axes = spec["plot"]["success_map"]
    elif len(summary["varied"]) >= 2:
        axes = summary["varied"][:2]
    if axes:
        for a in axes:
            if a not in col:
                raise SystemExit(f"--map: `{a}` is not a column of results.csv")
        fig, ax = plt.subplots(figsize=(5.5, 4.5))
        for ok_flag, colour, label in [(True, "tab:green", "success"), (False, "tab:red", "failed")]:
            sel = [r for r in rows if good(r) == ok_flag]
            ax.scatter([float(r[col[axes[0]]]) for r in sel], [float(r[col[axes[1]]]) for r in sel], s=6,
                       c=colour, label=f"{label} ({len(sel)})")
        ax.set_xlabel(axes[0])
        ax.set_ylabel(axes[1])
        ax.legend(fontsize=8)
        ax.set_title(f"{summary['scenario']}: success over {axes[0]} x {axes[1]}", fontsize=9)
        fig.tight_layout()
        save(fig, os.path.join(out, "success_map.png"))
    if summary["grid_points"] > 1 and "settle_time" in col and "energy" in col:
        gp = {}
        for r in rows:
            gp.setdefault(int(r[col["grid_point"]]), []).append(r)
        pts, labels, rates = [], [], []
        keys = sorted(gp)
        for g in keys:
            sel = [r for r in gp[g] if good(r)]
            pts.append((median([float(r[col["settle_time"]]) for r in sel]),
                        median([float(r[col["energy"]]) for r in sel])))
            r0 = gp[g][0]
            labels.append("k_R=" + "/".join(f"{float(r0[col[k]]):g}" for k in GAINS[:3]) + " k_Om="
                          + "/".join(f"{float(r0[col[k]]):g}" for k in GAINS[3:6]))
            rates.append(len(sel) / len(gp[g]))
        front = set(pareto(pts))
        tmp = os.path.join(args.dir, f"pareto.csv.tmp{os.getpid()}")
        with open(tmp, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["grid_point"] + GAINS + ["success_rate", "median_settle_time", "median_energy", "front"])
            for i, g in enumerate(keys):
                r0 = gp[g][0]
                w.writerow([g] + [r0[col[k]] for k in GAINS] + [rates[i], pts[i][0], pts[i][1], int(i in front)])
        os.replace(tmp, os.path.join(args.dir, "pareto.csv"))
        fig, ax = plt.subplots(figsize=(7, 5))
        ax.scatter([p[0] for p in pts], [p[1] for p in pts], s=14, c="tab:gray", label="grid point (median)")
        fr = sorted(front, key=lambda i: pts[i][0])
        ax.plot([pts[i][0] for i in fr], [pts[i][1] for i in fr], "o-", c="tab:red", label="Pareto front")
        for i in fr:
            ax.annotate(labels[i], pts[i], fontsize=6, xytext=(3, 3), textcoords="offset points")
        ax.set_xlabel("settle time to 1 mrad (s, median over draws)")
        ax.set_ylabel("rotor energy (J, median over draws)")
        ax.legend(fontsize=8)
        ax.set_title(f"{summary['scenario']}: {len(keys)} gain points x {summary['runs_per_grid_point']} draws",
                     fontsize=9)
        fig.tight_layout()
        save(fig, os.path.join(out, "pareto.png"))
        print("Pareto front (median settle time s, median energy J, success rate):")
        for i in fr:
            print(f"  {labels[i]:<40} {pts[i][0]:6.2f} s {pts[i][1]:9.1f} J {rates[i]:5.0%}")
    print(f"plots in {out}", file=sys.stderr)


if __name__ == "__main__":
    main()
