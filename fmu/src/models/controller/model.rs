//! The controller FMU's model: its state, `initialize` (the parameters into the flight
//! core's settings), `calculate` and `fmi2DoStep` (the core behind the variables, in
//! `flight`), and its saved state.
use crate::model::{Model, Var};
use crate::vars::{get3, put3, put9};
use controller::control::{AttitudeLaw, ControlOutput, Measured};
use controller::estimation::filter::EstimatorConfig;
use controller::estimation::position::PositionFilterConfig;
use controller::flat::{FlatOutput, PositionReference, ShapingConfig, MAX_COORD, PERIOD_RANGE};
use controller::flight::{
    CoreConfig, CoreError, FlightCore, HealthConfig, Mission, PositionConfig, Source,
    CORE_STATE_LEN,
};
use controller::params::Params;
use controller::position::{FailsafeConfig, PositionGains};
use controller::reference::{Desired, PaperTrajectory, Trajectory};
use controller::so3::Vec3;

use super::flight::Pending;
use super::variables::{self, table, vr};

/// The controller FMU's internal state.
#[derive(Clone, Debug)]
pub struct BicopterController {
    pub(super) params: Params,
    pub(super) law: AttitudeLaw,
    pub(super) reference: i32,
    pub(super) phase_continuous: bool,
    /// The flight core (estimation off without the estimator: the paper's ideal loop on
    /// the true state inputs), as committed by the last `fmi2DoStep`.
    pub(super) core: Option<FlightCore>,
    /// The core advanced to the last evaluated communication point.
    pub(super) pending: Option<Pending>,
    /// `sensor_times`: sensor samples are taken when their arrival times advance.
    pub(super) sensor_times: bool,
    /// Arrival times of the last IMU sample and lidar reading taken (`sensor_times`), and
    /// the `flow_time` of the last flow sample taken.
    pub(super) last_imu_t: f64,
    pub(super) last_lidar_t: f64,
    pub(super) last_flow_t: f64,
    /// References 3 and 4: the position law's settings.
    pub(super) position: Option<PositionMode>,
    pub(super) t0: f64,
    pub(super) period: f64,
    pub(super) last_tick: i64,
    pub(super) last_eval_t: f64,
    pub(super) last_sensor_t: f64,
    /// Whether `initialize` ran (Initialization Mode has been left): before, outputs are
    /// those of a trial initialisation with the parameters and inputs set so far.
    pub(super) initialized: bool,
}

/// Position control (references 3 and 4).
#[derive(Clone, Debug)]
pub(super) struct PositionMode {
    /// The built-in reference (4), or `None`: the flat output from the inputs (3).
    pub(super) reference: Option<PositionReference>,
    /// The law's gains and limits.
    pub(super) gains: PositionGains,
}

/// The reference modes that run the position law.
fn is_position_mode(reference: i32) -> bool {
    matches!(
        reference,
        REFERENCE_POSITION_INPUTS | REFERENCE_FIGURE_EIGHT
    )
}

/// `reference` = 3: position control on the flat reference from the inputs.
pub const REFERENCE_POSITION_INPUTS: i32 = 3;
/// `reference` = 4: position control on the built-in figure-eight.
pub const REFERENCE_FIGURE_EIGHT: i32 = 4;

fn cutoff(hz: f64) -> Option<f64> {
    // 0 = off; a negative value is refused by `initialize`
    (hz > 0.0).then_some(hz)
}

