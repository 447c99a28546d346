//! Setpoint shaping (P17 of `docs/position-control.md`) on the truth state: 1 m steps in x
//! and in y, each side by side with shaping off (the raw step); the servo rate is the
//! commanded tilt's change per control period.

use controller::flat::PositionReference;
use controller::params::Params;
use controller::so3::Vec3;
use sim::{run_ideal, PositionMode, Sample, Scenario};

const T_STEP: f64 = 2.0;

/// A 1 m step along `dir` at 2 s from a hover at 0.6 m, shaped or raw, 10 s.
fn step(dir: Vec3, shaped: bool) -> Vec<Sample> {
    let mut s = Scenario::preset("position-step").unwrap();
    let from = s.initial.xi;
    let mut pm = PositionMode::new(PositionReference::Step {
        from,
        to: from + dir,
        t_step: T_STEP,
        psi: 0.0,
    });
    pm.shaping.enabled = shaped;
    s.position = Some(pm);
    let mut v = Vec::new();
    run_ideal(&Params::PAPER, &Params::PAPER, &s, |x, _| v.push(*x)).unwrap();
    v
}

/// What the floors read: the time after the step from which the vehicle stays within 5 cm
/// of the target, the overshoot along the step, the fastest servo (rad/s), the largest
/// rotor thrust (N), and whether any allocation saturated.
struct Figures {
    settle: f64,
    overshoot: f64,
    servo_rate: f64,
    rotor_max: f64,
    saturated: bool,
}

fn figures(v: &[Sample], dir: Vec3) -> Figures {
    let target = v[0].state.xi + dir;
    let last_out = v
        .iter()
        .filter(|x| (x.state.xi - target).norm() > 0.05)
        .map(|x| x.t)
        .fold(0.0, f64::max);
    let overshoot = v
        .iter()
        .map(|x| (x.state.xi - target).dot(&dir))
        .fold(0.0, f64::max);
    let dt = Params::PAPER.control_period();
    let servo_rate = v
        .windows(2)
        .map(|w| {
            let (a, b) = (
                w[0].control.allocation.actuators,
                w[1].control.allocation.actuators,
            );
            ((b.beta_l - a.beta_l).abs().max((b.beta_r - a.beta_r).abs())) / dt
        })
        .fold(0.0, f64::max);
    let rotor_max = v
        .iter()
        .map(|x| {
            let a = x.control.allocation.actuators;
            a.f_l.max(a.f_r)
        })
        .fold(0.0, f64::max);
    Figures {
        settle: last_out + dt - T_STEP,
        overshoot,
        servo_rate,
        rotor_max,
        saturated: v.iter().any(|x| !x.control.allocation.saturation.is_none()),
    }
}

fn report(name: &str, f: &Figures) {
    eprintln!(
        "{name}: within 5 cm {:.2} s after the step, overshoot {:.1} mm, servo rate up to {:.2} rad/s, rotor up to {:.2} N, saturated {}",
        f.settle,
        f.overshoot * 1e3,
        f.servo_rate,
        f.rotor_max,
        f.saturated
    );
}

/// The 1 m x step: within 5 cm by 2.2 s, overshoot at most 3 cm, the servos within the
/// AX-12A's 6.18 rad/s at every tick, rotors at most 28 N, no saturation. The raw step
/// asks the servos for several times their speed.
#[test]
fn a_shaped_x_step_respects_the_servos_and_settles_by_2_2_s() {
    let x = Vec3::new(1.0, 0.0, 0.0);
    let shaped = figures(&step(x, true), x);
    let raw = figures(&step(x, false), x);
    report("x step, shaped", &shaped);
    report("x step, raw", &raw);
    assert!(shaped.settle <= 2.2, "{}", shaped.settle);
    assert!(shaped.overshoot <= 0.03, "{}", shaped.overshoot);
    assert!(shaped.servo_rate <= 6.18, "{}", shaped.servo_rate);
    assert!(shaped.rotor_max <= 28.0 && !shaped.saturated);
    assert!(
        raw.servo_rate > 6.18,
        "the raw step was within the servos: {}",
        raw.servo_rate
    );
}

/// The 1 m y step (roll by differential thrust, the slower axis): within 5 cm by 3.0 s,
/// overshoot at most 6 cm, the servos within 6.18 rad/s.
#[test]
fn a_shaped_y_step_settles_by_3_s() {
    let y = Vec3::new(0.0, 1.0, 0.0);
    let shaped = figures(&step(y, true), y);
    let raw = figures(&step(y, false), y);
    report("y step, shaped", &shaped);
    report("y step, raw", &raw);
    assert!(shaped.settle <= 3.0, "{}", shaped.settle);
    assert!(shaped.overshoot <= 0.06, "{}", shaped.overshoot);
    assert!(shaped.servo_rate <= 6.18, "{}", shaped.servo_rate);
    assert!(!shaped.saturated);
}
