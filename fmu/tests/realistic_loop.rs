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
    let est = setup.estimator;
    for (n, x) in [
        ("use_estimator", 1.0),
        ("sensor_times", 1.0),
        ("reference_at_ready", 1.0),
        ("reference", if name == "track" { 1.0 } else { 2.0 }),
        ("z_d", 0.6),
        ("k_p", est.k_p),
        ("k_b", est.k_b),
        ("lowpass_acc", est.acc_cutoff_hz.unwrap_or(0.0)),
        ("lowpass_gyro", est.gyro_cutoff_hz.unwrap_or(0.0)),
        ("lowpass_mag", est.mag_cutoff_hz.unwrap_or(0.0)),
        ("vertical_omega", est.vertical_omega),
        ("ground_time", est.calibration.duration_s),
    ] {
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
    for k in 0.. {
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
    unreachable!()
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