impl BicopterController {
    fn params_from(v: &[f64]) -> Result<Params, String> {
        let p = Params {
            m: v[vr::M],
            g: v[vr::G],
            inertia: [v[vr::J], v[vr::J + 1], v[vr::J + 2]],
            l_m: v[vr::L_M],
            l_p: v[vr::L_P],
            k_r: [v[vr::K_R], v[vr::K_R + 1], v[vr::K_R + 2]],
            k_omega: [v[vr::K_OMEGA], v[vr::K_OMEGA + 1], v[vr::K_OMEGA + 2]],
            k_z: v[vr::K_Z],
            k_v: v[vr::K_V],
            f_min: v[vr::F_MIN],
            f_max: v[vr::F_MAX],
            beta_max: v[vr::BETA_MAX],
            c_t: v[vr::C_T],
            c_d: v[vr::C_D],
            control_rate_hz: v[vr::CONTROL_RATE_HZ],
            min_cos_tilt: v[vr::MIN_COS_TILT],
        };
        p.validate().map_err(|e| e.to_string())?;
        Ok(p)
    }

    /// The position gains from the parameters, validated against `p`; an error names the
    /// FMU parameter.
    fn gains_from(v: &[f64], p: &Params) -> Result<PositionGains, String> {
        let arr = |at: usize| [v[at], v[at + 1], v[at + 2]];
        let g = PositionGains {
            k_x: arr(vr::K_X),
            k_v: arr(vr::POS_K_V),
            k_i: arr(vr::K_I),
            i_max: v[vr::I_MAX],
            i_zone: v[vr::I_ZONE],
            tilt_max: v[vr::TILT_MAX],
            min_thrust_to_weight: v[vr::MIN_TTW],
            max_thrust_to_weight: v[vr::MAX_TTW],
            fx_feedforward: v[vr::FX_FEEDFORWARD] != 0.0,
            drag: arr(vr::DRAG),
            hover_estimator: v[vr::HOVER_ESTIMATOR] != 0.0,
            hover_noise: v[vr::HOVER_NOISE],
            hover_acc_noise: v[vr::HOVER_ACC_NOISE],
            xy_error_max: v[vr::XY_ERROR_MAX],
        };
        g.validate(p).map_err(|e| {
            format!(
                "parameter `{}` = {:?} is invalid: it {}",
                variables::gain(e.field),
                e.value,
                e.range
            )
        })?;
        Ok(g)
    }

    /// Position mode for reference `reference` (3 or 4), validated: gains, and for the
    /// figure-eight its centre and peak acceleration against the tilt limit.
    fn position_mode(v: &[f64], p: &Params, reference: i32) -> Result<PositionMode, String> {
        let gains = Self::gains_from(v, p)?;
        if reference == REFERENCE_FIGURE_EIGHT {
            for k in 0..3 {
                let c = v[vr::EIGHT_CENTER + k];
                if !(c.is_finite() && c.abs() <= MAX_COORD) {
                    return Err(format!(
                        "parameter `eight_center[{}]` = {c} must be finite and in [-{MAX_COORD}, {MAX_COORD}] m",
                        k + 1
                    ));
                }
            }
        }
        let drag = get3(v, vr::DRAG);
        if let Some(k) = (0..3).find(|&k| !(drag[k].is_finite() && (0.0..=5.0).contains(&drag[k])))
        {
            return Err(format!(
                "parameter `position.gains.drag[{}]` = {} must be finite and in [0, 5] 1/s",
                k + 1,
                drag[k]
            ));
        }
        let period = v[vr::EIGHT_PERIOD];
        if reference == REFERENCE_FIGURE_EIGHT
            && !(period.is_finite() && (PERIOD_RANGE.0..=PERIOD_RANGE.1).contains(&period))
        {
            let (lo, hi) = PERIOD_RANGE;
            return Err(format!(
                "parameter `eight_period` = {period} s must be finite and in [{lo}, {hi:e}] s"
            ));
        }
        let reference = (reference == REFERENCE_FIGURE_EIGHT).then(|| {
            PositionReference::figure_eight_with_period(get3(v, vr::EIGHT_CENTER), period)
        });
        if let Some(r) = &reference {
            r.validate(p.g, gains.tilt_max).map_err(|e| {
                format!(
                    "parameter `eight_period` = {period} s with `position.gains.tilt_max` = {:.1} deg (reference 4): {e}",
                    gains.tilt_max.to_degrees()
                )
            })?;
        }
        Ok(PositionMode { reference, gains })
    }

