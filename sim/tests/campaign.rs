//! Campaigns: spec validation (errors name the key, before anything runs), sampling, the
//! native loop against `sim::run`, and resume (an interrupted campaign completed by a rerun
//! gives the rows of one uninterrupted run).

use controller::params::Params;
use sim::campaign::{Spec, COLUMNS};
use std::path::Path;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_bicopter-sim");

fn err(text: &str) -> String {
    format!(
        "{:#}",
        Spec::from_toml_str(text).expect_err("the spec must be refused")
    )
}

const HEAD: &str = "scenario = \"stabilise-geometric\"\nruns = 4\nseed = 1\nduration = 1.0\n";

#[test]
fn bad_specs_are_refused_naming_the_key() {
    let cases: &[(&str, &str)] = &[
        ("[params.m]\ndist = \"gamma\"\nk = 2.0\n", "[params.m]"),
        ("[params.m]\ndist = \"gamma\"\nk = 2.0\n", "gamma"),
        (
            "[params.m]\ndist = \"normal\"\nmean = 4.7\nstd = -1.0\n",
            "[params.m] std = -1: must be finite and >= 0",
        ),
        ("[grid]\nk_R = []\n", "[grid] k_R: 0 values"),
        (
            "[params.mass]\ndist = \"fixed\"\nvalue = 1.0\n",
            "[params.mass]",
        ),
        (
            "[params.m]\ndist = \"uniform\"\nlo = 5.0\nhi = 4.0\n",
            "lo <= hi",
        ),
        (
            "[params.m]\ndist = \"uniform\"\nlo = 4.0\nhi = inf\n",
            "[params.m] hi = inf",
        ),
        (
            "[params.l_p]\ndist = \"list\"\nvalues = []\n",
            "[params.l_p] values",
        ),
        (
            "[params.c_t]\ndist = \"log-uniform\"\nlo = 0.0\nhi = 1e-6\n",
            "[params.c_t] lo = 0",
        ),
        (
            "[params.m]\ndist = \"fixed\"\nvalue = 4.7\nextra = 1\n",
            "extra",
        ),
        ("[grid]\nk_x = [1.0]\n", "[grid] k_x"),
        ("[grid]\nk_R = [1.0, [1.0, 2.0]]\n", "[grid] k_R"),
        ("[grid]\nk_z = [-1.0]\n", "[grid] k_z = -1"),
        (
            "[grid]\nk_R = [1.0]\n[params.\"k_R[2]\"]\ndist = \"fixed\"\nvalue = 1.0\n",
            "both set k_R[2]",
        ),
        ("bogus = 3\n", "bogus"),
        (
            "metrics = [\"settle_time\", \"speed\"]\n",
            "unknown metric `speed`",
        ),
        (
            "[params.\"initial_euler_deg[2]\"]\ndist = \"fixed\"\nvalue = 95.0\n",
            "initial_euler_deg[2]",
        ),
    ];
    for (tail, want) in cases {
        let e = err(&format!("{HEAD}{tail}"));
        assert!(
            e.contains(want),
            "spec tail {tail:?}: error `{e}` lacks `{want}`"
        );
    }
    for (head, want) in [
        ("scenario = \"nope\"\nruns = 1\nseed = 1\n", "unknown scenario"),
        ("scenario = \"track\"\nruns = 0\nseed = 1\n", "runs = 0"),
        ("scenario = \"track\"\nruns = 2000000\nseed = 1\n", "runs = 2000000"),
        ("scenario = \"track\"\nruns = 1\nseed = -3\n", "seed = -3"),
        ("scenario = \"track\"\nruns = 1\nseed = 1\nduration = -2.0\n", "duration = -2"),
        (
            "scenario = \"track\"\nruns = 1001\nseed = 1\n[grid]\nk_R = [1,2,3,4,5,6,7,8,9,10]\nk_Omega = [1,2,3,4,5,6,7,8,9,10]\nk_z = [1,2,3,4,5,6,7,8,9,10]\n",
            "more than the 1000000",
        ),
    ] {
        let e = err(head);
        assert!(e.contains(want), "{head:?}: `{e}` lacks `{want}`");
    }
}

