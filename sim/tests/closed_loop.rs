//! Closed-loop behaviour of the paper's scenarios on the native simulator.

use controller::control::AttitudeLaw;
use controller::params::Params;
use controller::so3::{exp, Vec3};
use sim::{run, Sample, Scenario};
use vehicle::dynamics::RigidBodyState;

fn collect(s: &Scenario) -> (sim::Summary, Vec<Sample>) {
    let mut v = Vec::new();
    let summary = run(&Params::PAPER, s, |x| v.push(*x)).unwrap();
    (summary, v)
}

fn max_err_after(samples: &[Sample], t0: f64) -> f64 {
    samples
        .iter()
        .filter(|s| s.t >= t0)
        .map(|s| s.attitude_error())
        .fold(0.0, f64::max)
}

#[test]
fn both_laws_stabilise_from_pi6_within_10s() {
    for name in ["stabilise-geometric", "stabilise-lmi"] {
        let s = Scenario::preset(name).unwrap();
        let e0 = controller::so3::Euler::from_rotation(&s.initial.r).to_vec();
        let pi6 = std::f64::consts::FRAC_PI_6;
        assert!((e0 - Vec3::new(pi6, -pi6, pi6)).norm() < 1e-12);
        let (summary, samples) = collect(&s);
        let after = max_err_after(&samples, 10.0);
        assert!(
            after < 1e-3,
            "{name}: attitude error {after} rad after 10 s"
        );
        assert!(
            summary.settle_time_1mrad.unwrap() < 10.0,
            "{name}: {summary:?}"
        );
        // the altitude hold keeps z near z_d = 0 throughout
        assert!(summary.final_altitude_error.abs() < 1e-3);
        assert_eq!(summary.fault_samples, 0);
    }
}

#[test]
fn geometric_law_converges_from_170_deg_error_when_torque_drives_the_attitude() {
    // Proposition 2 (almost-global convergence): several axes, 170 deg each, plus spin.
    let axes = [
        Vec3::new(1.0, -0.6, 0.4),
        Vec3::new(0.0, 0.0, 1.0),
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(-0.3, 0.8, -0.5),
        Vec3::new(0.2, 0.9, 0.1),
    ];
    for (i, axis) in axes.iter().enumerate() {
        let mut s = Scenario::preset("almost-global").unwrap();
        s.initial = RigidBodyState {
            r: exp(&(axis.normalize() * 170f64.to_radians())),
            omega: Vec3::new(0.2, -0.1, 0.3) * (i as f64),
            ..Default::default()
        };
        let (_, samples) = collect(&s);
        assert!((samples[0].attitude_error() - 170f64.to_radians()).abs() < 1e-9);
        let end = samples.last().unwrap().attitude_error();
        assert!(end < 1e-6, "axis {axis:?}: final error {end} rad");
        // Lyapunov function (29) decreases: Psi at the end is ~0 from ~4
        assert!(
            samples[0].control.errors.psi > 3.9
                && samples.last().unwrap().control.errors.psi < 1e-10
        );
    }
}

/// Measured on this simulator (50 Hz control, 1 ms RKMK4): inside each sinusoidal segment
/// of eq. (36), from 4 s after its start, the attitude error stays below 3.4e-4 rad (the lag
/// of the 50 Hz sample-and-hold). The bound asserted carries a 1.5x margin.
pub const TRACKING_BOUND: f64 = 5e-4;

#[test]
fn eq36_tracking_steady_state_error_and_altitude() {
    let (summary, samples) = collect(&Scenario::preset("track").unwrap());
    for (start, end) in [(4.0, 16.0), (20.0, 32.0), (36.0, 48.0)] {
        let worst = samples
            .iter()
            .filter(|s| s.t >= start + 4.0 && s.t <= end)
            .map(|s| s.attitude_error())
            .fold(0.0, f64::max);
        assert!(
            worst < TRACKING_BOUND,
            "segment ({start}, {end}]: {worst} rad"
        );
        // and the segment really moves: the reference swings by +/- A = 30 deg
        let swing = samples
            .iter()
            .filter(|s| s.t > start && s.t <= end)
            .map(|s| s.desired.euler.to_vec().amax())
            .fold(0.0, f64::max);
        assert!(swing > 0.5);
    }
    // altitude: from 0 to z_d = 0.6 m
    assert_eq!(samples[0].state.xi.z, 0.0);
    let z_at = |t: f64| {
        samples
            .iter()
            .find(|s| (s.t - t).abs() < 1e-9)
            .unwrap()
            .state
            .xi
            .z
    };
    assert!((z_at(10.0) - 0.6).abs() < 1e-3, "z(10) = {}", z_at(10.0));
    assert!(summary.final_altitude_error.abs() < 1e-6);
    assert_eq!(summary.saturated_samples, 0);
}

