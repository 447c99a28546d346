//! What position control flies: a waypoint path from the take-off point, then optionally a
//! figure-eight. Coordinates are relative to the take-off point and heading; the flight
//! binary and the simulator read a mission file ([`file`], the one format), the simulator's
//! presets and the FMU build one from a reference.

use crate::flat::{FlatOutput, PositionReference, ReferenceError, Waypoint, WaypointPath};

/// A checked mission: a waypoint path from the ground, then optionally a figure-eight; or
/// one reference flown from arming (a simulator scenario, an FMU's built-in figure-eight).
#[derive(Clone, Debug, PartialEq)]
pub struct Mission {
    first: PositionReference,
    then: Option<PositionReference>,
    /// When `then` takes over, and when a landing mission's path ends (s after arming).
    switch_at: f64,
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
            switch_at: path.duration(),
            first: PositionReference::Waypoints(path),
            then: figure,
            lands,
        })
    }

    /// `reference` flown from arming, relative to the take-off point and heading; it never
    /// lands by itself. The caller checks it (`PositionReference::validate`).
    pub fn from_reference(reference: PositionReference) -> Self {
        Self {
            first: reference,
            then: None,
            switch_at: f64::INFINITY,
            lands: false,
        }
    }

    /// The reference at `t` seconds after arming, relative to the take-off point.
    pub fn at(&self, t: f64) -> FlatOutput {
        match &self.then {
            Some(f) if t >= self.switch_at => f.at(t - self.switch_at),
            _ => self.first.at(t),
        }
    }

    /// When the path ends (s after arming); a figure-eight goes on after it.
    pub fn path_duration(&self) -> f64 {
        self.switch_at
    }

    /// Whether the mission ends on the ground (then the motors stop once landed).
    pub fn lands(&self) -> bool {
        self.lands
    }

    /// When a landing mission's descent to the ground (its last leg) starts (s after
    /// arming); `None` for a mission that does not land.
    pub fn landing_from(&self) -> Option<f64> {
        let last = self.points().last()?;
        self.lands.then_some(self.switch_at - last.time - last.hold)
    }

    /// The path's waypoints (none for a mission from a plain reference).
    pub fn points(&self) -> &[Waypoint] {
        match &self.first {
            PositionReference::Waypoints(w) => w.points(),
            _ => &[],
        }
    }

    /// The reference flown first (the waypoint path, or the plain reference).
    pub fn first(&self) -> &PositionReference {
        &self.first
    }

    /// The figure-eight flown after the path, if any.
    pub fn figure(&self) -> Option<&PositionReference> {
        self.then.as_ref()
    }
}

#[cfg(feature = "std")]
pub mod file;
