//! The tilt limit, soft and hard, as PX4's failure detector and ArduPilot's crash check
//! have it: a tilt beyond `max_tilt_deg` is a failsafe that keeps the motors on and flies a
//! level descent to a landing (the vehicle may recover from a gust or a knock); only a tilt
//! that stays beyond the limit for [`TILT_HARD_S`], or one beyond [`TILT_HARD_DEG`] (the
//! thrust no longer holds the vehicle up), stops the motors in the air.

use crate::position::{Failsafe, FailsafeConfig, FailsafeState};

/// How long the tilt may stay beyond `max_tilt_deg` before the motors stop (s): the level
/// descent did not bring it back, the vehicle is not flying (PX4's `FD_FAIL_R_TTRI` is
/// 0.3 s; ArduPilot's crash check 2 s).
pub const TILT_HARD_S: f64 = 1.0;
/// A tilt beyond this stops the motors at once (deg): the thrust points below the horizon.
pub const TILT_HARD_DEG: f64 = 90.0;

/// What a tick's tilt means.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum TiltVerdict {
    /// Within the limit, or in a descent already started.
    Fly,
    /// Beyond the soft limit for the first time: the level descent starts now.
    DescentStarted,
    /// Beyond the hard limit: motors off.
    Hard,
}

/// The tilt limit's state in a flight.
#[derive(Clone, Debug)]
pub(super) struct TiltGuard {
    /// The level descent and its landing (the position failsafe's kind of descent).
    pub(super) fs: Failsafe,
    /// Since when the tilt is beyond the soft limit, without a break.
    pub(super) over_since: Option<f64>,
}

impl TiltGuard {
    /// A guard whose descent has `config`'s rate and landed altitude.
    pub(super) fn new(config: FailsafeConfig) -> Self {
        Self {
            fs: Failsafe::new(config),
            over_since: None,
        }
    }

    /// A fresh guard for a new flight.
    pub(super) fn reset(&mut self) {
        *self = Self::new(self.fs.config);
    }

    /// Whether the level descent is on (or has landed).
    pub(super) fn descending(&self) -> bool {
        !matches!(self.fs.state(), FailsafeState::Tracking)
    }

    /// An armed tick at `t` with the estimated tilt (deg), altitude `z` (m) and heading
    /// `psi` (rad), against the soft limit `max_tilt_deg`.
    pub(super) fn check(
        &mut self,
        t: f64,
        tilt_deg: f64,
        max_tilt_deg: f64,
        z: f64,
        psi: f64,
    ) -> TiltVerdict {
        if tilt_deg <= max_tilt_deg {
            self.over_since = None;
            return TiltVerdict::Fly;
        }
        let since = *self.over_since.get_or_insert(t);
        if tilt_deg > TILT_HARD_DEG || t - since >= TILT_HARD_S {
            return TiltVerdict::Hard;
        }
        if self.descending() {
            return TiltVerdict::Fly;
        }
        // no fix to age: the descent starts now, level at the held heading, from z
        self.fs.update(t, None, z, psi);
        TiltVerdict::DescentStarted
    }
}
