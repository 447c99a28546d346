//! Native closed-loop simulation of the bicopter: the plant of eqs. (6)-(7) integrated by
//! RKMK4, the control step of fig. 2 sampled at the control rate and held in between.
//!
//! The loop, shared in spirit with the FMU master (`scripts/closed_loop.py`): at
//! `t_k = k T` (`T = 1 / control_rate_hz`, never accumulated) read the state, hand it to
//! the flight core with estimation off (`FlightCore::ideal`: the reference, the laws and the
//! allocation the drone flies), log a [`Sample`], then advance the plant by `T` in
//! `ceil(T / h_max)` equal RKMK4 sub-steps under the held command. The realistic profile
//! ([`realistic`]) runs the same core on simulated sensors.
#![forbid(unsafe_code)]

pub mod realistic;

pub mod campaign;
pub mod error;
pub mod log;
pub mod parameters;
mod summary;
use summary::Accumulator;
pub use summary::{Summary, TAIL};

use controller::allocation::Actuators;
use controller::allocation::Wrench;
use controller::control::{AttitudeLaw, ControlOutput, Measured};
use controller::estimation::filter::{EstimatorConfig, FilterGains};
use controller::estimation::position::PositionFilterConfig;
use controller::flat::{PositionReference, ShapingConfig};
use controller::flight::{
    CoreConfig, FlightCore, LawOutput, Mission, Mode, PositionConfig, Source,
};
use controller::params::Params;
use controller::position::{FailsafeConfig, FullState, PositionGains};
use controller::reference::{Desired, PaperTrajectory, Trajectory};
use controller::so3::{log, Euler, Vec3};
use error::{fail, refuse, Context, Result, SimError};
use std::f64::consts::PI;
use std::path::Path;
use vehicle::dynamics::{ActuatorModel, Disturbance, Input, Plant, RigidBodyState};
use vehicle::profile::Realistic;

/// One simulated experiment.
#[derive(Clone, Debug)]
pub struct Scenario {
    /// Short name, used in file names.
    pub name: String,
    /// Attitude law.
    pub law: AttitudeLaw,
    /// Reference generator.
    pub trajectory: Trajectory,
    /// Initial state.
    pub initial: RigidBodyState,
    /// Simulated time (s).
    pub duration: f64,
    /// Largest plant integration step (s).
    pub h_max: f64,
    /// Apply the requested wrench directly instead of through allocation and actuator
    /// limits (to study the attitude dynamics alone, Proposition 2).
    pub direct_wrench: bool,
    /// Actuator dynamics of the plant.
    pub actuator_model: ActuatorModel,
    /// Constant disturbances on the plant.
    pub disturbance: Disturbance,
    /// The realistic vehicle (None: the paper's ideal one, with the true state fed back).
    pub realistic: Option<RealisticSetup>,
    /// Position control: the position law follows this reference instead of the
    /// attitude and altitude laws following `trajectory`.
    pub position: Option<PositionMode>,
}

/// Position control in the loop: a mission (the flight binary's: a reference of flat
/// outputs, relative to the take-off point and heading, from arming) and the law's gains.
#[derive(Clone, Debug, PartialEq)]
pub struct PositionMode {
    /// What to fly.
    pub mission: Mission,
    /// Gains and limits of the position law.
    pub gains: PositionGains,
    /// Setpoint shaping (P17).
    pub shaping: ShapingConfig,
}

impl PositionMode {
    /// `reference` flown from the start, with the default gains and shaping.
    pub fn new(reference: PositionReference) -> Self {
        Self {
            mission: Mission::from_reference(reference),
            gains: PositionGains::DEFAULT,
            shaping: ShapingConfig::default(),
        }
    }
}