#[test]
fn the_binary_refuses_a_bad_spec_before_any_run() {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("bad.toml");
    std::fs::write(
        &spec,
        format!("{HEAD}[params.m]\ndist = \"normal\"\nmean = 4.7\nstd = -1\n"),
    )
    .unwrap();
    let out = dir.path().join("out");
    let r = Command::new(BIN)
        .args(["campaign", spec.to_str().unwrap(), "--out"])
        .arg(&out)
        .arg("-q")
        .output()
        .unwrap();
    assert!(!r.status.success());
    let msg = String::from_utf8_lossy(&r.stderr);
    assert!(msg.contains("[params.m] std = -1"), "{msg}");
    assert!(!out.exists(), "nothing may be written for a bad spec");
}

#[test]
fn sampling_is_deterministic_in_range_and_common_across_grid_points() {
    let spec = Spec::from_toml_str(
        &(HEAD.replace("runs = 4", "runs = 2000")
            + "[grid]\nk_R = [3.0, [6.0, 7.0, 6.0]]\n\
               [params.m]\ndist = \"normal\"\nmean = 4.7\nstd = 0.5\n\
               [params.l_p]\ndist = \"uniform\"\nlo = 0.1\nhi = 0.2\n\
               [params.motor_tau]\ndist = \"list\"\nvalues = [0.0, 0.02, 0.05]\n\
               [params.J_scale]\ndist = \"log-uniform\"\nlo = 0.5\nhi = 2.0\n"),
    )
    .unwrap();
    assert_eq!(spec.total_runs(), 4000);
    let base = spec.base(&Params::PAPER).unwrap();
    let col = |n: &str| COLUMNS.iter().position(|c| *c == n).unwrap();
    let (mut s, mut s2) = (0.0, 0.0);
    let mut taus = [0usize; 3];
    for d in 0..2000 {
        let a = spec.resolve(&base, d);
        let b = spec.resolve(&base, 2000 + d);
        assert_eq!(a, spec.resolve(&base, d), "same id, same draw");
        assert_eq!(a.grid_point, 0);
        assert_eq!(b.grid_point, 1);
        // the same vehicle at both grid points, only the gains differ
        assert_eq!(a.values[col("m")], b.values[col("m")]);
        assert_eq!(a.values[col("k_R[1]")], 3.0);
        assert_eq!(b.values[col("k_R[2]")], 7.0);
        let m = a.values[col("m")];
        s += m;
        s2 += m * m;
        let lp = a.values[col("l_p")];
        assert!((0.1..0.2).contains(&lp), "{lp}");
        let tau = a.values[col("motor_tau")];
        taus[[0.0, 0.02, 0.05].iter().position(|x| *x == tau).unwrap()] += 1;
        let k = a.values[col("J[1]")] / Params::PAPER.inertia[0];
        assert!((0.5..2.0).contains(&k), "{k}");
        assert!((a.values[col("J[2]")] / Params::PAPER.inertia[1] - k).abs() < 1e-12);
    }
    let mean = s / 2000.0;
    let std = (s2 / 2000.0 - mean * mean).sqrt();
    assert!(
        (mean - 4.7).abs() < 0.05 && (std - 0.5).abs() < 0.05,
        "{mean} {std}"
    );
    assert!(taus.iter().all(|n| *n > 550), "{taus:?}");
}

#[test]
fn a_nominal_run_equals_the_simulator_and_model_error_changes_it() {
    let spec =
        Spec::from_toml_str("scenario = \"stabilise-geometric\"\nruns = 1\nseed = 1\n").unwrap();
    let base = spec.base(&Params::PAPER).unwrap();
    let o = base.run(&spec.resolve(&base, 0));
    assert!(o.success && o.error.is_empty(), "{o:?}");
    let scenario = sim::Scenario::preset("stabilise-geometric").unwrap();
    let mut power = Vec::new();
    let s = sim::run(&Params::PAPER, &scenario, |x| {
        power.push(x.control.power_l.power + x.control.power_r.power)
    })
    .unwrap();
    let m = o.metrics;
    assert!((m.final_att_err - s.final_attitude_error).abs() < 1e-15);
    assert_eq!(Some(m.settle_time), s.settle_time_1mrad);
    assert_eq!(m.max_thrust, s.max_thrust);
    assert_eq!(m.max_tilt, s.max_abs_tilt);
    assert_eq!(
        m.saturated_fraction,
        s.saturated_samples as f64 / s.samples as f64
    );
    let e: f64 = power[..power.len() - 1].iter().map(|p| p * 0.02).sum();
    assert!((m.energy - e).abs() < 1e-9 * e, "{} {e}", m.energy);
    // a heavier plant than the controller's model: a different run; matched: the nominal one
    let heavy = |model: &str| {
        let spec = Spec::from_toml_str(&format!(
            "scenario = \"hover-drift\"\nruns = 1\nseed = 1\ncontroller_model = \"{model}\"\n\
             [params.m]\ndist = \"fixed\"\nvalue = 5.5\n"
        ))
        .unwrap();
        let base = spec.base(&Params::PAPER).unwrap();
        base.run(&spec.resolve(&base, 0)).metrics
    };
    let (nominal, matched) = (heavy("nominal"), heavy("matched"));
    // eq. (33) with m = 4.7 holds a 5.5 kg vehicle below z_d
    assert!(nominal.final_alt_err > 0.1, "{nominal:?}");
    assert!(matched.final_alt_err < 0.01, "{matched:?}");
}