#[test]
fn hover_takeoff_settles_altitude_and_drifts_in_xy() {
    let (summary, samples) = collect(&Scenario::preset("hover-drift").unwrap());
    assert!(summary.final_altitude_error.abs() < 1e-3, "{summary:?}");
    // position is not controlled: the initial tilt leaves a horizontal velocity (fig. 12)
    let last = samples.last().unwrap();
    assert!(summary.final_xy_drift > 0.1, "{summary:?}");
    assert!(last.state.v.xy().norm() > 0.01);
    assert!(max_err_after(&samples, 5.0) < 1e-3);
}

#[test]
fn integration_step_is_converged_at_1ms() {
    // Halving h_max changes the 15 s stabilisation run by far less than the control effects.
    let mut a = Scenario::preset("stabilise-lmi").unwrap();
    a.law = AttitudeLaw::Lmi;
    let (_, s1) = collect(&a);
    a.h_max = 5e-4;
    let (_, s2) = collect(&a);
    let worst = s1
        .iter()
        .zip(&s2)
        .map(|(x, y)| (x.state.r - y.state.r).norm() + (x.state.xi - y.state.xi).norm())
        .fold(0.0, f64::max);
    assert!(worst < 1e-9, "{worst}");
}

#[test]
fn csv_log_has_one_row_per_control_instant_and_parses_back() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.csv");
    let mut s = Scenario::preset("stabilise-geometric").unwrap();
    s.duration = 1.0;
    let summary = sim::run_to_csv(&Params::PAPER, &s, &path, |_| {}).unwrap();
    let mut r = csv::Reader::from_path(&path).unwrap();
    let header = r.headers().unwrap().clone();
    assert_eq!(header.len(), sim::csv_header().len());
    let rows: Vec<csv::StringRecord> = r.records().map(|x| x.unwrap()).collect();
    assert_eq!(rows.len(), 51);
    assert_eq!(summary.samples, 51);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    // Euler columns agree with R[i,j] columns, and the time grid is k / 50
    let row = &rows[20];
    let t: f64 = row[col("t")].parse().unwrap();
    assert_eq!(t, 20.0 / 50.0);
    let r31: f64 = row[col("R[3,1]")].parse().unwrap();
    let theta: f64 = row[col("theta")].parse().unwrap();
    assert!((theta + r31.asin()).abs() < 1e-12);
}

#[test]
fn bad_inputs_are_named() {
    let e = Scenario::preset("loop-the-loop").unwrap_err().to_string();
    assert!(e.contains("loop-the-loop") && e.contains("track"), "{e}");
    let mut p = Params::PAPER;
    p.m = -1.0;
    let e = format!(
        "{:#}",
        run(&p, &Scenario::preset("track").unwrap(), |_| {}).unwrap_err()
    );
    assert!(e.contains("`m`"), "{e}");
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("p.toml");
    std::fs::write(&bad, "k_R = [1.0, 2.0]\n").unwrap();
    let e = format!("{:#}", sim::load_params(&bad).unwrap_err());
    assert!(e.contains("p.toml") && e.contains("k_R"), "{e}");
}

/// The library's errors are typed (binaries match nothing, tests do) and each message is
/// whole: no error declares a source, so anyhow's `{:#}` in the binaries prints the same line
/// as `{}`.
#[test]
fn errors_are_typed_and_each_message_is_whole() {
    use sim::error::SimError;
    fn whole(e: SimError) -> String {
        assert!(std::error::Error::source(&e).is_none(), "{e:?}");
        let text = e.to_string();
        assert_eq!(format!("{:#}", anyhow::Error::from(e)), text);
        text
    }
    let e = Scenario::preset("loop-the-loop").unwrap_err();
    assert!(matches!(e, SimError::Setting(_)), "{e:?}");
    whole(e);
    let mut p = Params::PAPER;
    p.m = -1.0;
    let e = run(&p, &Scenario::preset("track").unwrap(), |_| {}).unwrap_err();
    assert!(matches!(e, SimError::Params(_)), "{e:?}");
    assert!(whole(e).starts_with("invalid parameters: `m`"));
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("log.csv");
    let e = sim::run_to_csv(&p, &Scenario::preset("track").unwrap(), &out, |_| {}).unwrap_err();
    // placed: the file it did not write, then why
    assert!(matches!(e.innermost(), SimError::Params(_)), "{e:?}");
    let text = whole(e);
    assert!(
        text.starts_with("nothing written to ") && text.contains(": invalid parameters: `m`"),
        "{text}"
    );
    assert!(!out.exists() && std::fs::read_dir(dir.path()).unwrap().next().is_none());
    let bad = dir.path().join("p.json");
    std::fs::write(&bad, "{").unwrap();
    let e = sim::load_params(&bad).unwrap_err();
    assert!(matches!(e, SimError::File { .. }), "{e:?}");
    assert!(whole(e).starts_with("in parameter file "));
    let mission = dir.path().join("far.toml");
    std::fs::write(
        &mission,
        "[[waypoint]]\nx = [0, 0, 0]\n[[waypoint]]\nx = [20, 0, 1]\ntime = 1\n",
    )
    .unwrap();
    let e = Scenario::waypoints(&mission).unwrap_err();
    assert!(matches!(e, SimError::Mission(_)), "{e:?}");
    assert!(whole(e).contains("far.toml"));
}