/// The realistic profile in the loop: a unit drawn from `seed`, its IMU and lidar read by
/// the flight binary's estimator (`StateEstimator`, with its pre-arm calibration on the
/// ground), whose estimate the law takes instead of the true state.
#[derive(Clone, Copy, Debug)]
pub struct RealisticSetup {
    /// The profile.
    pub profile: Realistic,
    /// Seed of the unit and its noise.
    pub seed: u64,
    /// The estimator (gains, low-pass, calibration).
    pub estimator: EstimatorConfig,
    /// Position estimation, for a scenario with position control.
    pub position: PositionEstimation,
    /// The wind (steady and Dryden turbulence), acting through the unit's rotor drag.
    pub wind: vehicle::wind::WindConfig,
}

/// Which position source the realistic vehicle carries.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PositionSource {
    /// A down-looking optical-flow + range module (MSP v2 class, `vehicle::flow`).
    Flow,
    /// Motion capture (`vehicle::mocap`).
    Mocap,
}

/// The position source, its model, the filter and the failsafe of a realistic position run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PositionEstimation {
    /// Which source.
    pub source: PositionSource,
    /// The flow module's model.
    pub flow: vehicle::flow::FlowConfig,
    /// The motion-capture model.
    pub mocap: vehicle::mocap::MocapConfig,
    /// The position filter.
    pub filter: PositionFilterConfig,
    /// The source-loss failsafe.
    pub failsafe: FailsafeConfig,
    /// Cut the source at this time of the reference (s): the failsafe test.
    pub source_lost_at: Option<f64>,
    /// Tell the attitude estimator the vehicle's linear acceleration
    /// (`StateEstimator::set_linear_acceleration`; E7, docs/position-control.md: the change
    /// of the estimated velocity while the fix is fresh, else the reference's).
    pub acc_compensation: bool,
}

impl Default for PositionEstimation {
    fn default() -> Self {
        Self {
            source: PositionSource::Flow,
            flow: Default::default(),
            mocap: Default::default(),
            filter: Default::default(),
            failsafe: Default::default(),
            source_lost_at: None,
            acc_compensation: true,
        }
    }
}

impl RealisticSetup {
    /// The profile's defaults with the drone's tuned filter gains ([`tuned_gains`]).
    pub fn new(seed: u64) -> Self {
        let g = tuned_gains();
        Self {
            profile: Realistic::default(),
            seed,
            estimator: EstimatorConfig {
                k_p: g.k_p,
                k_b: g.k_b,
                ..Default::default()
            },
            position: PositionEstimation::default(),
            wind: Default::default(),
        }
    }
}

/// The flight configuration (`drone/flight.toml`, built in), the one home of the estimator
/// gains tuned for flight: the realistic simulators fly the gains the drone flies.
pub const FLIGHT_TOML: &str = include_str!("../../drone/flight.toml");

/// The tuned filter gains: `[estimator] k_p, k_b` of [`FLIGHT_TOML`].
pub fn tuned_gains() -> FilterGains {
    let gains = || -> Option<FilterGains> {
        let t: toml::Table = FLIGHT_TOML.parse().ok()?;
        let e = t.get("estimator")?.as_table()?;
        Some(FilterGains {
            k_p: e.get("k_p")?.as_float()?,
            k_b: e.get("k_b")?.as_float()?,
        })
    };
    // built in and checked by a test: a failure here is a broken build, not an input
    gains().expect("drone/flight.toml has [estimator] k_p and k_b")
}

/// Largest number of control samples (log rows) of one run: `duration x rate` is checked
/// against it before anything is written (1e6 rows is about 600 MB of CSV).
pub const MAX_SAMPLES: f64 = 1e6;

/// The named scenarios of the paper.
pub const SCENARIOS: [(&str, &str); 8] = [
    (
        "track",
        "fig. 4: attitude tracking of eq. (36) and altitude 0 -> 0.6 m, 60 s",
    ),
    (
        "stabilise-geometric",
        "figs. 5-7: geometric law from (pi/6, -pi/6, pi/6) to level, 15 s",
    ),
    (
        "stabilise-lmi",
        "figs. 5-7: LMI law from (pi/6, -pi/6, pi/6) to level, 15 s",
    ),
    (
        "hover-drift",
        "figs. 11-12: take-off to 0.6 m holding R_d = I, from a 2 deg tilt; XY drifts, 12 s",
    ),
    (
        "almost-global",
        "Proposition 2: 170 deg initial attitude error, torque applied directly, 20 s",
    ),
    (
        "position-hold",
        "position control: take-off from a 2 deg tilt and hold (0, 0, 0.6) m, 120 s",
    ),
    (
        "position-step",
        "position control: a 1 m step in x at t = 2 s from a hover at 0.6 m, 10 s",
    ),
    (
        "figure-eight",
        "position control: the 2 m x 1 m figure-eight, period 10 s, at 0.6 m, 40 s",
    ),
];

