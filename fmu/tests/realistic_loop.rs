//! The two FMUs on the realistic vehicle are `bicopter-sim --profile realistic`: the plant
//! in profile 1 (its links: IMU latency and jitter, the lidar at 100 Hz, the servo bus)
//! and the controller in estimator mode with `sensor_times` and `reference_at_ready`,
//! stepped at the IMU period (5 ms) and connected by name, give the native realistic
//! loop's commands, estimates and states, tick by tick, bit for bit (the distributed
//! campaign engine runs this loop through FMPy). Bit for bit matters: the servos and the
//! lidar quantise, so a rounding difference could flip a unit and the loops part.

use controller::params::Params;
use controller::so3::Euler;
use fmu::model::Model;
use fmu::models::controller::BicopterController;
use fmu::models::plant::BicopterPlant;
use sim::{RealisticSetup, Scenario};

use fmu::model::{index_by_name as index, start_values as start};

mod common;

/// Per tick: time, the true position and attitude, the command, the estimate (z, v_z,
/// the gyro bias, R).
type Tick = (f64, [f64; 3], [f64; 9], [f64; 4], [f64; 14]);

/// The initial attitude of both loops (ZYX, rad): on the ground, tilted a little.
fn initial() -> Euler {
    Euler::new(2f64.to_radians(), -1.5f64.to_radians(), 0.3)
}

fn native(name: &str, seed: u64, duration: f64, imu_latency: f64) -> Vec<Tick> {
    let mut scenario = Scenario::preset(name).unwrap();
    scenario.duration = duration;
    scenario.initial.r = initial().to_rotation();
    let mut setup = RealisticSetup::new(seed);
    setup.profile.imu_latency_s = imu_latency;
    scenario.realistic = Some(setup);
    let mut out = Vec::new();
    sim::run(&Params::PAPER, &scenario, |s| {
        if s.estimate.is_none_or(|e| e.measured.is_none()) {
            return; // the ground phase: calibrating, motors off
        }
        let a = s.control.allocation.actuators;
        let e = s.estimate.unwrap();
        let m = e.measured.unwrap();
        let mut est = [
            m.z, m.v_z, e.b_hat.x, e.b_hat.y, e.b_hat.z, 0., 0., 0., 0., 0., 0., 0., 0., 0.,
        ];
        for i in 0..9 {
            est[5 + i] = m.r[(i / 3, i % 3)];
        }
        let mut r = [0.0; 9];
        for i in 0..3 {
            for j in 0..3 {
                r[3 * i + j] = s.state.r[(i, j)];
            }
        }
        out.push((
            s.t,
            [s.state.xi.x, s.state.xi.y, s.state.xi.z],
            r,
            [a.f_l, a.f_r, a.beta_l, a.beta_r],
            est,
        ));
    })
    .unwrap();
    out
}

/// A model serialised and restored into a fresh instance (`fmi2SerializeFMUstate`,
/// `fmi2DeSerializeFMUstate`), its saved data checked first.
fn reloaded<M: Model>(m: &M, values: &[f64]) -> M {
    let mut d = Vec::new();
    m.save(&mut d);
    M::validate_state(values, &d).unwrap();
    let mut fresh = M::new();
    fresh.load(values, &d).unwrap();
    fresh
}