/// The run log goes through serde structs: a realistic position run (all four column
/// groups) reads back into exactly the rows of its samples, and the reader finds the columns
/// by name in any order and ignores extra ones.
#[test]
fn run_log_round_trips_through_its_serde_structs_by_column_name() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.csv");
    let mut s = Scenario::preset("position-hold")
        .unwrap()
        .on_realistic(sim::RealisticSetup::new(5), true);
    s.duration = 4.0;
    let (_, samples) = collect(&s);
    sim::run_to_csv(&Params::PAPER, &s, &path, |_| {}).unwrap();
    // the column order of the earlier logs (the Python scripts read by name, other tools may not)
    let mut want_header = vec!["t", "x", "y", "z", "v_x", "v_y", "v_z"];
    let r_cols: Vec<String> = (1..=3)
        .flat_map(|i| (1..=3).map(move |j| format!("R[{i},{j}]")))
        .collect();
    want_header.extend(r_cols.iter().map(String::as_str));
    want_header.extend([
        "Omega[1]",
        "Omega[2]",
        "Omega[3]",
        "phi",
        "theta",
        "psi",
        "phi_d",
        "theta_d",
        "psi_d",
        "z_d",
        "e_R[1]",
        "e_R[2]",
        "e_R[3]",
        "e_Omega[1]",
        "e_Omega[2]",
        "e_Omega[3]",
        "Psi",
        "att_err",
        "tau[1]",
        "tau[2]",
        "tau[3]",
        "F_z",
        "f_l",
        "f_r",
        "beta_l",
        "beta_r",
        "P_l",
        "P_r",
        "saturated",
        "faults",
        "phi_hat",
        "theta_hat",
        "psi_hat",
        "z_hat",
        "v_z_hat",
        "b_hat[1]",
        "b_hat[2]",
        "b_hat[3]",
        "gyro_bias[1]",
        "gyro_bias[2]",
        "gyro_bias[3]",
        "x_d",
        "y_d",
        "e_x[1]",
        "e_x[2]",
        "e_x[3]",
        "int_e_x[1]",
        "int_e_x[2]",
        "int_e_x[3]",
        "force_limit",
        "hover_ratio",
        "x_hat",
        "y_hat",
        "v_x_hat",
        "v_y_hat",
        "failsafe",
    ]);
    let header: Vec<String> = csv::Reader::from_path(&path)
        .unwrap()
        .headers()
        .unwrap()
        .iter()
        .map(String::from)
        .collect();
    assert_eq!(header, want_header);
    let rows = sim::log::read_log(&path).unwrap();
    let want: Vec<sim::log::Record> = samples.iter().map(sim::log::Record::from_sample).collect();
    assert_eq!(rows.len(), want.len());
    assert!(rows[0].estimate.is_some() && rows[0].position_estimate.is_some());
    // NaN (the estimate while calibrating) never equals itself: compare the CSV text
    let text = |r: &[sim::log::Record]| {
        let mut w = csv::Writer::from_writer(Vec::new());
        for x in r {
            x.write(&mut w).unwrap();
        }
        String::from_utf8(w.into_inner().unwrap()).unwrap()
    };
    assert_eq!(text(&rows), text(&want));
    assert_eq!(rows[100].base, want[100].base);

    // columns reversed, one extra column: the same records
    let mut r = csv::Reader::from_path(&path).unwrap();
    let header: Vec<String> = r
        .headers()
        .unwrap()
        .iter()
        .rev()
        .map(String::from)
        .collect();
    let shuffled = dir.path().join("shuffled.csv");
    let mut w = csv::Writer::from_path(&shuffled).unwrap();
    w.write_record(header.iter().map(String::as_str).chain(["comment"]))
        .unwrap();
    for rec in r.records() {
        let rec = rec.unwrap();
        w.write_record(rec.iter().rev().chain(["x"])).unwrap();
    }
    drop(w);
    assert_eq!(text(&sim::log::read_log(&shuffled).unwrap()), text(&want));

    // a missing required column is named
    let cut = dir.path().join("cut.csv");
    let body = std::fs::read_to_string(&path)
        .unwrap()
        .replacen("att_err", "att_error", 1);
    std::fs::write(&cut, body).unwrap();
    let e = format!("{:#}", sim::log::read_log(&cut).unwrap_err());
    assert!(
        e.contains("missing field `att_err`") && e.contains("cut.csv:2"),
        "{e}"
    );
}