    /// The flight core's settings; an error names the FMU parameter.
    fn core_config(&self, v: &[f64]) -> Result<CoreConfig, String> {
        let est = Self::estimator_config(v)?;
        let z_d = v[vr::Z_D];
        let reference = match self.reference {
            1 => Trajectory::Paper(PaperTrajectory {
                phase_continuous: self.phase_continuous,
                z_d,
                ..Default::default()
            }),
            _ => Trajectory::Hover { z_d, psi_d: 0.0 },
        };
        let position = match &self.position {
            None => None,
            Some(pm) => Some(Self::core_position(v, pm)?),
        };
        let cfg = CoreConfig {
            vehicle: self.params,
            estimator: est,
            health: HealthConfig::default(),
            law: self.law,
            reference,
            lidar_offset_m: 0.0,
            position,
        };
        Ok(cfg)
    }

    /// Position control: the mission (the built-in figure-eight flown from arming relative
    /// to the take-off point, or the inputs' reference), the law and the thrust shortfall's
    /// time; in estimator mode the flow module, the filter's start and the rest of the
    /// failsafe (the ideal core reads none of them, so they keep their defaults there).
    fn core_position(v: &[f64], pm: &PositionMode) -> Result<PositionConfig, String> {
        let mission = match &pm.reference {
            Some(r) => Mission::from_reference(r.clone()),
            None => Mission::from_reference(PositionReference::Hold {
                x: Vec3::zeros(),
                psi: 0.0,
            }),
        };
        let l = |k: usize| v[vr::SHAPING_LIMITS + k];
        let shaping = ShapingConfig {
            enabled: v[vr::SHAPING] != 0.0,
            margin: l(0),
            tilt_rate_max: l(1),
            servo_rate_max: l(2),
            psi_rate_max: l(3),
            psi_accel_max: l(4),
        };
        if v[vr::USE_ESTIMATOR] == 0.0 {
            return Ok(PositionConfig {
                source: Source::Mocap { latency_s: 0.0 },
                mission,
                filter: PositionFilterConfig::default(),
                gains: pm.gains,
                failsafe: FailsafeConfig {
                    shortfall_s: v[vr::SHORTFALL_S],
                    ..FailsafeConfig::default()
                },
                shaping,
                acc_compensation: false,
                start_xy: [0.0, 0.0],
            });
        }
        let start_xy = [v[vr::START_XY], v[vr::START_XY + 1]];
        for (name, c) in [("start_x", start_xy[0]), ("start_y", start_xy[1])] {
            if !(c.is_finite() && c.abs() <= MAX_COORD) {
                return Err(format!(
                    "parameter `{name}` = {c} must be finite and in [-{MAX_COORD}, {MAX_COORD}] m"
                ));
            }
        }
        let failsafe = FailsafeConfig {
            timeout_s: v[vr::FAILSAFE_TIMEOUT],
            descent_rate: v[vr::DESCENT_RATE],
            landed_z: v[vr::LANDED_Z],
            shortfall_s: v[vr::SHORTFALL_S],
        };
        Ok(PositionConfig {
            source: Source::Flow {
                rate_hz: v[vr::FLOW_RATE_HZ],
                counts_per_deg: v[vr::FLOW_COUNTS_PER_DEG],
            },
            mission,
            filter: PositionFilterConfig::default(),
            gains: pm.gains,
            failsafe,
            shaping,
            acc_compensation: true,
            start_xy,
        })
    }