/// Where the position scenarios hover (m).
pub const HOVER_Z: f64 = 0.6;

impl Scenario {
    /// A named scenario of [`SCENARIOS`] with default settings.
    pub fn preset(name: &str) -> Result<Scenario> {
        let base = Scenario {
            name: name.to_string(),
            law: AttitudeLaw::Geometric,
            trajectory: Trajectory::Hover {
                z_d: 0.0,
                psi_d: 0.0,
            },
            initial: RigidBodyState::default(),
            duration: 15.0,
            h_max: 1e-3,
            direct_wrench: false,
            actuator_model: ActuatorModel::default(),
            disturbance: Disturbance::default(),
            realistic: None,
            position: None,
        };
        let tilted = RigidBodyState {
            r: Euler::new(2f64.to_radians(), -1.5f64.to_radians(), 0.0).to_rotation(),
            ..Default::default()
        };
        let hovering = RigidBodyState {
            xi: Vec3::new(0.0, 0.0, HOVER_Z),
            ..Default::default()
        };
        let stab = RigidBodyState {
            r: Euler::new(PI / 6.0, -PI / 6.0, PI / 6.0).to_rotation(),
            ..Default::default()
        };
        Ok(match name {
            "track" => Scenario {
                trajectory: Trajectory::Paper(PaperTrajectory::default()),
                duration: 60.0,
                ..base
            },
            "stabilise-geometric" => Scenario {
                initial: stab,
                ..base
            },
            "stabilise-lmi" => Scenario {
                initial: stab,
                law: AttitudeLaw::Lmi,
                ..base
            },
            "hover-drift" => Scenario {
                trajectory: Trajectory::Hover {
                    z_d: 0.6,
                    psi_d: 0.0,
                },
                initial: tilted,
                duration: 12.0,
                ..base
            },
            "position-hold" => Scenario {
                initial: tilted,
                duration: 120.0,
                position: Some(PositionMode::new(PositionReference::Hold {
                    x: Vec3::new(0.0, 0.0, HOVER_Z),
                    psi: 0.0,
                })),
                ..base
            },
            "position-step" => Scenario {
                initial: hovering,
                duration: 10.0,
                position: Some(PositionMode::new(PositionReference::Step {
                    from: hovering.xi,
                    to: hovering.xi + Vec3::new(1.0, 0.0, 0.0),
                    t_step: 2.0,
                    psi: 0.0,
                })),
                ..base
            },
            "figure-eight" => Scenario {
                initial: hovering,
                duration: 40.0,
                position: Some(PositionMode::new(PositionReference::figure_eight(
                    hovering.xi,
                ))),
                ..base
            },
            "almost-global" => Scenario {
                initial: RigidBodyState {
                    r: controller::so3::exp(
                        &(Vec3::new(1.0, -0.6, 0.4).normalize() * 170f64.to_radians()),
                    ),
                    ..Default::default()
                },
                direct_wrench: true,
                duration: 20.0,
                ..base
            },
            "waypoints" => refuse!(
                "scenario `waypoints` needs a waypoint file: `bicopter-sim waypoints FILE` (Scenario::waypoints)"
            ),
            other => refuse!(
                "unknown scenario `{other}`; choose one of: {}, waypoints FILE",
                SCENARIOS.map(|s| s.0).join(", ")
            ),
        })
    }
}

