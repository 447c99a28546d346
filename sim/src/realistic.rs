//! The realistic loop of [`crate::run`]: the flight core (`controller::flight::FlightCore`,
//! the code that flies) on a unit of the realistic vehicle profile. This host only moves the
//! unit's sensor readings into the core and the core's command into the plant.

use crate::error::{fail, refuse, Result, SimError};
use crate::{
    Accumulator, Estimated, PositionSample, PositionSource, RealisticSetup, Sample, Scenario,
    Summary,
};
use controller::allocation::Actuators;
use controller::control::{self, ControlOutput, Faults, Measured};
use controller::estimation::filter::EstimatorConfig;
use controller::flight::board::BoardMap;
use controller::flight::flow::{OpticalFlow, Rangefinder};
use controller::flight::{
    BoardEvent, CoreConfig, Event, FlightCore, FlowMessage, HealthConfig, ImuReading, Mode,
    PositionConfig, Source, Tick,
};
use controller::params::Params;
use controller::reference::Desired;
use controller::so3::{Euler, Vec3};
use vehicle::assembly::{Arrivals, Setup, Vehicle};

/// IMU samples per control tick of `period` s: the IMU runs at about 200 Hz, an integer
/// number of samples per tick.
pub fn imu_samples_per_tick(period: f64) -> usize {
    ((period / 0.005).round() as usize).max(1)
}

/// How long the vehicle may wait on the ground for a usable estimate (s): three pre-arm
/// calibrations and a second; a run still not armed then fails.
pub fn ground_limit(est: &EstimatorConfig) -> f64 {
    est.calibration.duration_s * 3.0 + 1.0
}

/// The flight core's settings for `scenario` on the realistic vehicle `r`: the scenario's
/// law and reference (a position reference flown from arming, relative to the take-off
/// point and heading), the flow module's rate and scale or the motion capture's nominal
/// latency (the drone knows that, not the jitter), the default health limits.
pub fn core_config(params: &Params, scenario: &Scenario, r: &RealisticSetup) -> CoreConfig {
    let pe = &r.position;
    let position = scenario.position.as_ref().map(|m| PositionConfig {
        source: match pe.source {
            PositionSource::Flow => Source::Flow {
                rate_hz: pe.flow.rate_hz,
                counts_per_deg: pe.flow.counts_per_deg,
            },
            PositionSource::Mocap => Source::Mocap {
                latency_s: pe.mocap.latency_s,
            },
        },
        mission: m.mission.clone(),
        filter: pe.filter,
        gains: m.gains,
        failsafe: pe.failsafe,
        shaping: m.shaping,
        acc_compensation: pe.acc_compensation,
        start_xy: [scenario.initial.xi.x, scenario.initial.xi.y],
    });
    CoreConfig {
        vehicle: *params,
        estimator: r.estimator,
        health: HealthConfig::default(),
        law: scenario.law,
        reference: scenario.trajectory,
        lidar_offset_m: 0.0,
        position,
    }
}

/// The realistic loop: the vehicle rests on the ground while the core calibrates (the
/// motors off); the host asks to arm once the estimate is usable, and the scenario's
/// reference starts at arming. The IMU is read at 200 Hz and the lidar at 100 Hz, each
/// released after its latency on that grid; tilt commands reach the servos after the bus
/// delay, quantised with their deadband (the links of `vehicle::link`, which the plant
/// FMU's `profile = 1` shares). The flow module and the motion capture run from power-up;
/// `source_lost_at` cuts them that long after arming.
pub(crate) fn run(
    params: &Params,
    scenario: &Scenario,
    r: &RealisticSetup,
    on_sample: impl FnMut(&Sample),
) -> Result<Summary> {
    run_with(params, scenario, r, on_sample, None)
}

/// [`run`], recording every event the core was fed and every tick it gave: a sensor stream
/// that any host of the core can replay.
pub fn record(
    params: &Params,
    scenario: &Scenario,
    on_sample: impl FnMut(&Sample),
) -> Result<(Summary, Vec<Event>, Vec<Tick>)> {
    crate::validate(params, scenario)?;
    let Some(r) = scenario.realistic else {
        refuse!(
            "scenario `{}` is not on the realistic vehicle: nothing to record",
            scenario.name
        );
    };
    let mut rec = Recording::default();
    let summary = run_with(params, scenario, &r, on_sample, Some(&mut rec))?;
    Ok((summary, rec.events, rec.ticks))
}

/// What [`record`] keeps.
#[derive(Default)]
struct Recording {
    events: Vec<Event>,
    ticks: Vec<Tick>,
}

