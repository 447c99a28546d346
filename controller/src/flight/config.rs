//! The flight core's settings: the vehicle, the estimator, the health limits of arming and
//! the failsafes, and position control. Hosts build one from their own configuration (the
//! flight binary's TOML, a simulator scenario, FMU parameters); [`CoreConfig::validate`] checks
//! the fields that interact, so that a core is never built from settings it cannot fly.

use super::mission::Mission;
use crate::control::AttitudeLaw;
use crate::estimation::filter::EstimatorConfig;
use crate::estimation::position::PositionFilterConfig;
use crate::field::Field;
use crate::flat::ShapingConfig;
use crate::math::abs;
use crate::params::{check, ParamError, Params};
use crate::position::{FailsafeConfig, PositionGains};
use crate::reference::Trajectory;

const DEG: f64 = 180.0 / core::f64::consts::PI;

/// Health limits of arming and of the latched failsafes (the flight configuration's
/// `[failsafe]`).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(default, deny_unknown_fields)
)]
pub struct HealthConfig {
    /// A sensor or the board heartbeat older than this is stale (s), in [0.01, 1].
    pub stale_s: f64,
    /// Roll or pitch beyond this starts the tilt failsafe's level descent (deg), in [1, 90];
    /// beyond it for 1 s, the motors stop ([`super::tilt`]).
    pub max_tilt_deg: f64,
    /// Arming needs roll and pitch within this (deg), in [1, 45].
    pub arm_max_tilt_deg: f64,
}

impl Default for HealthConfig {
    fn default() -> Self {
        Self {
            stale_s: 0.1,
            max_tilt_deg: 45.0,
            arm_max_tilt_deg: 10.0,
        }
    }
}

/// Where the horizontal position comes from, and what the core needs to read it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Source {
    /// A down-looking optical-flow + range module (MSP v2).
    Flow {
        /// Its output rate (Hz), in [1, 400]: the interval the raw motion is accumulated over.
        rate_hz: f64,
        /// Raw motion counts per degree of flow (INAV's `opflow_scale`), in [0.1, 1000].
        counts_per_deg: f64,
    },
    /// Motion capture.
    Mocap {
        /// Capture-to-arrival latency (s), in [0, 0.5]: a pose is dated this much before
        /// its arrival (E4).
        latency_s: f64,
    },
}

/// Position control: the source, the mission, the filter, the law and the source failsafe.
#[derive(Clone, Debug, PartialEq)]
pub struct PositionConfig {
    /// The source.
    pub source: Source,
    /// What to fly, relative to the take-off point and heading.
    pub mission: Mission,
    /// The position filter's noise figures.
    pub filter: PositionFilterConfig,
    /// The position law's gains and limits.
    pub gains: PositionGains,
    /// The source-loss failsafe and the thrust shortfall.
    pub failsafe: FailsafeConfig,
    /// Setpoint shaping (P17): steps, jumps of a host's setpoint and heading changes
    /// become segments smooth to snap within the vehicle's limits.
    pub shaping: ShapingConfig,
    /// Tell the attitude estimator the vehicle's acceleration while tracking (E7): the
    /// estimated velocity's change while the fix is fresh, else the reference's.
    pub acc_compensation: bool,
    /// Where the vehicle stands when the flow module's filter starts, on the ground (m,
    /// world), each within 1e4 m; the flight binary starts at the origin. (Motion capture
    /// starts at its first pose.)
    pub start_xy: [f64; 2],
}

/// Everything the flight core needs.
#[derive(Clone, Debug, PartialEq)]
pub struct CoreConfig {
    /// Vehicle parameters, gains and limits (paper names).
    pub vehicle: Params,
    /// The attitude estimator and its pre-arm calibration.
    pub estimator: EstimatorConfig,
    /// Arming and failsafe limits.
    pub health: HealthConfig,
    /// The attitude law (the position law feeds it too).
    pub law: AttitudeLaw,
    /// Without position control: the reference, its time counted from arming. A hover
    /// holds the heading of the arming instant (its `psi_d` is ignored); its altitude, and
    /// every altitude of a reference, in [0, 12) m (the lidar's range).
    pub reference: Trajectory,
    /// Range the lidar reads on the ground, subtracted (m), in [0, 1].
    pub lidar_offset_m: f64,
    /// Position control (`None`: the paper's attitude and altitude hover).
    pub position: Option<PositionConfig>,
}

impl Default for CoreConfig {
    fn default() -> Self {
        Self {
            vehicle: Params::PAPER,
            estimator: EstimatorConfig::default(),
            health: HealthConfig::default(),
            law: AttitudeLaw::Geometric,
            reference: Trajectory::Hover {
                z_d: 0.6,
                psi_d: 0.0,
            },
            lidar_offset_m: 0.0,
            position: None,
        }
    }
}

/// How far the tilt failsafe's limit must stand above the largest tilt the reference or the
/// position law may command (deg): the tracking error on top of it must not stop the motors.
pub const TILT_MARGIN_DEG: f64 = 10.0;

impl CoreConfig {
    /// The largest tilt (deg) the flight may command: the position law's `tilt_max` with a
    /// position source, else the attitude reference's (the paper's amplitude, a step's
    /// roll or pitch, 0 for a hover).
    pub fn commanded_tilt_deg(&self) -> f64 {
        match (&self.position, self.reference) {
            (Some(p), _) => p.gains.tilt_max * DEG,
            (None, Trajectory::Paper(t)) => abs(t.amplitude) * DEG,
            (None, Trajectory::Step { euler, .. }) => abs(euler.phi).max(abs(euler.theta)) * DEG,
            (None, Trajectory::Hover { .. }) => 0.0,
        }
    }