#[test]
fn an_out_of_range_draw_fails_its_run_only() {
    let spec = Spec::from_toml_str(&format!(
        "{HEAD}[params.m]\ndist = \"normal\"\nmean = 0.3\nstd = 1.0\n"
    ))
    .unwrap();
    let base = spec.base(&Params::PAPER).unwrap();
    let outcomes: Vec<_> = (0..4).map(|i| base.run(&spec.resolve(&base, i))).collect();
    let bad: Vec<_> = outcomes.iter().filter(|o| !o.error.is_empty()).collect();
    assert!(
        !bad.is_empty(),
        "a draw below 0.1 kg expected among {outcomes:?}"
    );
    for o in bad {
        assert!(!o.success && o.error.contains("sampled m = "), "{o:?}");
        assert!(o.metrics.energy.is_nan());
    }
}

fn run_bin(spec: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    let r = Command::new(BIN)
        .args(["campaign", spec.to_str().unwrap(), "-q", "--out"])
        .arg(out)
        .args(extra)
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    r
}

fn sorted_rows(path: &Path) -> (String, Vec<String>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines().map(String::from);
    let header = lines.next().unwrap();
    let mut rows: Vec<String> = lines.collect();
    rows.sort_by_key(|l| l.split(',').next().unwrap().parse::<u64>().unwrap());
    (header, rows)
}