/// The FMU pair for as many ticks as `ticks`, the master stepping at the IMU period; at
/// communication point `restore_at` both FMUs continue from their serialised state. Also
/// how many points had 0, 1 and 2 IMU arrivals.
fn fmus(
    name: &str,
    seed: u64,
    ticks: usize,
    restore_at: Option<usize>,
    imu_latency: f64,
) -> (Vec<Tick>, [usize; 3]) {
    let setup = RealisticSetup::new(seed);
    let (ip, ic) = (index::<BicopterPlant>(), index::<BicopterController>());
    let (mut vp, mut vc) = (start::<BicopterPlant>(), start::<BicopterController>());
    let e = initial();
    for (n, x) in [
        ("profile", 1.0),
        ("seed", (seed as u32) as i32 as f64),
        ("seed_hi", ((seed >> 32) as u32) as i32 as f64),
        ("phi0", e.phi),
        ("theta0", e.theta),
        ("psi0", e.psi),
        ("realistic.imu_latency_s", imu_latency),
    ] {
        vp[ip[n]] = x;
    }
    for (n, x) in common::estimator_values(&setup.estimator)
        .into_iter()
        .chain([
            ("use_estimator", 1.0),
            ("sensor_times", 1.0),
            ("reference", if name == "track" { 1.0 } else { 2.0 }),
            ("z_d", 0.6),
        ])
    {
        vc[ic[n]] = x;
    }
    let (mut plant, mut ctrl) = (BicopterPlant::new(), BicopterController::new());
    plant.initialize(0.0, &mut vp).unwrap();
    ctrl.initialize(0.0, &mut vc).unwrap();
    let outputs = |m: &[fmu::model::Var]| {
        m.iter()
            .filter(|v| v.causality == fmu::model::Causality::Output)
            .map(|v| v.name.clone())
            .collect::<Vec<_>>()
    };
    let p_to_c: Vec<(usize, usize)> = outputs(BicopterPlant::variables())
        .iter()
        .filter_map(|n| ic.get(n).map(|&c| (ip[n], c)))
        .collect();
    let c_to_p: Vec<(usize, usize)> = outputs(BicopterController::variables())
        .iter()
        .filter_map(|n| ip.get(n).map(|&p| (ic[n], p)))
        .collect();
    assert!(p_to_c.iter().any(|&(p, _)| p == ip["imu_time"]));
    let period = 0.02;
    let n_imu = 4;
    let dt = period / n_imu as f64;
    let mut out = Vec::new();
    let mut t_ready = None;
    let mut arrivals = [0; 3];
    // the master's clock advances by its steps (as an FMU's own time does); the ticks are
    // the control instants k T
    let mut t = 0.0;
    // the ground phase is at most 3 calibrations and a second (7 s), then the flight
    let most = 7.0 / period + ticks as f64 + 10.0;
    for k in 0.. {
        assert!(
            (k as f64) < most,
            "{name}: no usable estimate after {most} ticks (faults {}, prearm {})",
            vc[ic["faults"]],
            vc[ic["prearm"]]
        );
        for i in 0..n_imu {
            if restore_at == Some(k * n_imu + i) {
                plant = reloaded(&plant, &vp);
                ctrl = reloaded(&ctrl, &vc);
            }
            plant.calculate(t, &mut vp).unwrap();
            for &(p, c) in &p_to_c {
                vc[c] = vp[p];
            }
            ctrl.calculate(t, &mut vc).unwrap();
            if i == 0 {
                let tick = k as f64 * period;
                let ready = vc[ic["faults"]] as u8 & 4 == 0;
                if ready && t_ready.is_none() {
                    t_ready = Some(tick);
                }
                if t_ready.is_some() {
                    let g = |n: &str| vp[ip[n]];
                    let mut r = [0.0; 9];
                    for a in 0..3 {
                        for b in 0..3 {
                            r[3 * a + b] = g(&format!("R[{},{}]", a + 1, b + 1));
                        }
                    }
                    out.push((
                        tick,
                        [g("xi[1]"), g("xi[2]"), g("xi[3]")],
                        r,
                        ["f_l", "f_r", "beta_l", "beta_r"].map(|n| vc[ic[n]]),
                        {
                            let h = |n: &str| vc[ic[n]];
                            let mut est = [
                                h("z_hat"),
                                h("v_z_hat"),
                                h("b_hat[1]"),
                                h("b_hat[2]"),
                                h("b_hat[3]"),
                                0.,
                                0.,
                                0.,
                                0.,
                                0.,
                                0.,
                                0.,
                                0.,
                                0.,
                            ];
                            for i in 0..9 {
                                est[5 + i] = h(&format!("R_hat[{},{}]", i / 3 + 1, i % 3 + 1));
                            }
                            est
                        },
                    ));
                    if out.len() == ticks {
                        return (out, arrivals);
                    }
                }
            }
            arrivals[vp[ip["imu_count"]] as usize] += 1;
            for &(c, p) in &c_to_p {
                vp[p] = vc[c];
            }
            ctrl.do_step(t, dt, &mut vc).unwrap();
            plant.do_step(t, dt, &mut vp).unwrap();
            t += dt;
        }
    }
    unreachable!("the loop returns or panics")
}

/// Runs both loops and compares them; returns the FMU loop's arrival counts.
fn compare(
    name: &str,
    seed: u64,
    duration: f64,
    restore_at: Option<usize>,
    imu_latency: f64,
) -> [usize; 3] {
    let a = native(name, seed, duration, imu_latency);
    let (b, arrivals) = fmus(name, seed, a.len(), restore_at, imu_latency);
    assert!(a.len() > 100, "{} flight ticks", a.len());
    // the same first tick with a usable estimate, then the same flight
    assert_eq!(a[0].0, b[0].0, "{name}: ready at different ticks");
    let mut worst: f64 = 0.0;
    let mut first = None;
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.0, y.0);
        let p = x.1.iter().chain(&x.2).chain(&x.3).chain(&x.4);
        let q = y.1.iter().chain(&y.2).chain(&y.3).chain(&y.4);
        for (p, q) in p.zip(q) {
            worst = worst.max((p - q).abs());
        }
        if worst > 0.0 && first.is_none() {
            first = Some((*x, *y));
        }
    }
    assert!(
        worst == 0.0,
        "{name}, seed {seed}: native and FMU loops differ by {worst:e}; first at\n{:?}",
        first
    );
    // the flight moved: a real take-off, not two idle loops agreeing
    let top = b.iter().map(|s| s.1[2]).fold(0.0, f64::max);
    assert!(top > 0.3, "{name}: highest altitude {top} m");
    arrivals
}