impl Scenario {
    /// This scenario on the realistic vehicle `r`. A position scenario starts on the ground
    /// below its first point (the vehicle calibrates at rest) and, unless `drag_ff` is
    /// false, its law feeds the profile's rotor drag forward (P10b; every unit of the
    /// profile has that drag, so this is drag identified exactly).
    pub fn on_realistic(mut self, r: RealisticSetup, drag_ff: bool) -> Scenario {
        if let Some(m) = self.position.as_mut() {
            self.initial.xi.z = 0.0;
            if drag_ff {
                m.gains.drag = r.profile.drag;
            }
        }
        self.realistic = Some(r);
        self
    }

    /// Position control on the mission file `path` (the flight binary's format,
    /// `controller::flight::mission_file`): from the ground at the origin, level, heading
    /// 0, until 3 s after the path ends (a figure-eight after it: two of its periods). A
    /// file larger than a mission file's limit is refused before it is read.
    pub fn waypoints(path: &Path) -> Result<Scenario> {
        let gains = PositionGains::DEFAULT;
        let mission = controller::flight::mission_file::load(path, Params::PAPER.g, &gains)?;
        let mut s = Scenario::preset("hover-drift")?;
        s.name = "waypoints".into();
        s.initial = RigidBodyState::default();
        s.duration = mission.path_duration()
            + match mission.figure() {
                Some(PositionReference::FigureEight { period, .. }) => 2.0 * period,
                _ => 3.0,
            };
        s.position = Some(PositionMode {
            mission,
            gains,
            shaping: ShapingConfig::default(),
        });
        Ok(s)
    }
}

/// Everything logged at one control instant.
#[derive(Clone, Copy, Debug)]
pub struct Sample {
    /// Time (s).
    pub t: f64,
    /// Plant state at `t`.
    pub state: RigidBodyState,
    /// The reference at `t`.
    pub desired: Desired,
    /// The control computed at `t` and held until the next instant.
    pub control: ControlOutput,
    /// With the realistic profile: what the estimator told the law, and the true gyro bias.
    pub estimate: Option<Estimated>,
    /// In position mode: the reference and the law's view.
    pub position: Option<PositionSample>,
}

/// The position law's view at a control instant.
#[derive(Clone, Copy, Debug)]
pub struct PositionSample {
    /// The reference's position `x_d` (m).
    pub x_d: Vec3,
    /// Position error `e_x = xi - x_d` as the law saw it (m).
    pub e_x: Vec3,
    /// The integral `int e_x dt` after the step (m s).
    pub integral: Vec3,
    /// Limits of (P12) that acted (`ForceLimit` bits).
    pub limit: u8,
    /// With the realistic profile: the position filter's `[x, y, v_x, v_y]`.
    pub estimate: Option<[f64; 4]>,
    /// The failsafe: 0 tracking, 1 descending (source lost, or a thrust shortfall), 2
    /// landed.
    pub failsafe: u8,
    /// The hover thrust as a ratio of the model's weight that the laws used (P16).
    pub hover_ratio: f64,
}

/// The estimator's view at a control instant (realistic profile).
#[derive(Clone, Copy, Debug)]
pub struct Estimated {
    /// The state the law took (`None` while calibrating: motors off).
    pub measured: Option<Measured>,
    /// Gyro-bias estimate (rad/s).
    pub b_hat: Vec3,
    /// The unit's true gyro bias (rad/s).
    pub gyro_bias: Vec3,
}

impl Sample {
    /// Attitude error angle `|log(R_d^T R)|` (rad).
    pub fn attitude_error(&self) -> f64 {
        log(&self.control.errors.r_e).norm()
    }
}