    /// The settings that are each in range but must also agree, so that no combination
    /// stops the motors in the air or makes every flight a failsafe.
    fn validate_together(&self) -> Result<(), ParamError> {
        let h = &self.health;
        check(
            h.stale_s >= 3.0 * self.vehicle.control_period(),
            "stale_s",
            h.stale_s,
            "must be at least 3 control periods: a sensor read once a tick would count as stale and stop the motors",
        )?;
        check(
            h.arm_max_tilt_deg <= h.max_tilt_deg,
            "arm_max_tilt_deg",
            h.arm_max_tilt_deg,
            "must not exceed max_tilt_deg: the vehicle would arm at a tilt that is a failsafe",
        )?;
        check(
            h.max_tilt_deg >= self.commanded_tilt_deg() + TILT_MARGIN_DEG,
            "max_tilt_deg",
            h.max_tilt_deg,
            "must be at least 10 deg above the largest tilt the flight commands (the position law's tilt_max, or the attitude reference's): every flight would end in the tilt failsafe",
        )?;
        let Some(p) = &self.position else {
            return Ok(());
        };
        match p.source {
            Source::Flow { rate_hz, .. } => check(
                p.failsafe.timeout_s * rate_hz >= 3.0,
                "timeout_s",
                p.failsafe.timeout_s,
                "must cover 3 flow frames (3 / flow_rate_hz): the source would be lost between frames",
            ),
            Source::Mocap { latency_s } => check(
                latency_s < 0.8 * p.failsafe.timeout_s,
                "mocap_latency_s",
                latency_s,
                "must be below 0.8 timeout_s: every pose would arrive as good as lost",
            ),
        }
    }

    /// The schema of the core's own settings (the health limits, the reference's
    /// altitude, the lidar and the position source): name, range, unit and meaning. The
    /// sets inside it have their own tables.
    #[rustfmt::skip]
    pub const FIELDS: [Field; 10] = [
        Field::closed("stale_s", 0.01, 1.0, "s", "A sensor or the board heartbeat older than this is stale: no arming, or the failsafe"),
        Field::closed("max_tilt_deg", 1.0, 90.0, "deg", "Beyond this roll or pitch the tilt failsafe flies a level descent to a landing (motors off if the tilt stays beyond it for 1 s, or passes 90 deg); at least 10 deg above the largest commanded tilt"),
        Field::closed("arm_max_tilt_deg", 1.0, 45.0, "deg", "Arming needs roll and pitch within this, at most max_tilt_deg"),
        Field { hi_open: true, ..Field::closed("z_d", 0.0, 12.0, "m", "Altitude of the attitude reference (the lidar's range)") },
        Field::closed("lidar_offset_m", 0.0, 1.0, "m", "Range the lidar reads on the ground, subtracted"),
        Field::closed("start_x", -1e4, 1e4, "m", "x where the vehicle stands when the flow module's filter starts"),
        Field::closed("start_y", -1e4, 1e4, "m", "y where the vehicle stands when the flow module's filter starts"),
        Field::closed("flow_rate_hz", 1.0, 400.0, "Hz", "The flow module's output rate: the interval its raw motion is accumulated over"),
        Field::closed("flow_counts_per_deg", 0.1, 1000.0, "", "The flow module's raw motion counts per degree of flow (INAV's opflow_scale)"),
        Field::closed("mocap_latency_s", 0.0, 0.5, "s", "Capture-to-arrival latency: a pose is dated this much before its arrival"),
    ];

    /// Checks every field the core reads, each against its table and against the fields it
    /// interacts with. Errors name the field as the core calls it; hosts map the names to
    /// their own (a TOML section, an FMU variable).
    pub fn validate(&self) -> Result<(), ParamError> {
        self.validate_ranges()?;
        self.validate_together()
    }

    /// Each field against its table only (the ideal core's check: without sensors its
    /// health limits and source settings are not read, so they need not agree).
    pub(super) fn validate_ranges(&self) -> Result<(), ParamError> {
        let at = |name: &str, v: f64| crate::field::row(&Self::FIELDS, name).check(v);
        self.vehicle.validate()?;
        let h = &self.health;
        at("stale_s", h.stale_s)?;
        at("max_tilt_deg", h.max_tilt_deg)?;
        at("arm_max_tilt_deg", h.arm_max_tilt_deg)?;
        let z_d = match self.reference {
            Trajectory::Paper(p) => p.z_d,
            Trajectory::Hover { z_d, .. } | Trajectory::Step { z_d, .. } => z_d,
        };
        at("z_d", z_d)?;
        at("lidar_offset_m", self.lidar_offset_m)?;
        if let Some(p) = &self.position {
            at("start_x", p.start_xy[0])?;
            at("start_y", p.start_xy[1])?;
            p.gains.validate(&self.vehicle)?;
            p.failsafe.validate()?;
            p.shaping.validate()?;
            match p.source {
                Source::Flow {
                    rate_hz,
                    counts_per_deg,
                } => {
                    at("flow_rate_hz", rate_hz)?;
                    at("flow_counts_per_deg", counts_per_deg)?;
                }
                Source::Mocap { latency_s } => at("mocap_latency_s", latency_s)?,
            }
        }
        Ok(())
    }
}
