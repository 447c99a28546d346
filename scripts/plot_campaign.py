#!/usr/bin/env python3
"""Plots of a campaign directory (either engine's results.csv): a histogram per metric (the
successful runs and, stacked on them, the failed ones, with the metric's unit, on a log axis
when the values span more than three decades), a success map over two parameters, and for a
gain sweep the Pareto front of settle time against rotor energy (the median over each grid
point's draws, successful runs only; the front's points numbered, their gains listed).

With failures, it ranks what explains them (each parameter's, and the initial tilt's, mutual
information with failure), fits a decision tree of depth 3 on failure and prints its leaves
where most runs fail as rules, and the rule of one or two conditions of best F1 score.

Writes OUT/report/index.html (the plots, the ranking and the rules, the counts and failures by cause,
the metrics' statistics with their units, the engine, host and duration of the last session
from OUT/session.json, and the spec), OUT/plots/hist_<metric>.png, OUT/plots/success_map.png,
with failures
OUT/plots/failure_rates.png (the failure rate over each feature in the ranking's order, with
the failures' causes from summary.json), and with a grid OUT/plots/pareto.png and OUT/pareto.csv (every
grid point, `front` = 1 on the front).
Each file is written to a temporary name and renamed.

The success map's axes are the spec's [plot] success_map, else --map X,Y, else the two varied
parameters that separate the failed runs from the successful ones best (the largest
difference of their mean ranks); the failed runs are drawn over the successful ones.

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


def separation(rows, c, good):
    """How well column `c` separates failed from successful runs: the difference of their
    mean ranks (tied values share their mid-rank), as a fraction of the runs (0: not at
    all)."""
    vals = sorted((float(r[c]), i) for i, r in enumerate(rows))
    rank, k = {}, 0
    while k < len(vals):
        j = k
        while j + 1 < len(vals) and vals[j + 1][0] == vals[k][0]:
            j += 1
        for m in range(k, j + 1):
            rank[vals[m][1]] = (k + j) / 2
        k = j + 1
    bad = [rank[i] for i, r in enumerate(rows) if not good(r)]
    ok = [rank[i] for i, r in enumerate(rows) if good(r)]
    if not bad or not ok:
        return 0.0
    return abs(sum(bad) / len(bad) - sum(ok) / len(ok)) / len(rows)


def failure_rates(names, x, bad, title, path):
    """One panel per feature (`names`, the columns of `x`; `bad` marks the failed runs): the
    failure rate over its values (each value when it takes at most 6, else 5 bins of equal
    counts), the runs per bar on it."""
    import numpy as np

    n = len(names)
    per_row = min(n, 6)
    nrows = math.ceil(n / per_row)
    fig, axs = plt.subplots(nrows, per_row, figsize=(2.2 * per_row + 0.5, 2.6 * nrows), squeeze=False, sharey=True)
    flat = [a for row in axs for a in row]
    for ax in flat[n:]:
        ax.axis("off")
    for j, (ax, c) in enumerate(zip(flat, names)):
        order = np.argsort(x[:, j], kind="stable")
        v = x[order, j]
        distinct = np.unique(v)
        if len(distinct) <= 6:
            groups = [(f"{d:g}", order[v == d]) for d in distinct]
        else:
            k = len(v)
            groups = [(f"{v[b * k // 5]:.3g}-\n{v[(b + 1) * k // 5 - 1]:.3g}", order[b * k // 5:(b + 1) * k // 5])
                      for b in range(5)]
        rates = [float(bad[g].mean()) if len(g) else 0.0 for _, g in groups]
        ax.bar(range(len(groups)), rates, color="tab:red")
        for i, (_, g) in enumerate(groups):
            ax.text(i, rates[i], str(len(g)), ha="center", va="bottom", fontsize=6)
        ax.set_xticks(range(len(groups)), [name for name, _ in groups], fontsize=5)
        ax.set_title(c, fontsize=7)
    for row in axs:
        row[0].set_ylabel("failure rate")
    fig.suptitle(title, fontsize=8)
    fig.tight_layout()
    save(fig, path)


def best_rule(rows, cols, col, good):
    """The rule of one or two conditions (`feature <= t` or `feature >= t`, over the
    [`features`] of the columns `cols`, at up to 20 thresholds each: its values, or quantiles) that best picks out the failed runs:
    the highest F1 score of the runs it covers (the harmonic mean of the share of the
    failures it covers and the share of failures among the runs it covers; a second
    condition only when it scores higher). Returns (text, failures covered, failures, runs
    covered), or None without failures."""
    import numpy as np

    bad = np.array([not good(r) for r in rows])
    if not bad.any():
        return None
    masks = []
    names, xs = features(rows, cols, col)
    for c, x in zip(names, xs.T):
        vals = np.unique(x)
        if len(vals) > 21:
            vals = np.unique(np.quantile(x, np.linspace(0, 1, 21)))
        for t in vals[1:]:
            masks.append((f"{c} >= {t:.4g}", c, x >= t))
        for t in vals[:-1]:
            masks.append((f"{c} <= {t:.4g}", c, x <= t))

    n_bad = int(bad.sum())

    def score(m):
        f, n = int(np.sum(m & bad)), int(np.sum(m))
        return (2.0 * f / (n + n_bad) if n else 0.0), f, n

    ranked = sorted(((score(m), text, c, m) for text, c, m in masks), key=lambda x: -x[0][0])
    best = (ranked[0][0], ranked[0][1])
    for s1, t1, c1, m1 in ranked[:6]:
        for t2, c2, m2 in masks:
            if c2 == c1:
                continue
            s = score(m1 & m2)
            if s[0] > best[0][0]:
                best = (s, f"{t1} and {t2}")
    (_, f, n), text = best
    return text, f, n_bad, n


def features(rows, cols, col):
    """The columns the failure analysis looks at: each varied parameter and, when the initial
    roll or pitch is drawn, the initial tilt they make (deg, the angle between the body and
    the world z axes: a failure that depends on |roll| or |pitch| is one condition on it).
    Returns (names, an array of runs x features)."""
    import numpy as np

    names = list(cols)
    x = [[float(r[col[c]]) for c in cols] for r in rows]
    eul = [c for c in ("initial_euler_deg[1]", "initial_euler_deg[2]") if c in col]
    if any(c in cols for c in eul):
        names.append("initial_tilt_deg")
        for xr, r in zip(x, rows):
            a = [math.radians(float(r[col[c]])) for c in eul]
            xr.append(math.degrees(math.acos(max(-1.0, min(1.0, math.prod(math.cos(v) for v in a))))))
    return names, np.array(x, dtype=float).reshape(len(rows), len(names))


def information_share(v, bad):
    """The mutual information of feature values `v` with failure (`bad`), as a share of the
    failure's entropy: the plug-in estimate over the feature's values (at most 10) or its 10
    bins of equal counts, less the Miller-Madow bias (bins - 1) / (2 n) a feature without
    effect shows, and not below 0."""
    import numpy as np

    u = np.unique(v)
    if len(u) <= 10:
        codes = np.unique(v, return_inverse=True)[1]
    else:
        codes = np.searchsorted(np.quantile(v, np.linspace(0, 1, 11)[1:-1]), v, side="right")

    def h(p):
        return 0.0 if p <= 0.0 or p >= 1.0 else -(p * math.log(p) + (1 - p) * math.log(1 - p))

    used = np.unique(codes)
    given = sum(np.mean(codes == c) * h(np.mean(bad[codes == c])) for c in used)
    total = h(np.mean(bad))
    return max(0.0, (total - given - (len(used) - 1) / (2 * len(v))) / total) if total else 0.0


def rank_failures(rows, cols, col, good, depth=3):
    """Which parameters explain the failures, and how.

    - The ranking: each feature's mutual information with failure, as a share of the
      failure's entropy (1: the feature alone tells which runs fail; [`information_share`]),
      with the importance a decision tree gives it.
    - The rules: a decision tree of depth `depth` (leaves of at least 1 % of the runs, the
      classes weighted by their counts) fitted on failure; every leaf where most runs fail
      is a rule, its path's conditions merged per feature, with the failures it holds.

    Returns (ranking [(feature, share, importance)] best first, rules [(text, failures,
    runs)] most failures first, failures), or None without failures or successes."""
    import numpy as np
    from sklearn.tree import DecisionTreeClassifier

    bad = np.array([not good(r) for r in rows])
    if bad.all() or not bad.any():
        return None
    names, x = features(rows, cols, col)
    shares = [information_share(x[:, j], bad) for j in range(len(names))]
    tree = DecisionTreeClassifier(max_depth=depth, min_samples_leaf=max(2, len(rows) // 100),
                                  class_weight="balanced", random_state=0).fit(x, bad)
    ranking = sorted(zip(names, shares, tree.feature_importances_), key=lambda t: (-t[1], -t[2]))
    t = tree.tree_
    leaf = tree.apply(x)
    rules = []

    def walk(node, bounds):
        if t.children_left[node] == -1:
            inside = leaf == node
            f, n = int(np.sum(bad & inside)), int(np.sum(inside))
            if 2 * f > n:
                rules.append((" and ".join(cond(names[j], lo, hi) for j, (lo, hi) in sorted(bounds.items())), f, n))
            return
        j, thr = t.feature[node], t.threshold[node]
        lo, hi = bounds.get(j, (-math.inf, math.inf))
        walk(t.children_left[node], {**bounds, j: (lo, min(hi, thr))})
        walk(t.children_right[node], {**bounds, j: (max(lo, thr), hi)})

    def cond(name, lo, hi):
        if lo == -math.inf:
            return f"{name} <= {hi:.4g}"
        if hi == math.inf:
            return f"{name} > {lo:.4g}"
        return f"{lo:.4g} < {name} <= {hi:.4g}"

    walk(0, {})
    rules.sort(key=lambda r: (-r[1], r[2]))
    return ranking, rules, int(bad.sum())


def report(d, summary, spec_text, rule, plots, ranked=None):
    """OUT/report/index.html: one page with everything a reader of the campaign needs
    (`ranked`: what `rank_failures` returned)."""
    import html

    session = {}
    path = os.path.join(d, "session.json")
    if os.path.exists(path):
        with open(path) as f:
            session = json.load(f)
    e = html.escape
    rows = "".join(f"<tr><th>{e(str(k))}</th><td>{e(str(v))}</td></tr>" for k, v in [
        ("scenario", summary["scenario"]), ("runs", f"{summary['completed_runs']} of {summary['planned_runs']}"),
        ("successes", f"{summary['successes']} ({summary['success_rate']:.1%})"),
        ("failures", ", ".join(f"{k.replace('_', ' ')} {v}" for k, v in summary.get("failures", {}).items()
                              if isinstance(v, int))),
        ("failure rule", rule or "no failures"),
        ("engine", session.get("engine", "?")), ("host", session.get("host", "?")),
        ("workers or threads", session.get("workers", session.get("threads", "?"))),
        ("last session", f"{session['runs_now']} runs in {session['seconds']:.1f} s" if session else "?"),
    ])
    units = summary.get("units", {})
    stats = "".join(
        f"<tr><td>{e(m)}</td><td>{e(units.get(m, {}).get('unit', ''))}</td>"
        + "".join(f"<td>{v[k]:.4g}</td>" if v else "<td></td>" for k in ("min", "median", "p95", "max"))
        + f"<td>{e(units.get(m, {}).get('meaning', ''))}</td></tr>"
        for m, v in summary["metrics"].items())
    why = ""
    if ranked:
        ranking, tree_rules, failed = ranked
        why = ("<h2>What explains the failures</h2><p>Each parameter's mutual information with failure, as a "
               "share of the failure's entropy (1: it alone tells which runs fail), and its importance in a "
               "decision tree of depth 3 fitted on failure; then the tree's leaves where most runs fail.</p>"
               "<table><tr><th>parameter</th><th>information share</th><th>tree importance</th></tr>"
               + "".join(f"<tr><td>{e(n)}</td><td>{a:.3f}</td><td>{b:.3f}</td></tr>" for n, a, b in ranking)
               + "</table><ul>"
               + "".join(f"<li>{e(t)}: {fr} of {failed} failures ({n} runs)</li>" for t, fr, n in tree_rules)
               + "</ul>")
    imgs = "".join(f'<figure><img src="../plots/{e(p)}" width="520"><figcaption>{e(p)}</figcaption></figure>'
                   for p in plots)
    page = f"""<!doctype html><html><head><meta charset="utf-8"><title>{e(summary['scenario'])} campaign</title>