/// Checks a scenario against `params` before anything runs: duration, step, and the
/// number of samples bounded by [`MAX_SAMPLES`].
pub fn validate(params: &Params, scenario: &Scenario) -> Result<()> {
    params.validate().map_err(SimError::Params)?;
    if !(scenario.duration.is_finite() && scenario.duration > 0.0) {
        refuse!(
            "duration must be finite and positive, got {:?}",
            scenario.duration
        );
    }
    let (lo, hi) = vehicle::assembly::H_MAX_RANGE;
    if !(scenario.h_max.is_finite() && (lo..=hi).contains(&scenario.h_max)) {
        refuse!(
            "h_max must be finite and in [{lo:e}, {hi}] s, got {:?}",
            scenario.h_max
        );
    }
    let ground = scenario
        .realistic
        .map_or(0.0, |r| r.estimator.calibration.duration_s * 3.0 + 1.0);
    let samples = (scenario.duration + ground) * params.control_rate_hz;
    if samples > MAX_SAMPLES {
        refuse!(
            "duration {:?} s at {:?} Hz is {samples:e} samples, more than the {MAX_SAMPLES:e} a run may log",
            scenario.duration,
            params.control_rate_hz
        );
    }
    let m = &scenario.actuator_model;
    for (name, v, hi) in [
        ("servo_tau", m.servo_tau, 1.0),
        ("servo rate limit", m.servo_rate_max, 100.0),
        ("motor_tau", m.motor_tau, 1.0),
    ] {
        if !(v.is_finite() && (0.0..=hi).contains(&v)) {
            refuse!("{name} = {v} must be finite and in [0, {hi}]");
        }
    }
    if let Some(m) = &scenario.position {
        m.gains
            .validate(params)
            .map_err(|e| SimError::Setting(format!("position gains: {e}")))?;
        for r in core::iter::once(m.mission.first()).chain(m.mission.figure()) {
            r.validate(params.g, m.gains.tilt_max)
                .map_err(|e| SimError::Setting(format!("position reference: {e}")))?;
        }
        if scenario.direct_wrench {
            refuse!("position control drives the actuators; it cannot run with --direct-wrench");
        }
    }
    if let Some(r) = &scenario.realistic {
        r.profile
            .validate()
            .map_err(|e| SimError::Setting(format!("realistic profile: {e}")))?;
        r.estimator
            .validate()
            .map_err(|e| SimError::Setting(format!("estimator: {e}")))?;
        if scenario.position.is_some() {
            let p = &r.position;
            p.flow
                .validate()
                .map_err(|e| SimError::Setting(format!("flow sensor: {e}")))?;
            p.mocap
                .validate()
                .map_err(|e| SimError::Setting(format!("motion capture: {e}")))?;
            p.filter
                .validate()
                .map_err(|e| SimError::Setting(format!("position filter: {e}")))?;
            p.failsafe
                .validate()
                .map_err(|e| SimError::Setting(format!("failsafe: {e}")))?;
            if let Some(t) = p.source_lost_at {
                if !(t.is_finite() && t >= 0.0) {
                    refuse!("source_lost_at = {t} must be finite and non-negative");
                }
            }
        }
        let tilt = scenario.initial.r[(2, 2)].clamp(-1.0, 1.0).acos();
        if scenario.initial.xi.z > 0.0 || scenario.direct_wrench || tilt > 10f64.to_radians() {
            refuse!(
                "scenario `{}` starts in the air or bypasses the actuators: the realistic profile needs a vehicle that calibrates at rest on the ground, tilted 10 deg at most (track, hover-drift)",
                scenario.name
            );
        }
    }
    Ok(())
}

/// Runs `scenario` with `params`, calling `on_sample` at every control instant.
pub fn run(
    params: &Params,
    scenario: &Scenario,
    mut on_sample: impl FnMut(&Sample),
) -> Result<Summary> {
    validate(params, scenario)?;
    if let Some(r) = scenario.realistic {
        return realistic::run(params, scenario, &r, on_sample);
    }
    let mut acc = Accumulator::new(scenario);
    let steps = run_ideal(params, params, scenario, |sample, _| {
        acc.add(sample);
        on_sample(sample);
    })?;
    Ok(acc.finish(scenario, steps as f64 * params.control_period()))
}

