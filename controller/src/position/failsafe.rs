//! The position-source failsafe (P15 of `docs/position-control.md`): when the source falls
//! silent, a level descent on the paper's laws (eqs. 27 and 33), then motors off; latched.

use crate::altitude::AltitudeReference;
use crate::field::Field;
use crate::params::ParamError;
use crate::reference::Desired;
use crate::so3::{Euler, Vec3};

/// What to fly when the position source is lost (P15): level at the last heading, the
/// paper's altitude law (eq. 33) on a reference descending at `descent_rate` to the ground,
/// then motors off once the altitude estimate is below `landed_z`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(default, deny_unknown_fields)
)]
pub struct FailsafeConfig {
    /// A source silent for longer than this is lost (s).
    pub timeout_s: f64,
    /// Descent rate of the landing (m/s).
    pub descent_rate: f64,
    /// Below this altitude estimate the vehicle has landed: motors off (m), at most
    /// [`SAFE_CUT_HEIGHT_M`].
    pub landed_z: f64,
    /// A thrust demand beyond the position law's cap (`max_thrust_to_weight`) for longer
    /// than this is a thrust shortfall: reported, and the same descent starts (s).
    pub shortfall_s: f64,
}

/// The highest altitude estimate at which a landing may stop the motors (m): a cut from
/// higher is a drop (a free fall of 0.1 m lands at 1.4 m/s).
pub const SAFE_CUT_HEIGHT_M: f64 = 0.1;

impl Default for FailsafeConfig {
    fn default() -> Self {
        Self {
            timeout_s: 0.5,
            descent_rate: 0.3,
            landed_z: 0.05,
            shortfall_s: 0.5,
        }
    }
}

impl FailsafeConfig {
    /// The schema: name as in files, range, unit and meaning, in
    /// [`FailsafeConfig::values`] order.
    #[rustfmt::skip]
    pub const FIELDS: [Field; 4] = [
        Field::closed("timeout_s", 0.02, 10.0, "s", "A position source without an accepted fix for longer than this is lost: the failsafe lands"),
        Field::closed("descent_rate", 0.05, 2.0, "m/s", "Descent rate of the failsafe landing"),
        Field::closed("landed_z", 0.0, SAFE_CUT_HEIGHT_M, "m", "Below this altitude estimate the failsafe has landed: motors off (a cut from higher is a drop)"),
        Field::closed("shortfall_s", 0.1, 10.0, "s", "A thrust demand beyond the position law's cap for longer than this is a shortfall: the failsafe's descent, flown with the estimated hover thrust"),
    ];

    /// The values in [`FailsafeConfig::FIELDS`] order.
    pub fn values(&self) -> [f64; 4] {
        [
            self.timeout_s,
            self.descent_rate,
            self.landed_z,
            self.shortfall_s,
        ]
    }

    /// Checks each field against [`FailsafeConfig::FIELDS`].
    pub fn validate(&self) -> Result<(), ParamError> {
        crate::field::check_all(&Self::FIELDS, &self.values())
    }
}

/// Where the position failsafe is (P15).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FailsafeState {
    /// The source is fresh: position control.
    Tracking,
    /// The source was lost at `t0` at altitude `z0`: level descent at heading `psi`.
    Descending {
        /// When the loss was declared (s).
        t0: f64,
        /// Altitude estimate then (m).
        z0: f64,
        /// Heading held (rad).
        psi: f64,
    },
    /// On the ground after a failsafe descent: motors off until the pilot re-arms.
    Landed {
        /// When (s).
        t: f64,
    },
}

/// The position-source failsafe: a latched state machine (a lost source does not come back
/// mid-descent; the pilot re-arms).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Failsafe {
    /// Its configuration.
    pub config: FailsafeConfig,
    state: FailsafeState,
}

impl Failsafe {
    /// Tracking, with `config` (validate it first).
    pub fn new(config: FailsafeConfig) -> Self {
        Self {
            config,
            state: FailsafeState::Tracking,
        }
    }

    /// The current state.
    pub fn state(&self) -> FailsafeState {
        self.state
    }