<style>body{{font-family:sans-serif;margin:2em}} td,th{{padding:2px 8px;text-align:left}}
figure{{display:inline-block;margin:4px}} pre{{background:#f4f4f4;padding:8px}}</style></head><body>
<h1>Campaign: {e(summary['scenario'])}</h1><table>{rows}</table>
<h2>Metrics of the successful runs</h2><table><tr><th>metric</th><th>unit</th><th>min</th><th>median</th>
<th>p95</th><th>max</th><th>meaning</th></tr>{stats}</table>{why}
<h2>Plots</h2>{imgs}<h2>Spec</h2><pre>{e(spec_text)}</pre></body></html>"""
    out = os.path.join(d, "report")
    os.makedirs(out, exist_ok=True)
    tmp = os.path.join(out, f"index.html.tmp{os.getpid()}")
    with open(tmp, "w") as f:
        f.write(page)
    os.replace(tmp, os.path.join(out, "index.html"))
    return os.path.join(out, "index.html")


def label(summary, m):
    """An axis label: the metric's meaning and unit from summary.json."""
    u = summary.get("units", {}).get(m)
    if not u:
        return m
    return f"{m}: {u['meaning']}" + (f" ({u['unit']})" if u["unit"] else "")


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
    bad = [r for r in rows if not good(r)]
    metrics = [m for m in summary["metrics"]]
    for m in metrics:
        def finite(sel):
            return [x for x in (float(r[col[m]]) for r in sel) if math.isfinite(x)]

        v, w = finite(ok), finite(bad)
        fig, ax = plt.subplots(figsize=(5.5, 3.6))
        both = v + w
        pos = [x for x in both if x > 0]
        log = bool(pos) and len(pos) == len(both) and max(pos) / min(pos) > 1e3
        if log:
            lo, hi = math.log10(min(pos)), math.log10(max(pos))
            bins = [10 ** (lo + (hi - lo) * k / 40) for k in range(41)]
            ax.set_xscale("log")
        else:
            bins = 40
        if both:
            ax.hist([v, w], bins=bins, stacked=True, color=["tab:blue", "tab:red"],
                    label=[f"successful ({len(v)})", f"failed ({len(w)})"])
            ax.legend(fontsize=7)
        ax.set_xlabel(label(summary, m), fontsize=8)
        ax.set_ylabel("runs")
        ax.set_title(f"{m}: {len(rows)} runs" + (", log axis" if log else ""), fontsize=9)
        fig.tight_layout()
        save(fig, os.path.join(out, f"hist_{m}.png"))
    axes, how, rule_text = None, "", ""
    if args.map:
        axes = args.map.split(",")
    elif spec.get("plot", {}).get("success_map"):
        axes = spec["plot"]["success_map"]
    elif len(summary["varied"]) >= 2:
        varied = [c for c in summary["varied"] if c in col]
        score = {c: separation(rows, col[c], good) for c in varied}
        axes = sorted(varied, key=lambda c: -score[c])[:2]
        how = " (the two that separate the failures best)" if bad else ""
    ranked = None
    if summary["varied"] and bad:
        import numpy as np

        f = summary.get("failures", {})
        why = ", ".join(f"{k.replace('_', ' ')} {v}" for k, v in f.items() if isinstance(v, int) and v)
        varied = [c for c in summary["varied"] if c in col]
        text, covered, failed, runs = best_rule(rows, varied, col, good)
        rule = f"{text}: {covered} of {failed} failures ({runs} runs)"
        rule_text = rule
        print(f"failure rule: {rule}")
        ranked = rank_failures(rows, varied, col, good)
        names, x = features(rows, varied, col)
        if ranked:
            ranking, tree_rules, _ = ranked
            print("what explains the failures (mutual information as a share of the failure's entropy; "
                  "decision-tree importance):")
            for name, share, imp in ranking:
                print(f"  {name:<24} {share:6.3f} {imp:6.3f}")
            for t, fr, n in tree_rules:
                print(f"  tree rule: {t}: {fr} of {failed} failures ({n} runs)")
            # the panels in the ranking's order
            where = {n: j for j, n in enumerate(names)}
            names = [n for n, _, _ in ranking]
            x = x[:, [where[n] for n in names]]
        failure_rates(names, x, np.array([not good(r) for r in rows]),
                      f"{summary['scenario']}: {len(bad)} of {len(rows)} runs failed ({why}); rule: {rule}",
                      os.path.join(out, "failure_rates.png"))
    if axes:
        for a in axes:
            if a not in col:
                raise SystemExit(f"--map: `{a}` is not a column of results.csv")
        fig, ax = plt.subplots(figsize=(5.5, 4.5))
        for sel, colour, marker, size, name, z in [(ok, "tab:green", "o", 6, "success", 1),
                                                   (bad, "tab:red", "x", 28, "failed", 3)]:
            ax.scatter([float(r[col[axes[0]]]) for r in sel], [float(r[col[axes[1]]]) for r in sel], s=size,
                       c=colour, marker=marker, label=f"{name} ({len(sel)})", zorder=z)
        ax.set_xlabel(axes[0])
        ax.set_ylabel(axes[1])
        ax.legend(fontsize=8)
        ax.set_title(f"{summary['scenario']}: success over {axes[0]} x {axes[1]}{how}", fontsize=8)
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
        fig, ax = plt.subplots(figsize=(10, 5))
        ax.scatter([p[0] for p in pts], [p[1] for p in pts], s=14, c="tab:gray", label="grid point (median)")
        fr = sorted(front, key=lambda i: pts[i][0])
        ax.plot([pts[i][0] for i in fr], [pts[i][1] for i in fr], "o-", c="tab:red", label="Pareto front")
        # the front's points numbered, their gains listed beside the plot (labels at the
        # points overlapped)
        for n, i in enumerate(fr, 1):
            ax.annotate(str(n), pts[i], fontsize=7, xytext=(3, 3), textcoords="offset points")
        ax.text(1.02, 1.0, "\n".join(f"{n}: {labels[i]}" for n, i in enumerate(fr, 1)), transform=ax.transAxes,
                fontsize=6, va="top", family="monospace")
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
    with open(os.path.join(args.dir, "spec.toml")) as f:
        spec_text = f.read()
    page = report(args.dir, summary, spec_text, rule_text, sorted(os.listdir(out)), ranked)
    print(f"plots in {out}, report {page}", file=sys.stderr)


if __name__ == "__main__":
    main()