/// The flight core's settings for the ideal loop of `scenario` with the law's parameters
/// `ctrl`: its law and reference, and its mission and gains with position control (the
/// estimator, health and source settings are the defaults, which an ideal core does not
/// read).
pub fn ideal_core_config(ctrl: &Params, scenario: &Scenario) -> CoreConfig {
    CoreConfig {
        vehicle: *ctrl,
        law: scenario.law,
        reference: scenario.trajectory,
        position: scenario.position.as_ref().map(|m| PositionConfig {
            source: Source::Mocap { latency_s: 0.0 },
            mission: m.mission.clone(),
            filter: PositionFilterConfig::default(),
            gains: m.gains,
            failsafe: FailsafeConfig::default(),
            shaping: m.shaping,
            acc_compensation: false,
            start_xy: [0.0, 0.0],
        }),
        ..CoreConfig::default()
    }
}

/// The ideal closed loop (the true state fed back), for a plant with `truth` and a law with
/// `ctrl` (the same in [`run`]; a campaign's model error makes them differ): the flight
/// core with estimation off ([`FlightCore::ideal`]). At `t_k = k T`, `T` the controller's
/// period, hand the core the plant's state and tick it, hand the sample to `on_sample`
/// (with `true` at the last instant), then advance the plant by `T` under the held
/// command. A mission that lands has a ground at `z = 0`: the core stops the motors there. Returns the number of periods simulated. The caller validates `scenario`
/// first ([`validate`]).
pub fn run_ideal(
    truth: &Params,
    ctrl: &Params,
    scenario: &Scenario,
    mut on_sample: impl FnMut(&Sample, bool),
) -> Result<usize> {
    let period = ctrl.control_period();
    let steps = (scenario.duration / period).round() as usize;
    let mut plant = Plant::new(*truth, scenario.initial);
    plant.actuator_model = scenario.actuator_model;
    plant.disturbance = scenario.disturbance;
    if scenario
        .position
        .as_ref()
        .is_some_and(|m| m.mission.lands())
    {
        // the core stops the motors on the ground after the mission's landing
        plant.ground = Some(0.0);
    }
    let mut core = FlightCore::ideal(ideal_core_config(ctrl, scenario))
        .map_err(|e| SimError::Setting(format!("scenario `{}`: {e}", scenario.name)))?;
    // the law's last output: what the log shows, motors off, once a mission has landed
    let mut last: Option<LawOutput> = None;
    for k in 0..=steps {
        let t = k as f64 * period;
        let s = plant.state;
        if !s.is_finite() {
            fail!("plant state became non-finite at t = {t} s");
        }
        core.on_state(&FullState {
            r: s.r,
            omega: s.omega,
            xi: s.xi,
            v: s.v,
        });
        let tick = core.tick(t);
        let pt = tick.position;
        let out = match (tick.law, tick.mode, last) {
            (Some(l), _, _) => l,
            (None, Mode::Landed, Some(mut l)) => {
                l.control.allocation.actuators = Actuators::default();
                l
            }
            (None, mode, _) => fail!(
                "control step at t = {t} s failed: the law's input or output is not finite (flight core: {mode:?})"
            ),
        };
        last = Some(out);
        let sample = Sample {
            t,
            state: s,
            desired: out.desired,
            control: out.control,
            estimate: None,
            // in a failsafe's descent the position law does not run: the mission's point
            position: scenario.position.as_ref().map(|mode| {
                let pl = out.position;
                let x_d = pl.map_or_else(|| mode.mission.at(t).x, |p| p.x_d);
                PositionSample {
                    x_d,
                    e_x: pl.map_or(s.xi - x_d, |p| p.e_x),
                    integral: pl.map_or(Vec3::zeros(), |p| p.integral),
                    limit: pl.map_or(0, |p| p.force_limit),
                    estimate: None,
                    failsafe: pt.map_or(0, |p| p.phase.failsafe_code()),
                    hover_ratio: pt.map_or(1.0, |p| p.hover_ratio),
                }
            }),
        };
        on_sample(&sample, k == steps);
        if k == steps {
            break;
        }
        let c = out.control;
        let input = if scenario.direct_wrench {
            Input::Wrench(Wrench {
                force: Vec3::new(c.tau.y / ctrl.l_p, 0.0, c.f_z),
                torque: c.tau,
            })
        } else {
            Input::Actuators(c.allocation.actuators)
        };
        plant.advance(&input, period, scenario.h_max);
    }
    Ok(steps)
}