    /// Restores a state (an FMU state save); its times, altitude and heading must be finite.
    pub fn restore(&mut self, state: FailsafeState) -> Result<(), &'static str> {
        let ok = match state {
            FailsafeState::Tracking => true,
            FailsafeState::Descending { t0, z0, psi } => {
                t0.is_finite() && z0.is_finite() && psi.is_finite()
            }
            FailsafeState::Landed { t } => t.is_finite(),
        };
        if !ok {
            return Err("failsafe state: a time, altitude or heading is not finite");
        }
        self.state = state;
        Ok(())
    }

    /// Advances the machine at time `t` with the age of the last accepted fix (`None`:
    /// never had one), the altitude estimate `z` and the current heading estimate `psi`.
    /// Returns the state after the update.
    pub fn update(&mut self, t: f64, fix_age: Option<f64>, z: f64, psi: f64) -> FailsafeState {
        match self.state {
            FailsafeState::Tracking => {
                let lost = fix_age.is_none_or(|a| a.is_nan() || a > self.config.timeout_s);
                if lost {
                    self.land(t, z, psi);
                }
            }
            FailsafeState::Descending { .. } => {
                if z.is_nan() || z <= self.config.landed_z {
                    self.state = FailsafeState::Landed { t };
                }
            }
            FailsafeState::Landed { .. } => {}
        }
        self.state
    }

    /// Starts the descent at `t` from altitude `z` at heading `psi` for a reason other than
    /// the source (a thrust shortfall); nothing changes unless tracking.
    pub fn land(&mut self, t: f64, z: f64, psi: f64) {
        if self.state == FailsafeState::Tracking {
            self.state = FailsafeState::Descending {
                t0: t,
                z0: if z.is_finite() { z } else { 0.0 },
                psi: if psi.is_finite() { psi } else { 0.0 },
            };
        }
    }

    /// The descent's reference at `t` (attitude and altitude laws, eq. 27 and eq. 33):
    /// level at the held heading, `z_d` falling at `descent_rate` from `z0` to 0. `None`
    /// unless descending.
    pub fn descent_reference(&self, t: f64) -> Option<Desired> {
        let FailsafeState::Descending { t0, z0, psi } = self.state else {
            return None;
        };
        let rate = self.config.descent_rate;
        let z_d = (z0 - rate * (t - t0)).max(0.0);
        let v_zd = if z_d > 0.0 { -rate } else { 0.0 };
        Some(Desired::from_euler(
            Euler::new(0.0, 0.0, psi),
            Vec3::zeros(),
            Vec3::zeros(),
            AltitudeReference {
                z_d,
                v_zd,
                a_zd: 0.0,
            },
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn failsafe_descends_level_then_lands_and_stays_latched() {
        let mut f = Failsafe::new(FailsafeConfig::default());
        FailsafeConfig::default().validate().unwrap();
        assert_eq!(f.update(1.0, Some(0.1), 0.6, 0.3), FailsafeState::Tracking);
        assert!(f.descent_reference(1.0).is_none());
        let s = f.update(2.0, Some(0.6), 0.6, 0.3);
        assert_eq!(
            s,
            FailsafeState::Descending {
                t0: 2.0,
                z0: 0.6,
                psi: 0.3
            }
        );
        let d = f.descent_reference(3.0).unwrap();
        assert!((d.altitude.z_d - 0.3).abs() < 1e-12 && d.altitude.v_zd == -0.3);
        assert_eq!(d.euler, Euler::new(0.0, 0.0, 0.3));
        assert_eq!(f.descent_reference(10.0).unwrap().altitude.z_d, 0.0);
        // a fresh fix does not bring position control back mid-descent
        assert!(matches!(
            f.update(3.5, Some(0.0), 0.2, 0.3),
            FailsafeState::Descending { .. }
        ));
        assert_eq!(
            f.update(4.5, Some(0.0), 0.04, 0.3),
            FailsafeState::Landed { t: 4.5 }
        );
        assert_eq!(
            f.update(9.0, Some(0.0), 0.6, 0.3),
            FailsafeState::Landed { t: 4.5 }
        );
        // never had a fix, or a NaN age: lost
        let mut g = Failsafe::new(FailsafeConfig::default());
        assert!(matches!(
            g.update(0.0, None, 0.0, 0.0),
            FailsafeState::Descending { .. }
        ));
        let mut h = Failsafe::new(FailsafeConfig::default());
        assert!(matches!(
            h.update(0.0, Some(f64::NAN), 0.0, 0.0),
            FailsafeState::Descending { .. }
        ));
        let c = FailsafeConfig {
            descent_rate: 0.0,
            ..Default::default()
        };
        assert_eq!(c.validate().unwrap_err().field, "descent_rate");
    }
}