#[test]
fn an_interrupted_campaign_resumed_equals_an_uninterrupted_one() {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("s.toml");
    std::fs::write(
        &spec,
        "scenario = \"stabilise-geometric\"\nruns = 30\nseed = 5\nduration = 2.0\n\
         [grid]\nk_Omega = [1.5, 2.5]\n\
         [params.m]\ndist = \"normal\"\nmean = 4.7\nstd = 0.4\n\
         [params.\"initial_euler_deg[1]\"]\ndist = \"uniform\"\nlo = -60.0\nhi = 60.0\n",
    )
    .unwrap();
    let whole = dir.path().join("whole");
    run_bin(&spec, &whole, &["--threads", "1"]);
    let parts = dir.path().join("parts");
    run_bin(&spec, &parts, &["--threads", "2", "--max-runs", "23"]);
    let (_, first) = sorted_rows(&parts.join("results.csv"));
    assert_eq!(first.len(), 23);
    // a process killed while writing a row leaves it cut short: the rerun drops it
    let results = parts.join("results.csv");
    let mut text = std::fs::read_to_string(&results).unwrap();
    text.push_str("59,1,29,4.7,0.3");
    std::fs::write(&results, text).unwrap();
    let r = run_bin(&spec, &parts, &["--threads", "2"]);
    assert!(
        String::from_utf8_lossy(&r.stderr).contains("23 resumed, 37 now"),
        "{}",
        String::from_utf8_lossy(&r.stderr)
    );
    let a = sorted_rows(&whole.join("results.csv"));
    let b = sorted_rows(&parts.join("results.csv"));
    assert_eq!(a.1.len(), 60);
    assert_eq!(a, b, "resumed rows differ from the uninterrupted run");
    // a third run has nothing left to do and changes nothing
    run_bin(&spec, &parts, &[]);
    assert_eq!(sorted_rows(&parts.join("results.csv")), a);
    // a last row that lacks only its newline (killed between its last digit and the
    // newline) is dropped and run again, not glued to the next row written
    let torn = dir.path().join("torn");
    run_bin(&spec, &torn, &["--threads", "1", "--max-runs", "23"]);
    let path = torn.join("results.csv");
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::write(&path, text.strip_suffix('\n').unwrap()).unwrap();
    let r = run_bin(&spec, &torn, &["--threads", "2"]);
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(stderr.contains("22 resumed, 38 now"), "{stderr}");
    assert!(stderr.contains("without its newline"), "{stderr}");
    assert_eq!(
        sorted_rows(&path),
        a,
        "a torn resume differs from the uninterrupted run"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(parts.join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["completed_runs"], 60);
    assert_eq!(summary["grid"].as_array().unwrap().len(), 2);
    // another spec in the same directory is refused
    std::fs::write(
        &spec,
        "scenario = \"stabilise-geometric\"\nruns = 31\nseed = 5\n",
    )
    .unwrap();
    let r = Command::new(BIN)
        .args(["campaign", spec.to_str().unwrap(), "-q", "--out"])
        .arg(&parts)
        .output()
        .unwrap();
    assert!(!r.status.success());
    assert!(String::from_utf8_lossy(&r.stderr).contains("another spec"));
}

#[test]
fn h_max_is_checked_and_reaches_the_plant() {
    assert!(err(&format!("{HEAD}h_max = 0.5\n")).contains("h_max = 0.5"));
    let spec = Spec::from_toml_str(&format!("{HEAD}h_max = 0.005\n")).unwrap();
    let base = spec.base(&Params::PAPER).unwrap();
    assert_eq!(base.scenario.h_max, 0.005);
    let coarse = base.run(&spec.resolve(&base, 0)).metrics;
    let spec = Spec::from_toml_str(HEAD).unwrap();
    let base = spec.base(&Params::PAPER).unwrap();
    let fine = base.run(&spec.resolve(&base, 0)).metrics;
    assert_ne!(coarse.energy, fine.energy);
    assert!((coarse.energy - fine.energy).abs() < 1e-6 * fine.energy);
}

#[test]
fn realistic_campaigns_draw_a_unit_per_run_and_check_their_spec() {
    let head = "scenario = \"hover-drift\"\nruns = 4\nseed = 3\nduration = 6.0\n\
                profile = \"realistic\"\ncontroller_model = \"matched\"\nsuccess_threshold = 0.05\n";
    assert!(err(&head.replace("controller_model = \"matched\"\n", "")).contains("matched"));
    assert!(err(&head.replace("hover-drift", "stabilise-geometric")).contains("on the ground"));
    assert!(err(&format!(
        "{head}[params.motor_tau]\ndist = \"fixed\"\nvalue = 0.02\n"
    ))
    .contains("[params.motor_tau]"));
    assert!(err(&head.replace("\"realistic\"", "\"noisy\"")).contains("profile = \"noisy\""));
    let spec = Spec::from_toml_str(head).unwrap();
    let base = spec.base(&Params::PAPER).unwrap();
    let runs: Vec<_> = (0..4).map(|i| base.run(&spec.resolve(&base, i))).collect();
    for o in &runs {
        assert!(o.success, "{o:?}");
        // the estimator's noise keeps some attitude error; the altitude is held
        assert!(
            o.metrics.rms_att_err > 1e-4 && o.metrics.final_alt_err < 0.05,
            "{o:?}"
        );
    }
    // same vehicle parameters (nothing drawn), different units: different runs
    assert_ne!(runs[0].metrics.energy, runs[1].metrics.energy);
    assert_eq!(
        runs[2],
        base.run(&spec.resolve(&base, 2)),
        "a run reproduces"
    );
}

/// Issue 11: the estimator's gains k_p, k_b on a grid, and the unit's sensor noise, bias,
/// latency and drag as distributions, on the realistic vehicle; refused on the paper's.
#[test]
fn realistic_campaigns_sweep_estimator_gains_and_draw_sensor_errors() {
    let head = "scenario = \"hover-drift\"\nruns = 2\nseed = 5\nduration = 6.0\n\
                profile = \"realistic\"\ncontroller_model = \"matched\"\nsuccess_threshold = 0.2\n";
    let text = format!(
        "{head}[grid]\nk_p = [0.2, 2.0]\nk_b = [0.015]\n\
         [params.gyro_sigma]\ndist = \"log-uniform\"\nlo = 0.005\nhi = 0.05\n\
         [params.gyro_turn_on_dps]\ndist = \"uniform\"\nlo = 0\nhi = 30\n\
         [params.drag]\ndist = \"normal\"\nmean = 0.5\nstd = 0.1\n"
    );
    let spec = Spec::from_toml_str(&text).unwrap();
    assert_eq!(spec.total_runs(), 4);
    let base = spec.base(&Params::PAPER).unwrap();
    let col = |name: &str| {
        sim::campaign::COLUMNS
            .iter()
            .position(|c| *c == name)
            .unwrap()
    };
    let plans: Vec<_> = (0..4).map(|i| spec.resolve(&base, i)).collect();
    // grid point 0 has k_p = 0.2, point 1 k_p = 2.0; the draws are shared across points
    assert_eq!(plans[0].values[col("k_p")], 0.2);
    assert_eq!(plans[2].values[col("k_p")], 2.0);
    assert_eq!(
        plans[0].values[col("gyro_sigma")],
        plans[2].values[col("gyro_sigma")]
    );
    assert!((0.005..0.05).contains(&plans[1].values[col("gyro_sigma")]));
    let runs: Vec<_> = plans.iter().map(|p| base.run(p)).collect();
    for o in &runs {
        assert!(o.error.is_empty(), "{o:?}");
    }
    // the same unit and draw with another k_p flies differently
    assert_ne!(runs[0].metrics.rms_att_err, runs[2].metrics.rms_att_err);
    // the paper profile has no estimator to tune: refused, naming the key
    let paper = "scenario = \"hover-drift\"\nruns = 2\nseed = 5\n";
    assert!(err(&format!("{paper}[grid]\nk_p = [0.5]\n")).contains("[grid] k_p"));
    assert!(err(&format!(
        "{paper}[params.acc_sigma]\ndist = \"fixed\"\nvalue = 0.1\n"
    ))
    .contains("[params.acc_sigma]"));
    // ranges are checked before anything runs
    assert!(err(&format!(
        "{head}[params.imu_latency_s]\ndist = \"fixed\"\nvalue = 0.5\n"
    ))
    .contains("imu_latency_s"));
}

/// Every column's range is one the models accept at both ends: a spec that passes the
/// campaign's check cannot then fail in every run (the vehicle, the estimator and the unit's
/// profile validate the same numbers, from the same tables).
#[test]
fn column_ranges_are_the_models_ranges() {
    use controller::field::Field;
    let ranges = sim::campaign::ranges();
    for (i, name) in sim::campaign::COLUMNS.iter().enumerate() {
        assert_eq!(ranges[i].name, *name, "column {i}");
    }
    // an end the model excludes is tried just inside it
    let ends = |f: &Field| {
        let inside = |x: f64, toward: f64| x + (toward - x) * 1e-9;
        [
            if f.lo_open { inside(f.lo, f.hi) } else { f.lo },
            if f.hi_open { inside(f.hi, f.lo) } else { f.hi },
        ]
    };
    let model = |name: &str| -> Option<&'static Field> {
        let tables: [&'static [Field]; 3] = [
            &controller::params::Params::FIELDS,
            &controller::estimation::filter::EstimatorConfig::FIELDS,
            &vehicle::profile::Realistic::FIELDS,
        ];
        let name = if name == "drag" { "drag[1]" } else { name };
        tables.into_iter().flatten().find(|f| f.name == name)
    };
    let mut from_models = 0;
    for f in &ranges {
        let Some(m) = model(f.name) else { continue };
        from_models += 1;
        assert_eq!(
            (f.lo, f.hi, f.lo_open, f.hi_open),
            (m.lo, m.hi, m.lo_open, m.hi_open),
            "{}",
            f.name
        );
    }
    // m, J, l_m, l_p, c_t, c_d, k_R, k_Omega, k_z, k_v, the tilt servos' and motors' lags,
    // and the eight realistic columns
    assert_eq!(from_models, 26);
    for name in sim::campaign::COLUMNS[sim::campaign::REALISTIC_COLUMNS].iter() {
        let f = ranges.iter().find(|r| r.name == *name).unwrap();
        for x in ends(f) {
            let mut r = sim::RealisticSetup::new(1);
            match *name {
                "k_p" => r.estimator.k_p = x,
                "k_b" => r.estimator.k_b = x,
                "gyro_sigma" => r.profile.gyro_sigma = x,
                "gyro_turn_on_dps" => r.profile.gyro_turn_on_dps = x,
                "acc_sigma" => r.profile.acc_sigma = x,
                "acc_offset_mg" => r.profile.acc_offset_mg = x,
                "imu_latency_s" => r.profile.imu_latency_s = x,
                "drag" => r.profile.drag = [x, x, r.profile.drag[2]],
                other => panic!("a realistic column this test does not know: {other}"),
            }
            r.estimator
                .validate()
                .unwrap_or_else(|e| panic!("{name} = {x}: the estimator refuses it: {e}"));
            r.profile
                .validate()
                .unwrap_or_else(|e| panic!("{name} = {x}: the profile refuses it: {e}"));
        }
    }
    // the vehicle's columns at either end of their range are parameters the controller takes
    for (i, name) in sim::campaign::COLUMNS[..16].iter().enumerate() {
        for x in ends(&ranges[i]) {
            let mut v = controller::params::Params::PAPER;
            let k = controller::params::Params::FIELDS
                .iter()
                .position(|f| f.name == *name)
                .unwrap();
            let mut all = v.values();
            all[k] = x;
            v = controller::params::Params::from_values(all);
            // the thrust limits against the weight are rules of their own
            let e = v.validate().err();
            assert!(
                e.is_none() || matches!(e.unwrap().range, controller::field::Range::Rule(_)),
                "{name} = {x}: {e:?}"
            );
        }
    }
}