/// `geometric` or `lmi`.
pub fn law_name(law: AttitudeLaw) -> &'static str {
    match law {
        AttitudeLaw::Geometric => "geometric",
        AttitudeLaw::Lmi => "lmi",
    }
}

/// The CSV columns of a run log, in order (SI units, radians); with `estimate`, the
/// realistic profile's estimate columns follow, then with `position` the position columns,
/// and with both the position-estimate columns (see [`log`]).
pub fn csv_header_with(estimate: bool, position: bool) -> Vec<String> {
    log::header(estimate, position)
}

/// The CSV columns every run log has, in order ([`log::LogRow`]'s).
pub fn csv_header() -> Vec<String> {
    log::header(false, false)
}

/// Runs `scenario` and writes its CSV log to `path`; `progress` gets the simulated time.
/// Everything is validated before any file is touched. The log goes to `PATH.partial` and is
/// renamed to `path` on success; a run that fails part-way keeps `PATH.partial` with every
/// sample logged so far, and an existing `path` is left as it was.
pub fn run_to_csv(
    params: &Params,
    scenario: &Scenario,
    path: &Path,
    mut progress: impl FnMut(f64),
) -> Result<Summary> {
    validate(params, scenario).with_context(|| format!("nothing written to {}", path.display()))?;
    if let Some(dir) = path.parent() {
        if !dir.as_os_str().is_empty() {
            std::fs::create_dir_all(dir)
                .with_context(|| format!("cannot create {}", dir.display()))?;
        }
    }
    let mut partial = path.as_os_str().to_owned();
    partial.push(".partial");
    let partial = std::path::PathBuf::from(partial);
    // the header first (a run that fails before its first sample still leaves one), then
    // the rows without their own header
    let mut w = csv::WriterBuilder::new()
        .has_headers(false)
        .from_path(&partial)
        .with_context(|| format!("cannot write {}", partial.display()))?;
    w.write_record(csv_header_with(
        scenario.realistic.is_some(),
        scenario.position.is_some(),
    ))
    .with_context(|| format!("cannot write {}", partial.display()))?;
    let mut err = None;
    let summary = run(params, scenario, |s| {
        if err.is_none() {
            if let Err(e) = log::Record::from_sample(s).write(&mut w) {
                err = Some(e);
            }
        }
        progress(s.t);
    });
    // flush what was logged even if the run failed part-way
    w.flush()
        .with_context(|| format!("cannot write {}", partial.display()))?;
    drop(w);
    if let Some(e) = err {
        return Err(e).with_context(|| format!("cannot write {}", partial.display()));
    }
    let summary =
        summary.with_context(|| format!("the samples so far are in {}", partial.display()))?;
    std::fs::rename(&partial, path)
        .with_context(|| format!("cannot rename {} to {}", partial.display(), path.display()))?;
    Ok(summary)
}

/// Reads parameters from a `.toml` or `.json` file (by extension; TOML otherwise).
pub fn load_params(path: &Path) -> Result<Params> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read parameter file {}", path.display()))?;
    let parsed = if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"))
    {
        Params::from_json_str(&text)
    } else {
        Params::from_toml_str(&text)
    };
    parsed.with_context(|| format!("in parameter file {}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tuned_gains_are_the_flight_configurations_and_valid() {
        let g = tuned_gains();
        let cfg = EstimatorConfig {
            k_p: g.k_p,
            k_b: g.k_b,
            ..Default::default()
        };
        assert!(cfg.validate().is_ok(), "{g:?}");
        // what the realistic defaults fly
        let r = RealisticSetup::new(1).estimator;
        assert_eq!((r.k_p, r.k_b), (g.k_p, g.k_b));
        // tuned, not the paper's
        assert_ne!(g, FilterGains::PAPER);
    }
}