fn run_with(
    params: &Params,
    scenario: &Scenario,
    r: &RealisticSetup,
    mut on_sample: impl FnMut(&Sample),
    recording: Option<&mut Recording>,
) -> Result<Summary> {
    let mut host = Host::new(params, scenario, r)?;
    host.recording = recording;
    host.record(Event::AutoArm(host.core.auto_arm()));
    let period = params.control_period();
    let limit = ground_limit(&r.estimator);
    let mut acc = Accumulator::new(scenario);
    let mut t_start: Option<f64> = None;
    let mut k: usize = 0;
    loop {
        let t = k as f64 * period;
        if !host.vehicle.plant.state.is_finite() {
            fail!("plant state became non-finite at t = {t} s");
        }
        host.feed(Event::Board(BoardEvent::Heartbeat));
        let tick = host.feed(Event::Tick(t)).expect("a tick");
        if t_start.is_none() && tick.mode == Mode::Armed {
            t_start = Some(t);
        }
        if t_start.is_none() && t > limit {
            fail!(
                "the vehicle did not arm on the ground within {limit} s: {}",
                host.core
                    .estimator()
                    .not_ready()
                    .map_or("an arming check failed".to_string(), |x| x.to_string())
            );
        }
        let sample = host.sample(t, &tick, t_start)?;
        if t_start.is_some() {
            acc.add(&sample);
        }
        on_sample(&sample);
        if t_start.is_some_and(|t0| t - t0 >= scenario.duration - 1e-9) {
            break;
        }
        let a = if tick.command.armed {
            tick.command.actuators
        } else {
            Actuators::default()
        };
        host.advance(t, a, t_start)?;
        k += 1;
    }
    let t0 = t_start.unwrap_or(0.0);
    Ok(acc.finish(scenario, t0 + scenario.duration))
}

/// The vehicle around the core.
struct Host<'a, 'r> {
    params: &'a Params,
    scenario: &'a Scenario,
    r: &'a RealisticSetup,
    vehicle: Vehicle,
    arrivals: Arrivals,
    core: FlightCore,
    /// The sub-steps' clock: the sum of the sub-steps (as an FMU's time advances by its
    /// communication steps), so that the FMU loop stepped at the IMU period reproduces this
    /// one bit for bit; the control ticks are at `k T`.
    clock: f64,
    recording: Option<&'r mut Recording>,
}

/// The vehicle of `scenario` on the realistic setup `r`: a unit drawn from the seed, on the
/// ground, with the scenario's position source.
pub fn vehicle_setup(params: &Params, scenario: &Scenario, r: &RealisticSetup) -> Setup {
    let pe = &r.position;
    let position = scenario.position.is_some();
    Setup {
        initial: scenario.initial,
        disturbance: scenario.disturbance,
        wind: r.wind,
        h_max: scenario.h_max,
        flow: (position && pe.source == PositionSource::Flow).then_some(pe.flow),
        mocap: (position && pe.source == PositionSource::Mocap).then_some(pe.mocap),
        board: Some(BoardMap::default()),
        ..Setup::on_ground(*params, r.profile.unit(params.g, r.seed), r.seed)
    }
}

impl<'a, 'r> Host<'a, 'r> {
    fn new(params: &'a Params, scenario: &'a Scenario, r: &'a RealisticSetup) -> Result<Self> {
        let mut core = FlightCore::new(core_config(params, scenario, r))
            .map_err(|e| SimError::Setting(format!("flight core: {e}")))?;
        core.set_auto_arm(true);
        Ok(Self {
            vehicle: Vehicle::new(&vehicle_setup(params, scenario, r))?,
            arrivals: Arrivals::default(),
            core,
            clock: 0.0,
            recording: None,
            params,
            scenario,
            r,
        })
    }

    /// Feeds one event to the core (and the recording).
    fn feed(&mut self, e: Event) -> Option<Tick> {
        self.record(e);
        let tick = self.core.apply(&e);
        if let (Some(r), Some(t)) = (self.recording.as_mut(), tick) {
            r.ticks.push(t);
        }
        tick
    }

    fn record(&mut self, e: Event) {
        if let Some(r) = self.recording.as_mut() {
            r.events.push(e);
        }
    }