#[test]
fn the_fmu_pair_on_profile_1_is_the_native_realistic_hover() {
    // 3 ms + U(0, 1 ms) late: every sample arrives one step after it is taken
    let arrivals = compare("hover-drift", 7, 4.0, None, 0.003);
    assert_eq!(arrivals[0], 2, "{arrivals:?}");
    assert_eq!(arrivals[2], 0, "{arrivals:?}");
}

#[test]
fn the_fmu_pair_on_profile_1_is_the_native_realistic_track_with_a_64_bit_seed() {
    compare("track", 0xDEAD_BEEF_8000_0001, 4.0, None, 0.003);
}

#[test]
fn the_profile_1_loop_continues_exactly_from_serialised_states() {
    // mid-flight (the take-off is at about 2 s = point 400): links, arrivals, the ready
    // time and the sensor clocks are all in the saved states
    compare("hover-drift", 11, 3.0, Some(613), 0.003);
}

#[test]
fn imu_samples_arriving_together_give_the_newest_in_both_loops() {
    // 4.5 ms + U(0, 1 ms) straddles the 5 ms step: a sample arrives one or two steps after
    // it is taken, so some points have none and some two, of which both loops take the
    // newest (the outputs carry it)
    let arrivals = compare("hover-drift", 5, 3.0, None, 0.0045);
    assert!(arrivals[0] > 100 && arrivals[2] > 100, "{arrivals:?}");
}

/// The realistic vehicle's board would make a pulse of any number (a NaN thrust was once
/// the table's top pulse): a non-finite actuator input is refused by name, nothing moves.
#[test]
fn a_non_finite_actuator_input_is_refused_by_name() {
    let ip = index::<BicopterPlant>();
    for name in ["f_l", "f_r", "beta_l", "beta_r"] {
        let mut v = start::<BicopterPlant>();
        v[ip["profile"]] = 1.0;
        let mut p = BicopterPlant::new();
        p.initialize(0.0, &mut v).unwrap();
        p.do_step(0.0, 0.005, &mut v).unwrap();
        v[ip[name]] = f64::NAN;
        let err = p.do_step(0.005, 0.005, &mut v).unwrap_err();
        assert!(err.contains(&format!("`{name}`")), "{err}");
    }
}

#[test]
fn a_bad_realistic_setting_is_refused_by_name() {
    let ip = index::<BicopterPlant>();
    for (name, x) in [
        ("realistic.gyro_sigma", -1.0),
        ("realistic.drag[2]", 9.0),
        ("realistic.servo_bus_delay_s", f64::NAN),
    ] {
        let mut v = start::<BicopterPlant>();
        v[ip["profile"]] = 1.0;
        v[ip[name]] = x;
        let err = BicopterPlant::new().initialize(0.0, &mut v).unwrap_err();
        assert!(err.contains(&format!("`{name}` = {x}")), "{err}");
        // profile 0 does not use them
        v[ip["profile"]] = 0.0;
        BicopterPlant::new().initialize(0.0, &mut v).unwrap();
    }
}

#[test]
fn every_realistic_range_in_the_descriptions_is_the_one_checked() {
    // the documented "in [lo, hi]" of each realistic.* parameter: hi and lo are accepted,
    // just outside is refused by name
    let ip = index::<BicopterPlant>();
    let mut n = 0;
    for var in BicopterPlant::variables() {
        let Some(field) = var.name.strip_prefix("realistic.") else {
            continue;
        };
        n += 1;
        let range = var
            .description
            .split(", in [")
            .nth(1)
            .expect(&var.description);
        let range = range.split(']').next().unwrap();
        let (lo, hi) = range.split_once(", ").unwrap();
        let (lo, hi): (f64, f64) = (lo.parse().unwrap(), hi.parse().unwrap());
        for (x, ok) in [
            (lo, true),
            (hi, true),
            (lo - 1e-9, false),
            (hi * 1.001 + 1e-9, false),
        ] {
            let mut v = start::<BicopterPlant>();
            v[ip["profile"]] = 1.0;
            v[ip[&var.name]] = x;
            let r = BicopterPlant::new().initialize(0.0, &mut v);
            match (ok, r) {
                (true, Ok(())) => {}
                (false, Err(e)) => assert!(e.contains(&format!("`realistic.{field}`")), "{e}"),
                (ok, r) => panic!("realistic.{field} = {x}: expected ok = {ok}, got {r:?}"),
            }
        }
    }
    assert_eq!(n, 18);
}

