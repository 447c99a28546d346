//! The landed state a host reports (MAVLink's EXTENDED_SYS_STATE), from the core's ticks: a
//! pure state machine, the same wherever it runs.

use super::{Mode, PositionPhase, Tick};

/// Heights (m) of the estimate above which an armed vehicle is in the air, and below which,
/// once in the air, it is on its way down: the band keeps the lidar's noise at the boundary
/// from flickering the state.
pub const IN_AIR_ABOVE_M: f64 = 0.10;
/// See [`IN_AIR_ABOVE_M`].
pub const DOWN_BELOW_M: f64 = 0.05;

/// Where the vehicle is, as a ground station shows it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LandedState {
    /// A failsafe stopped the motors, perhaps in the air (the vehicle may be falling).
    Undefined,
    /// Disarmed, or landed with the motors stopped.
    OnGround,
    /// Armed, not yet above [`IN_AIR_ABOVE_M`].
    Takeoff,
    /// Flying.
    InAir,
    /// The landing mission's descent or the failsafe's, or down below [`DOWN_BELOW_M`] after
    /// having been up, until the motors stop.
    Landing,
}

/// The landed state, updated every tick: on the ground unless armed; armed, taking off until
/// the altitude estimate is above [`IN_AIR_ABOVE_M`], then in the air until it is below
/// [`DOWN_BELOW_M`] (in the air again above [`IN_AIR_ABOVE_M`]), landing after that; landing
/// too, at any height, in the landing mission's descent to the ground
/// ([`super::PositionTick::landing`]) and in the failsafe's descent; on the ground once the
/// motors stop after a landing or when disarmed, undefined when a failsafe stopped them.
#[derive(Clone, Copy, Debug, Default)]
pub struct LandedDetector {
    airborne: bool,
    been_up: bool,
}

impl LandedDetector {
    /// The state after `tick`.
    pub fn update(&mut self, tick: &Tick) -> LandedState {
        self.step(
            tick.mode,
            tick.position.map(|p| (p.phase, p.landing)),
            tick.z,
        )
    }

    /// [`LandedDetector::update`] from the mode, the position phase with the mission's landing
    /// flag (without position control, `None`) and the altitude estimate `z` (m).
    pub fn step(
        &mut self,
        mode: Mode,
        position: Option<(PositionPhase, bool)>,
        z: f64,
    ) -> LandedState {
        match mode {
            Mode::Armed => {}
            Mode::Failsafe(_) => {
                *self = Self::default();
                return LandedState::Undefined;
            }
            Mode::Disarmed | Mode::Landed => {
                *self = Self::default();
                return LandedState::OnGround;
            }
        }
        if z > IN_AIR_ABOVE_M {
            self.airborne = true;
            self.been_up = true;
        } else if z < DOWN_BELOW_M || z.is_nan() {
            self.airborne = false;
        }
        match (position, self.airborne, self.been_up) {
            (Some((PositionPhase::Descending, _) | (_, true)), _, _) => LandedState::Landing,
            (_, true, _) => LandedState::InAir,
            (_, false, true) => LandedState::Landing,
            (_, false, false) => LandedState::Takeoff,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_landed_state_does_not_flicker_at_the_boundary_and_tells_take_off_from_landing() {
        let mut s = LandedDetector::default();
        assert_eq!(s.step(Mode::Disarmed, None, 0.0), LandedState::OnGround);
        // armed on the ground, then a lidar noisy around 5-9 cm on the way up
        let mut seen = Vec::new();
        for k in 0..200 {
            let z = 0.07 + 0.02 * ((k as f64) * 1.7).sin();
            seen.push(s.step(Mode::Armed, Some((PositionPhase::Tracking, false)), z));
        }
        assert!(seen.iter().all(|l| *l == LandedState::Takeoff), "{seen:?}");
        assert_eq!(
            s.step(Mode::Armed, Some((PositionPhase::Tracking, false)), 0.11),
            LandedState::InAir
        );
        // back in the band: still in the air, however it jitters
        for k in 0..200 {
            let z = 0.075 + 0.024 * ((k as f64) * 2.3).sin();
            let l = s.step(Mode::Armed, Some((PositionPhase::Tracking, false)), z);
            assert_eq!(l, LandedState::InAir, "z = {z}");
        }
        // the landing mission's descent to the ground: landing at any height
        assert_eq!(
            s.step(Mode::Armed, Some((PositionPhase::Tracking, true)), 0.5),
            LandedState::Landing
        );
        // without it, down below the band after having been up: landing, not taking off again
        assert_eq!(
            s.step(Mode::Armed, Some((PositionPhase::Tracking, false)), 0.04),
            LandedState::Landing
        );
        assert_eq!(
            s.step(Mode::Armed, Some((PositionPhase::Tracking, false)), 0.08),
            LandedState::Landing
        );
        // a climb back above the band is in the air again
        assert_eq!(
            s.step(Mode::Armed, Some((PositionPhase::Tracking, false)), 0.12),
            LandedState::InAir
        );
        // a height that is not a number is not in the air
        s.step(Mode::Armed, None, 0.5);
        assert_eq!(s.step(Mode::Armed, None, f64::NAN), LandedState::Landing);
        // motors stopped by a failsafe, perhaps in the air: not said to be on the ground
        assert_eq!(
            s.step(Mode::Failsafe(crate::flight::Cause::ImuStale), None, 0.5),
            LandedState::Undefined
        );
        // the failsafe's descent is landing at any height; disarmed, on the ground and reset
        assert_eq!(
            s.step(Mode::Armed, Some((PositionPhase::Descending, false)), 2.0),
            LandedState::Landing
        );
        assert_eq!(
            s.step(
                Mode::Landed,
                Some((PositionPhase::FailsafeLanded, false)),
                0.0
            ),
            LandedState::OnGround
        );
        assert_eq!(
            s.step(Mode::Armed, Some((PositionPhase::Tracking, false)), 0.0),
            LandedState::Takeoff
        );
    }
}