/// One writer per out directory: while another campaign holds its lock, a second is refused
/// before it writes anything; and rows of another spec (the copy removed or edited to change
/// the spec) are refused by the hash they carry, rather than taken as the new spec's.
#[test]
fn one_campaign_per_out_dir_and_no_rows_without_their_spec() {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("a.toml");
    std::fs::write(
        &spec,
        format!("{HEAD}[params.m]\ndist = \"uniform\"\nlo = 4.0\nhi = 5.0\n"),
    )
    .unwrap();
    let out = dir.path().join("out");
    std::fs::create_dir_all(&out).unwrap();
    let held = sim::campaign::lock_out_dir(&out).unwrap();
    let run = |spec: &Path| {
        Command::new(BIN)
            .args(["campaign", spec.to_str().unwrap(), "-q", "--out"])
            .arg(&out)
            .output()
            .unwrap()
    };
    let r = run(&spec);
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(
        !r.status.success() && stderr.contains("in use by another campaign"),
        "{stderr}"
    );
    assert!(!out.join("results.csv").exists() && !out.join("spec.toml").exists());
    drop(held);
    assert!(run(&spec).status.success());
    let (_, rows) = sorted_rows(&out.join("results.csv"));
    assert_eq!(rows.len(), 4);
    // the spec's copy removed, another spec: its rows are not taken as the new spec's
    std::fs::remove_file(out.join("spec.toml")).unwrap();
    let b = dir.path().join("b.toml");
    std::fs::write(
        &b,
        format!("{HEAD}[params.m]\ndist = \"uniform\"\nlo = 8.0\nhi = 9.0\n"),
    )
    .unwrap();
    let foreign = |r: std::process::Output| {
        let stderr = String::from_utf8_lossy(&r.stderr).to_string();
        assert!(
            !r.status.success() && stderr.contains("written by the spec with sha256"),
            "{stderr}"
        );
    };
    foreign(run(&b));
    assert_eq!(sorted_rows(&out.join("results.csv")).1, rows);
    // nor when the copy is edited into the new spec: the rows carry the spec they came from
    std::fs::copy(&b, out.join("spec.toml")).unwrap();
    foreign(run(&b));
    assert_eq!(sorted_rows(&out.join("results.csv")).1, rows);
    // the copy lost and the same spec again: its rows are its own, the campaign resumes
    std::fs::remove_file(out.join("spec.toml")).unwrap();
    assert!(run(&spec).status.success());
    assert_eq!(sorted_rows(&out.join("results.csv")).1, rows);
    assert_eq!(
        std::fs::read(out.join("spec.toml")).unwrap(),
        std::fs::read(&spec).unwrap()
    );
}
