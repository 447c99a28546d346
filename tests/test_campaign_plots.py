"""The campaign summary and plots: summary.json says why runs failed and in which units the
metrics are; scripts/plot_campaign.py draws failed runs as well as successful ones and picks
the success map's axes that separate the failures."""
import importlib.util
import json
import os
import subprocess

from bicopter_tools import ROOT

BIN = os.path.join(ROOT, "target", "release", "bicopter-sim")


def plot_module():
    spec = importlib.util.spec_from_file_location("plot_campaign", os.path.join(ROOT, "scripts", "plot_campaign.py"))
    m = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(m)
    return m


def test_summary_breaks_failures_down_and_plots_show_them(tmp_path):
    out = tmp_path / "small"
    subprocess.run([BIN, "campaign", os.path.join(ROOT, "campaigns", "small.toml"), "--out", str(out), "-q"],
                   check=True, capture_output=True)
    s = json.loads((out / "summary.json").read_text())
    f = s["failures"]
    failed = s["completed_runs"] - s["successes"]
    assert failed > 0
    assert f["error"] + f["faults_or_motors_stopped"] + f["not_converged"] == failed
    assert s["units"]["max_tilt"]["unit"] == "rad" and "rotor tilt" in s["units"]["max_tilt"]["meaning"]
    assert s["units"]["energy"]["unit"] == "J"
    m = plot_module()
    m.main([str(out)])
    for name in ["hist_final_att_err.png", "success_map.png", "failure_rates.png", "pareto.png"]:
        assert (out / "plots" / name).stat().st_size > 0, name
    # the report: the plots, the rule, the engine and host of the session, the spec
    page = (out / "report" / "index.html").read_text()
    session = json.loads((out / "session.json").read_text())
    assert session["engine"] == "native" and session["runs_now"] == s["completed_runs"]
    assert session["threads"] == session["cores"] == os.cpu_count()  # --threads 0: every core
    one = tmp_path / "one"
    subprocess.run([BIN, "campaign", os.path.join(ROOT, "campaigns", "small.toml"), "--out", str(one), "-q",
                    "--threads", "1", "--max-runs", "4"], check=True, capture_output=True)
    assert json.loads((one / "session.json").read_text())["threads"] == 1
    for want in ["../plots/failure_rates.png", "servo_rate_deg &gt;= 355", "native", session["host"],
                 "scenario = &quot;stabilise-geometric&quot;", "rotor energy"]:
        assert want in page, want
    # the failures of small.toml all have k_R = 9 and the slow servos: those columns separate
    # them, a column drawn independently of the failures does not
    h, rows = m.load(str(out))
    col = {n: i for i, n in enumerate(h)}

    def good(r):
        return r[col["success"]] == "true"

    score = {c: m.separation(rows, col[c], good) for c in s["varied"]}
    print({c: round(v, 3) for c, v in score.items()})
    assert score["k_R[1]"] > 2 * score["m"] and score["servo_rate_deg"] > 2 * score["m"]
    bad = [r for r in rows if not good(r)]
    assert all(float(r[col["k_R[1]"]]) == 9.0 and float(r[col["servo_rate_deg"]]) > 0 for r in bad)
    # the rule printed first names a real driver and covers every failure
    text, covered, failed, runs = m.best_rule(rows, s["varied"], col, good)
    print(f"rule: {text}: {covered} of {failed} failures ({runs} runs)")
    assert covered == failed == len(bad) and runs < 0.2 * len(rows)
    assert "servo_rate_deg" in text or "k_R" in text


def test_separation_is_zero_without_failures_and_one_half_for_a_perfect_split():
    m = plot_module()
    rows = [[str(float(i))] for i in range(10)]
    assert m.separation(rows, 0, lambda r: True) == 0.0
    # the upper half fails: mean ranks 7 and 2, a difference of half the runs
    assert abs(m.separation(rows, 0, lambda r: float(r[0]) < 5) - 0.5) < 1e-12


def test_the_report_names_the_failure_drivers_of_the_robustness_campaign(tmp_path):
    """robustness.toml (docs/campaign-findings.md): the servo slew limit erodes the envelope,
    the more the larger the initial tilt; l_p above the model's matters only below 45 deg at
    180 deg/s. The analysis ranks the slew limit and the initial tilt first, its first tree
    rule is those two, and the report shows the ranking."""
    out = tmp_path / "rob"
    subprocess.run([BIN, "campaign", os.path.join(ROOT, "campaigns", "robustness.toml"), "--out", str(out), "-q"],
                   check=True, capture_output=True)
    m = plot_module()
    h, rows = m.load(str(out))
    col = {n: i for i, n in enumerate(h)}
    s = json.loads((out / "summary.json").read_text())

    def good(r):
        return r[col["success"]] == "true"

    ranking, rules, failed = m.rank_failures(rows, s["varied"], col, good)
    print(ranking, rules)
    assert {n for n, _, _ in ranking[:2]} == {"servo_rate_deg", "initial_tilt_deg"}
    share = {n: a for n, a, _ in ranking}
    # the secondary driver is seen, below the first two
    assert 0.0 < share["l_p"] < 0.2 * share["servo_rate_deg"]
    text, f, n = rules[0]
    assert "servo_rate_deg" in text and "initial_tilt_deg" in text and 2 * f > n and f > 0.4 * failed
    m.main([str(out)])
    page = (out / "report" / "index.html").read_text()
    assert "What explains the failures" in page and "<td>initial_tilt_deg</td>" in page


def test_information_share_and_tree_rules_on_a_known_failure_law():
    """Failure iff a > 0.6 and b = 1: a and b carry the information, c none; the tree's rule
    is those two conditions and holds every failure."""
    import random

    m = plot_module()
    rnd = random.Random(3)
    rows = [[str(rnd.random()), str(float(rnd.randrange(3))), str(rnd.random())] for _ in range(2000)]
    col = {"a": 0, "b": 1, "c": 2}

    def good(r):
        return not (float(r[0]) > 0.6 and float(r[1]) == 1.0)

    ranking, rules, failed = m.rank_failures(rows, ["a", "b", "c"], col, good)
    share = {n: a for n, a, _ in ranking}
    assert share["c"] < 0.01 < share["a"] and share["b"] > 0.1
    text, f, n = rules[0]
    print(ranking, rules)
    assert f == failed == n and "a > 0.6" in text and "0.5 < b <= 1.5" in text
