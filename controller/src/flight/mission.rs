//! What position control flies: a waypoint path from the take-off point, then optionally a
//! figure-eight. Coordinates are relative to the take-off point and heading; the flight
//! binary reads a mission from TOML (`drone::mission`), the simulator and the FMU build one
//! from their scenario.

use crate::flat::{FlatOutput, PositionReference, ReferenceError, Waypoint, WaypointPath};

/// A checked mission: a waypoint path from the ground, then optionally a figure-eight.
#[derive(Clone, Debug, PartialEq)]
pub struct Mission {
    path: WaypointPath,
    figure: Option<PositionReference>,
    lands: bool,
}

impl Mission {
    /// A mission from a checked path, an optional figure-eight flown after it (relative to
    /// the path's last point) and whether it ends on the ground. A mission that lands has no
    /// figure-eight (it would never end).
    pub fn new(
        path: WaypointPath,
        figure: Option<PositionReference>,
        lands: bool,
    ) -> Result<Self, ReferenceError> {
        if lands && figure.is_some() {
            return Err(ReferenceError::Waypoint {
                index: path.points().len().saturating_sub(1),
                problem: "a mission that lands cannot end with a figure-eight",
            });
        }
        Ok(Self {
            path,
            figure,
            lands,
        })
    }

    /// The reference at `t` seconds after arming, relative to the take-off point.
    pub fn at(&self, t: f64) -> FlatOutput {
        let d = self.path.duration();
        match &self.figure {
            Some(f) if t >= d => f.at(t - d),
            _ => self.path.at(t),
        }
    }

    /// When the path ends (s after arming); a figure-eight goes on after it.
    pub fn path_duration(&self) -> f64 {
        self.path.duration()
    }

    /// Whether the mission ends on the ground (then the motors stop once landed).
    pub fn lands(&self) -> bool {
        self.lands
    }

    /// The path's waypoints.
    pub fn points(&self) -> &[Waypoint] {
        self.path.points()
    }

    /// The figure-eight flown after the path, if any.
    pub fn figure(&self) -> Option<&PositionReference> {
        self.figure.as_ref()
    }
}