    /// The estimator's settings from the parameters.
    fn estimator_config(v: &[f64]) -> Result<EstimatorConfig, String> {
        for (k, name) in ["acc_cutoff_hz", "gyro_cutoff_hz", "mag_cutoff_hz"]
            .iter()
            .enumerate()
        {
            if v[vr::CUTOFF_HZ + k] < 0.0 {
                return Err(format!(
                    "parameter `{name}` = {} must be >= 0 (0: none)",
                    v[vr::CUTOFF_HZ + k]
                ));
            }
        }
        let mut cfg = EstimatorConfig {
            k_p: v[vr::K_P],
            k_b: v[vr::K_B],
            acc_cutoff_hz: cutoff(v[vr::CUTOFF_HZ]),
            gyro_cutoff_hz: cutoff(v[vr::CUTOFF_HZ + 1]),
            mag_cutoff_hz: cutoff(v[vr::CUTOFF_HZ + 2]),
            vertical_omega: v[vr::VERTICAL_OMEGA],
            ..Default::default()
        };
        let ground = v[vr::CALIBRATION_DURATION_S];
        cfg.calibration.enabled = ground != 0.0;
        if cfg.calibration.enabled {
            cfg.calibration.duration_s = ground;
        }
        cfg.validate().map_err(|e| format!("parameter {e}"))?;
        Ok(cfg)
    }
}

/// Numbers after the flight core's state in a saved state: the arrival times of the last
/// IMU sample and lidar reading taken, and the last flow sample's time.
const CORE_TAIL: usize = 3;

/// Fault bit: estimator mode and no usable estimate yet (calibrating at rest, calibration
/// refused, or no lidar altitude); the command is motors off.
pub const FAULT_ESTIMATOR_NOT_READY: u8 = controller::control::Faults::ESTIMATOR_NOT_READY;

/// The flat reference of the inputs (reference 3): `x_d`, `v_d`, `a_d`, `psi_ref`, with zero
/// jerk, snap and heading rates.
pub(super) fn flat_from_inputs(v: &[f64]) -> FlatOutput {
    FlatOutput {
        x: get3(v, vr::X_D),
        v: get3(v, vr::V_D),
        a: get3(v, vr::A_D),
        jerk: get3(v, vr::JERK_D),
        snap: get3(v, vr::SNAP_D),
        psi: v[vr::PSI_REF],
        psi_dot: v[vr::PSI_RATE],
        psi_ddot: v[vr::PSI_ACCEL],
    }
}

/// A flight core's refusal of its settings, named as the FMU names them.
fn core_error(e: CoreError) -> String {
    match e {
        CoreError::Param(p) => {
            // the core names a failsafe setting as in its table; the FMU, as the flight
            // configuration's [position.failsafe]
            let s = p.to_string();
            let failsafe = FailsafeConfig::FIELDS.iter().find(|f| f.name == p.field);
            let shaping = ShapingConfig::FIELDS.iter().find(|f| f.name == p.field);
            match (failsafe, shaping) {
                (Some(f), _) => s.replacen(
                    &format!("`{}`", f.name),
                    &format!("`{}`", variables::failsafe_name(f.name)),
                    1,
                ),
                (None, Some(f)) => s.replacen(
                    &format!("`{}`", f.name),
                    &format!("`position.shaping.{}`", f.name),
                    1,
                ),
                (None, None) => s,
            }
        }
        other => format!("parameter {other}"),
    }
}

/// Writes the command, the errors and the state the law used into the outputs.
pub(super) fn write_control(
    v: &mut [f64],
    m: &Measured,
    d: &Desired,
    out: &ControlOutput,
    b_hat: &Vec3,
) {
    let a = out.allocation.actuators;
    v[vr::F_L] = a.f_l;
    v[vr::F_R] = a.f_r;
    v[vr::BETA_L] = a.beta_l;
    v[vr::BETA_R] = a.beta_r;
    put3(v, vr::TAU, &out.tau);
    v[vr::F_Z] = out.f_z;
    put3(v, vr::E_R, &out.errors.e_r);
    put3(v, vr::E_OMEGA, &out.errors.e_omega);
    v[vr::PSI_ERR] = out.errors.psi;
    v[vr::PHI_D] = d.euler.phi;
    v[vr::THETA_D] = d.euler.theta;
    v[vr::PSI_D] = d.euler.psi;
    v[vr::P_L] = out.power_l.power;
    v[vr::P_R] = out.power_r.power;
    v[vr::SATURATED] = (!out.allocation.saturation.is_none()) as u8 as f64;
    v[vr::SATURATION_BITS] = out.allocation.saturation.0 as f64;
    v[vr::FAULTS] = out.faults.0 as f64;
    write_estimate(v, m, b_hat);
    v[vr::PREARM] = 0.0;
}