/// A profile-1 plant and an estimator-mode controller with sensor_times, a few steps in,
/// and their saved states.
fn saved_pair() -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
    let (ip, ic) = (index::<BicopterPlant>(), index::<BicopterController>());
    let (mut vp, mut vc) = (start::<BicopterPlant>(), start::<BicopterController>());
    vp[ip["profile"]] = 1.0;
    vc[ic["use_estimator"]] = 1.0;
    vc[ic["sensor_times"]] = 1.0;
    let (mut plant, mut ctrl) = (BicopterPlant::new(), BicopterController::new());
    plant.initialize(0.0, &mut vp).unwrap();
    ctrl.initialize(0.0, &mut vc).unwrap();
    let mut t = 0.0;
    for _ in 0..20 {
        plant.calculate(t, &mut vp).unwrap();
        for n in [
            "acc[1]",
            "acc[2]",
            "acc[3]",
            "gyro[1]",
            "gyro[2]",
            "gyro[3]",
            "mag[1]",
            "mag[2]",
            "mag[3]",
            "lidar_h",
            "imu_time",
            "lidar_time",
        ] {
            vc[ic[n]] = vp[ip[n]];
        }
        ctrl.calculate(t, &mut vc).unwrap();
        ctrl.do_step(t, 0.005, &mut vc).unwrap();
        plant.do_step(t, 0.005, &mut vp).unwrap();
        t += 0.005;
    }
    let (mut dp, mut dc) = (Vec::new(), Vec::new());
    plant.save(&mut dp);
    ctrl.save(&mut dc);
    BicopterPlant::validate_state(&vp, &dp).unwrap();
    BicopterController::validate_state(&vc, &dc).unwrap();
    (vp, dp, vc, dc)
}

#[test]
fn corrupt_links_and_arrival_state_is_refused_on_restore() {
    let (vp, dp, vc, dc) = saved_pair();
    // the plant's links block follows the 46 base numbers and the 17 of the flow block:
    // flag, IMU time, 9 readings, count, lidar time, lidar_h, then the links
    let k = 46 + 17;
    for (at, x, what) in [
        (k, 0.0, "links flag"),
        (k + 1, f64::NAN, "not finite"),
        (k + 11, 0.5, "arrival count"),
        (k + 13, -2.0, "lidar_h"),
        (k + 14 + 9, 65.0, "IMU line count"),
        (k + 14 + 10, f64::INFINITY, "not finite"),
    ] {
        let mut d = dp.clone();
        d[at] = x;
        let e = BicopterPlant::validate_state(&vp, &d).unwrap_err();
        assert!(e.contains(what), "entry {at} = {x}: {e}");
    }
    // the controller's data after its header: the flight core's state, then the last
    // arrival times (IMU, lidar, flow)
    let n = dc.len();
    let core = n - 3 - controller::flight::CORE_STATE_LEN;
    let est_end = core + 1 + controller::estimation::state::STATE_LEN;
    for (at, x, what) in [
        (core, 1.0, "position control differs"),
        (est_end + 4, f64::NAN, "time is not finite"),
        (est_end + 9, 7.0, "unknown mode"),
        (n - 2, f64::INFINITY, "arrival times"),
        (n - 1, f64::NAN, "arrival times"),
    ] {
        let mut d = dc.clone();
        d[at] = x;
        let e = BicopterController::validate_state(&vc, &d).unwrap_err();
        assert!(e.contains(what), "entry {at} = {x}: {e}");
    }
}

#[test]
fn sensor_times_refuses_unconnected_or_future_arrival_times() {
    let ic = index::<BicopterController>();
    let mut v = start::<BicopterController>();
    v[ic["use_estimator"]] = 1.0;
    v[ic["sensor_times"]] = 1.0;
    v[ic["acc[3]"]] = 9.8;
    v[ic["mag[1]"]] = 0.4;
    let mut c = BicopterController::new();
    c.initialize(0.0, &mut v).unwrap();
    // an arrival time after the communication point
    v[ic["imu_time"]] = 0.5;
    let e = c.calculate(0.1, &mut v).unwrap_err();
    assert!(e.contains("`imu_time` = 0.5 s is later"), "{e}");
    // imu_time left at its start value (not connected): refused after the first second
    v[ic["imu_time"]] = -1.0;
    let mut t = 0.0;
    let e = loop {
        match c
            .calculate(t, &mut v)
            .and_then(|_| c.do_step(t, 0.005, &mut v))
        {
            Ok(()) => t += 0.005,
            Err(e) => break e,
        }
        assert!(t < 1.1, "no refusal by t = {t}");
    };
    assert!(
        e.contains("no IMU sample has arrived in the first 1 s"),
        "{e}"
    );
    assert!(t > 1.0 - 1e-9, "refused at t = {t}");
}