    /// The log row of the tick at `t`.
    fn sample(&self, t: f64, tick: &Tick, t_start: Option<f64>) -> Result<Sample> {
        let est = self.core.estimator();
        let measured = est.measured();
        let t_ref = t_start.map_or(0.0, |t0| t - t0);
        let (desired, control) = match tick.law {
            Some(l) => (l.desired, l.control),
            None => {
                let d = self.idle_reference(t_ref, t_start.is_some(), tick.euler[2]);
                let mut off = self.motors_off(&d)?;
                if tick.mode != Mode::Disarmed {
                    // flew, then stopped (a failsafe, or landed): reported as the controller
                    // FMU reports it, so no campaign counts a vehicle on the ground converged
                    off.faults = Faults(Faults::MOTORS_STOPPED);
                }
                (d, off)
            }
        };
        let position = self.scenario.position.as_ref().map(|mode| {
            let pl = tick.law.and_then(|l| l.position);
            let x_d = pl.map_or_else(|| mode.mission.at(t_ref).x, |p| p.x_d);
            let pt = tick.position.expect("position control");
            let [x, y] = pt.xy;
            let [vx, vy] = pt.v_xy;
            PositionSample {
                x_d,
                e_x: match (pl, measured) {
                    (Some(p), _) => p.e_x,
                    (None, Some(m)) => Vec3::new(x, y, m.z) - x_d,
                    (None, None) => Vec3::from_element(f64::NAN),
                },
                integral: self.core.position_integral().unwrap_or_default(),
                limit: pl.map_or(0, |p| p.force_limit),
                estimate: measured.map(|_| [x, y, vx, vy]),
                failsafe: pt.phase.failsafe_code(),
                hover_ratio: pt.hover_ratio,
            }
        });
        Ok(Sample {
            t,
            state: self.vehicle.plant.state,
            desired,
            control,
            estimate: Some(Estimated {
                measured,
                b_hat: est.b_hat(),
                gyro_bias: self.vehicle.sensors.gyro_bias(),
            }),
            position,
        })
    }

    /// What the log shows as the reference while the law does not run: before arming the
    /// scenario's start (level, at the reference's altitude), after it (landed, a failsafe)
    /// level at the estimated heading on the ground.
    fn idle_reference(&self, t_ref: f64, armed_once: bool, psi: f64) -> Desired {
        let level = |psi, z_d| {
            Desired::from_euler(
                Euler::new(0.0, 0.0, psi),
                Vec3::zeros(),
                Vec3::zeros(),
                controller::altitude::AltitudeReference {
                    z_d,
                    ..Default::default()
                },
            )
        };
        match (&self.scenario.position, armed_once) {
            (_, true) => level(psi, 0.0),
            (Some(mode), false) => {
                let f = mode.mission.at(0.0);
                level(f.psi, f.x.z)
            }
            (None, false) => self.scenario.trajectory.at(t_ref),
        }
    }

    /// The law's output with the motors off and the servos centred (the flight binary's
    /// stop), for the log.
    fn motors_off(&self, desired: &Desired) -> Result<ControlOutput> {
        let mut o = control::step(
            self.params,
            self.scenario.law,
            &Measured {
                r: self.vehicle.plant.state.r,
                omega: Vec3::zeros(),
                z: desired.altitude.z_d,
                v_z: 0.0,
            },
            desired,
        )
        .map_err(|e| SimError::Run(format!("control step: {e}")))?;
        o.allocation.actuators = Actuators::default();
        Ok(o)
    }

    /// One control period after the tick at `t` under the command `a`: the IMU sub-steps,
    /// each with its sensor arrivals fed to the core.
    fn advance(&mut self, t: f64, a: Actuators, t_start: Option<f64>) -> Result<()> {
        let period = self.params.control_period();
        let n_imu = imu_samples_per_tick(period);
        let dt_imu = period / n_imu as f64;
        self.vehicle.command(t, a)?;
        for _ in 0..n_imu {
            let ti = self.clock;
            let mut arrived = std::mem::take(&mut self.arrivals);
            self.vehicle.step(ti, dt_imu, &mut arrived)?;
            let te = ti + dt_imu;
            self.clock = te;
            self.sense(te, &arrived, t_start);
            self.arrivals = arrived;
        }
        Ok(())
    }

    /// What arrived at `te`, into the core (which takes it at the next tick): lidar, IMU
    /// (the newest arrival only, as the plant FMU's outputs carry it), then the position
    /// source until it is cut.
    fn sense(&mut self, te: f64, arrived: &Arrivals, t_start: Option<f64>) {
        for &h in &arrived.lidar {
            self.feed(Event::Lidar(Ok(h)));
        }
        if let Some(rd) = arrived.imu {
            self.feed(Event::Imu(ImuReading {
                acc: rd.acc,
                gyro: rd.gyro,
                mag: rd.mag,
            }));
        }
        let lost = self
            .r
            .position
            .source_lost_at
            .is_some_and(|tl| t_start.is_some_and(|t0| te - t0 >= tl));
        if lost {
            return;
        }
        if let Some(rd) = arrived.flow {
            self.feed(Event::Flow(FlowMessage::OpticalFlow(OpticalFlow {
                quality: rd.flow_quality,
                motion_x: rd.motion_x,
                motion_y: rd.motion_y,
            })));
            self.feed(Event::Flow(FlowMessage::Rangefinder(Rangefinder {
                quality: rd.range_quality,
                distance_mm: rd.distance_mm,
            })));
        }
        for m in &arrived.mocap {
            // a pose crosses the link as MAVLink's f32 metres
            let p = m.position.map(|c| c as f32 as f64);
            self.feed(Event::Mocap(p));
        }
    }
}