/// Writes the state the law used (or would use, while the motors are off).
pub(super) fn write_estimate(v: &mut [f64], m: &Measured, b_hat: &Vec3) {
    put9(v, vr::R_HAT, &m.r);
    put3(v, vr::B_HAT, b_hat);
    v[vr::Z_HAT] = m.z;
    v[vr::V_Z_HAT] = m.v_z;
}
impl Model for BicopterController {
    const IDENTIFIER: &'static str = "BicopterController";
    const DESCRIPTION: &'static str =
        "Geometric attitude and altitude controller with exact control allocation for a tilt-rotor bicopter (Vundela & Muralidharan 2024)";
    const NOTES: &'static str = "Inputs R[i,j] (row-major), Omega, z and v_z come from the plant; outputs f_l, f_r, beta_l and beta_r drive it. The output names of BicopterPlant equal these input names, so a master can connect by name.

The control law runs at control_rate_hz Hz on ticks t0 + k/control_rate_hz. Outputs are recomputed from the inputs at a communication point on or after a new tick (direct feedthrough) and held in between. A master stepping at 1/control_rate_hz reproduces the native simulator exactly.

reference = 0 takes R_d, Omega_d, Omega_d_dot, z_d, v_zd and a_zd from the inputs; 1 is the paper's trajectory (eq. 36) at altitude z_d; 2 is hover at z_d. reference = 3 and 4 are position control on SE(3) (the control crate's PositionLaw, in place of eq. 33): 3 takes the flat reference x_d, v_d, a_d, jerk_d, snap_d, psi_ref, psi_rate and psi_accel from the inputs (the derivatives 0 unless set; like every input, each keeps the last value set), 4 flies the built-in figure-eight (2 m x 1 m, period eight_period, a speed ramp of one period) about eight_center. Without the estimator the flight core runs with estimation off (the paper's ideal loop): it arms at the first tick and its laws read the true state (R, Omega, z, v_z, and for references 3 and 4 xi[1..3], v[1..3]) in place of the estimate; references 1 and 2 take the input z_d at every tick; the output flight_mode is 1 (armed); a law that fails (a non-finite state input) is an error.

use_estimator = true runs the flight core of the drone's flight binary (controller::flight::FlightCore, docs/flight-core.md) on the raw sensor inputs acc, gyro, mag, lidar_h and, for references 3 and 4, the flow module's flow_rate, flow_quality, flow_range, flow_valid and flow_time: the pre-arm calibration at rest for calibration.duration_s seconds (output prearm says why not yet), TRIAD + the complementary filter of eq. 46 and the lidar altitude; the FMU asks the core to arm once the estimate is usable (the host's auto-arm) and gives it a board heartbeat at every tick; arming checks, the failsafes (a sensor older than 0.1 s or a non-finite estimate: motors off; a tilt beyond 45 deg and, with position control, the source's loss: a level descent at position.failsafe.descent_rate, motors off below position.failsafe.landed_z, or in the air if the tilt stays beyond 45 deg for 1 s) and the laws are the core's. The reference's clock starts at arming; hover holds the heading of the arming instant; z_d is read at initialisation; the built-in figure-eight is flown relative to the take-off point and heading. The position filter starts at start_x, start_y. Output flight_mode is the core's mode. The core's state advances in fmi2DoStep and is part of the FMU state, serialised too. The position law's settings position.gains.* (k_x, k_v, k_i, i_max, i_zone, tilt_max, min_thrust_to_weight, max_thrust_to_weight, fx_feedforward, drag, xy_error_max: the names of the flight configuration's [position.gains]) are validated at fmi2ExitInitializationMode in the position modes. Outputs e_x, e_v, xi_d, int_e_x and force_limit report the position law; its integral advances once per tick and is part of the FMU state.";

    fn variables() -> &'static [Var] {
        table()
    }

    fn new() -> Self {
        Self {
            params: Params::PAPER,
            law: AttitudeLaw::Geometric,
            reference: 0,
            phase_continuous: false,
            core: None,
            pending: None,
            sensor_times: false,
            last_imu_t: f64::NEG_INFINITY,
            last_lidar_t: f64::NEG_INFINITY,
            last_flow_t: f64::NEG_INFINITY,
            position: None,
            t0: 0.0,
            period: 0.02,
            last_tick: -1,
            last_eval_t: f64::NAN,
            last_sensor_t: f64::NEG_INFINITY,
            initialized: false,
        }
    }

    fn initialize(&mut self, t0: f64, v: &mut [f64]) -> Result<(), String> {
        self.params = Self::params_from(v)?;
        self.law = match v[vr::LAW] as i32 {
            0 => AttitudeLaw::Geometric,
            1 => AttitudeLaw::Lmi,
            k => {
                return Err(format!(
                    "parameter `controller` = {k}: use 0 (geometric) or 1 (LMI)"
                ))
            }
        };
        self.reference = v[vr::REFERENCE] as i32;
        if !(0..=4).contains(&self.reference) {
            return Err(format!(
                "parameter `reference` = {}: use 0 (inputs), 1 (paper eq. 36), 2 (hover), 3 (position, flat reference from inputs) or 4 (position, figure-eight)",
                self.reference
            ));
        }
        self.position = if is_position_mode(self.reference) {
            Some(Self::position_mode(v, &self.params, self.reference)?)
        } else {
            None
        };
        self.phase_continuous = v[vr::PHASE_CONTINUOUS] != 0.0;
        // the estimator's settings are checked whatever the mode, so a file is valid or not
        Self::estimator_config(v)?;
        let cfg = self.core_config(v)?;
        self.core = Some(if v[vr::USE_ESTIMATOR] != 0.0 {
            let mut core = FlightCore::new(cfg).map_err(core_error)?;
            // the host arms once the estimate is usable, as the native loop does
            core.set_auto_arm(true);
            core
        } else {
            // the paper's ideal loop: the same core, estimation off, on the true state
            FlightCore::ideal(cfg).map_err(core_error)?
        });
        self.pending = None;
        self.sensor_times = v[vr::SENSOR_TIMES] != 0.0;
        self.last_imu_t = f64::NEG_INFINITY;
        self.last_lidar_t = f64::NEG_INFINITY;
        self.last_flow_t = f64::NEG_INFINITY;
        self.t0 = t0;
        self.period = self.params.control_period();
        self.last_tick = -1;
        self.last_eval_t = f64::NAN;
        self.last_sensor_t = f64::NEG_INFINITY;
        self.initialized = true;
        Ok(())
    }

    fn calculate(&mut self, t: f64, v: &mut [f64]) -> Result<(), String> {
        if !self.initialized {
            // Initialization Mode (libcosim and fmucontainer read outputs there): the command
            // the parameters and inputs set so far give at the first tick
            let mut trial = self.clone();
            trial.initialize(t, &mut v.to_vec())?;
            return trial.calculate(t, v);
        }
        let tick = ((t - self.t0) / self.period + 1e-9).floor() as i64;
        // on a tick, evaluate the reference at t0 + k T exactly (not at an accumulated sum
        // of steps), so that jumps of eq. (36) fall on the same samples as the native loop
        let t_tick = self.t0 + tick as f64 * self.period;
        let t_ref = if (t - t_tick).abs() <= 1e-9 * self.period {
            t_tick
        } else {
            t
        };
        self.calculate_core(t, t_ref, tick, v)
    }

    fn do_step(&mut self, t: f64, _h: f64, v: &mut [f64]) -> Result<(), String> {
        self.commit_core(t, v)
    }

    fn save(&self, out: &mut Vec<f64>) {
        out.extend_from_slice(&[
            self.t0,
            self.period,
            self.last_tick as f64,
            self.last_eval_t,
            self.last_sensor_t,
        ]);
        // the flight core once initialised (before, nothing but the variables)
        if let Some(core) = &self.core {
            out.push(1.0);
            out.extend_from_slice(&core.state());
            out.extend_from_slice(&[self.last_imu_t, self.last_lidar_t, self.last_flow_t]);
        } else {
            out.push(0.0);
        }
    }

    fn validate_state(values: &[f64], d: &[f64]) -> Result<(), String> {
        let vars = Self::variables();
        if let Some((v, x)) = vars.iter().zip(values).find(|(_, x)| !x.is_finite()) {
            return Err(format!("state: variable `{}` = {x} is not finite", v.name));
        }
        // rebuild an instance from the values, then load the dynamic state into it
        let mut probe = Self::new();
        probe.load(values, d).map(|_| ())
    }

    fn load(&mut self, values: &[f64], d: &[f64]) -> Result<(), String> {
        let bad = || "controller state: truncated or malformed".to_string();
        let head = d.get(..6).ok_or_else(bad)?;
        let [t0, period, last_tick, last_eval_t, last_sensor_t, flag] =
            <[f64; 6]>::try_from(head).expect("length checked");
        let rest = &d[6..];
        if flag == 0.0 && rest.is_empty() {
            // saved before initialisation: nothing but the variables
            *self = Self::new();
            return Ok(());
        }
        // rebuild parameters and mode from the restored values, then the dynamic state
        let mut v = values.to_vec();
        let mut next = self.clone();
        next.initialize(t0, &mut v)?;
        if !(t0.is_finite() && period.is_finite() && period > 0.0) {
            return Err(format!(
                "controller state: t0 = {t0}, period = {period} (finite, period > 0)"
            ));
        }
        if !(last_tick >= -1.0 && last_tick.fract() == 0.0 && last_tick < 1e15) {
            return Err(format!(
                "controller state: last tick {last_tick} is not a whole number >= -1"
            ));
        }
        if last_eval_t.is_infinite()
            || !(last_sensor_t.is_finite() || last_sensor_t == f64::NEG_INFINITY)
        {
            return Err("controller state: evaluation or sensor time not finite".into());
        }
        match (flag, next.core.as_mut()) {
            (1.0, Some(core)) if rest.len() == CORE_STATE_LEN + CORE_TAIL => {
                let s: &[f64; CORE_STATE_LEN] =
                    rest[..CORE_STATE_LEN].try_into().expect("length checked");
                core.set_state(s)
                    .map_err(|e| format!("controller state: {e}"))?;
                let tail = &rest[CORE_STATE_LEN..];
                if tail
                    .iter()
                    .any(|x| !(x.is_finite() || *x == f64::NEG_INFINITY))
                {
                    return Err("controller state: sensor arrival times not finite".into());
                }
                next.last_imu_t = tail[0];
                next.last_lidar_t = tail[1];
                next.last_flow_t = tail[2];
            }
            _ => {
                return Err(format!(
                    "controller state: flag {flag} with {} numbers does not match this instance",
                    rest.len()
                ))
            }
        }
        next.t0 = t0;
        next.period = period;
        next.last_tick = last_tick as i64;
        next.last_eval_t = last_eval_t;
        next.last_sensor_t = last_sensor_t;
        *self = next;
        Ok(())
    }
}
