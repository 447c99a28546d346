//! Mission files for position control: take-off to an altitude, hold, waypoints, land, or
//! a figure-eight, from a small TOML text (docs/position-flight.md). The one mission format:
//! the flight binary (`drone::mission`), the native simulator (`bicopter-sim waypoints
//! FILE`) and the SIL read it; the host reads the file, this parses and checks it.
//!
//! Coordinates are relative to the take-off point: `x` and `y` (m, NWU world axes) from
//! where the vehicle stood when it armed, `z` (m) above the ground; `psi_deg` relative to
//! the heading at arming. Two forms:
//!
//! - a `[mission]` table that expands into a waypoint path: the take-off point on the
//!   ground, a climb to `takeoff_z` over `takeoff_time`, a `hold`, then the `[[waypoint]]`s
//!   (if any), then a descent to the ground below the last one over `land_time` (unless
//!   `land = false`); optionally a `[figure_eight]` flown from the last point to the end of
//!   the flight (then `land = false`);
//! - `[[waypoint]]`s alone (the format of [`crate::flat::Waypoint`]), which must start on
//!   the ground at the take-off point, `x = [0, 0, 0]`.
//!
//! Every number is checked finite and in range ([`FIELDS`]), and the path against the
//! position law's limits (horizontal peak acceleration below `g tan(tilt_max)`, vertical
//! within the thrust limits) before anything moves.

use super::Mission;
use crate::field::Field;
use crate::flat::{
    PositionReference, ReferenceError, Waypoint, WaypointPath, MAX_WAYPOINTS,
    SMOOTHSTEP9_PEAK_ACCEL,
};
use crate::position::PositionGains;
use crate::so3::Vec3;
use serde::Deserialize;
use std::format;
use std::string::{String, ToString};
use std::vec::Vec;

/// Largest mission file (bytes): 64 waypoints take a few kB.
pub const MAX_FILE_BYTES: usize = 1 << 20;

/// Highest altitude of a waypoint (m): within the TFmini-S's 12 m.
pub const MAX_ALTITUDE_M: f64 = 10.0;
/// Lowest altitude of an airborne waypoint (m).
pub const MIN_ALTITUDE_M: f64 = 0.1;

/// The schema of a mission file's numbers (a waypoint's `z` by the row `[[waypoint]] z`;
/// without a `[mission]` table a waypoint may stand on the ground, `z` from 0).
#[rustfmt::skip]
pub const FIELDS: [Field; 7] = [
    Field::closed("[mission] takeoff_z", MIN_ALTITUDE_M, MAX_ALTITUDE_M, "m", "Altitude of the take-off point, above the ground"),
    Field::closed("[mission] takeoff_time", 0.5, 600.0, "s", "Duration of the climb"),
    Field::closed("[mission] hold", 0.0, 1e4, "s", "Hold at the take-off point"),
    Field::closed("[mission] land_time", 0.5, 600.0, "s", "Duration of the descent to the ground below the last point"),
    Field::closed("[[waypoint]] z", MIN_ALTITUDE_M, MAX_ALTITUDE_M, "m", "Altitude of an airborne waypoint"),
    Field::closed("[figure_eight] a_x", 0.0, 100.0, "m", "Half extent of the figure-eight along x"),
    Field::closed("[figure_eight] a_y", 0.0, 100.0, "m", "Half extent of the figure-eight along y"),
];

/// Why a mission text was refused: what and where, as the file names it.
#[derive(Clone, Debug, PartialEq)]
pub struct MissionFileError(pub String);

impl core::fmt::Display for MissionFileError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(&self.0)
    }
}

impl core::error::Error for MissionFileError {}

macro_rules! bail {
    ($($t:tt)*) => { return Err(MissionFileError(format!($($t)*))) };
}

/// `v` against the row `name` of [`FIELDS`]; the error names the row.
fn range(name: &str, v: f64) -> Result<(), MissionFileError> {
    let f = crate::field::row(&FIELDS, name);
    f.check(v).map_err(|e| {
        let (section, key) = f.name.split_once(' ').unwrap_or(("", f.name));
        MissionFileError(format!("{section} `{key}` = {v:?} {}", e.range))
    })
}

/// A waypoint's altitude `z` (from `lo`, the ground for a plain waypoint list).
fn altitude(i: usize, v: f64, lo: f64) -> Result<(), MissionFileError> {
    let f = Field {
        lo,
        ..*crate::field::row(&FIELDS, "[[waypoint]] z")
    };
    f.check(v)
        .map_err(|e| MissionFileError(format!("[[waypoint]] {i}: `z` = {v:?} {}", e.range)))
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    mission: Option<Table>,
    #[serde(default)]
    waypoint: Vec<Waypoint>,
    figure_eight: Option<Figure>,
}

fn default_phase() -> f64 {
    4.0
}

fn yes() -> bool {
    true
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Table {
    takeoff_z: f64,
    #[serde(default = "default_phase")]
    takeoff_time: f64,
    #[serde(default)]
    hold: f64,
    #[serde(default = "yes")]
    land: bool,
    #[serde(default = "default_phase")]
    land_time: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Figure {
    a_x: f64,
    a_y: f64,
    #[serde(default = "ten")]
    period: f64,
    #[serde(default = "ten")]
    ramp: f64,
}

fn ten() -> f64 {
    10.0
}

/// What a mission file calls point `index` (0-based) of the path it expands to: with a
/// `[mission]` table the path is the ground, the take-off point, the file's waypoints, then
/// the landing; without one it is the file's waypoints.
fn point_name(index: usize, mission: bool, waypoints: usize) -> String {
    match (mission, index) {
        (false, i) => format!("[[waypoint]] {}", i + 1),
        (true, 0) => "the start on the ground".to_string(),
        (true, 1) => "the take-off point ([mission] takeoff_z, takeoff_time, hold)".to_string(),
        (true, i) if i < 2 + waypoints => format!("[[waypoint]] {}", i - 1),
        (true, _) => "the landing ([mission] land_time)".to_string(),
    }
}

/// Parses and checks a mission against gravity `g` and the position law's limits.
pub fn from_toml_str(
    text: &str,
    g: f64,
    gains: &PositionGains,
) -> Result<Mission, MissionFileError> {
    if text.len() > MAX_FILE_BYTES {
        bail!(
            "{} bytes: a mission file holds at most {MAX_WAYPOINTS} waypoints, far below {MAX_FILE_BYTES} bytes",
            text.len()
        );
    }
    let f: File = toml::from_str(text).map_err(|e| MissionFileError(e.to_string()))?;
    // a [mission] table adds the start, the take-off point and the landing to the path
    let most = MAX_WAYPOINTS - if f.mission.is_some() { 3 } else { 0 };
    if f.waypoint.len() > most {
        bail!(
            "{} [[waypoint]] tables: at most {most}{}",
            f.waypoint.len(),
            if f.mission.is_some() {
                " with a [mission] table (which adds the start, the take-off and the landing)"
            } else {
                ""
            }
        );
    }
    let mut points = Vec::new();
    let mut lands = false;
    match &f.mission {
        Some(m) => {
            range("[mission] takeoff_z", m.takeoff_z)?;
            range("[mission] takeoff_time", m.takeoff_time)?;
            range("[mission] hold", m.hold)?;
            range("[mission] land_time", m.land_time)?;
            points.push(Waypoint::default());
            points.push(Waypoint {
                x: [0.0, 0.0, m.takeoff_z],
                psi_deg: 0.0,
                time: m.takeoff_time,
                hold: m.hold,
            });
            for (i, w) in f.waypoint.iter().enumerate() {
                altitude(i + 1, w.x[2], MIN_ALTITUDE_M)?;
                points.push(*w);
            }
            if m.land {
                if f.figure_eight.is_some() {
                    bail!("[figure_eight] is flown to the end of the flight: set [mission] land = false");
                }
                let last = *points.last().unwrap_or(&Waypoint::default());
                points.push(Waypoint {
                    x: [last.x[0], last.x[1], 0.0],
                    psi_deg: last.psi_deg,
                    time: m.land_time,
                    hold: 0.0,
                });
                lands = true;
            }
        }
        None => {
            let Some(first) = f.waypoint.first() else {
                bail!("no [mission] table and no [[waypoint]]: nothing to fly");
            };
            if first.x != [0.0, 0.0, 0.0] {
                bail!(
                        "[[waypoint]] 1: x = {:?}: without a [mission] table the path must start on the ground at the take-off point, x = [0, 0, 0]",
                        first.x
                    );
            }
            for (i, w) in f.waypoint.iter().enumerate().skip(1) {
                altitude(i + 1, w.x[2], 0.0)?;
            }
            lands = f.waypoint.len() > 1 && f.waypoint.last().is_some_and(|w| w.x[2] == 0.0);
            points.extend_from_slice(&f.waypoint);
        }
    }
    // a problem of point `index` of the expanded path, named as the file names it
    let name = |index: usize| point_name(index, f.mission.is_some(), f.waypoint.len());
    let named = |e: ReferenceError| match e {
        ReferenceError::Waypoint { index, problem } => format!("{}: {problem}", name(index)),
        e => e.to_string(),
    };
    let path = WaypointPath::new(&points).map_err(|e| MissionFileError(named(e)))?;
    PositionReference::Waypoints(path.clone())
        .validate(g, gains.tilt_max)
        .map_err(|e| MissionFileError(format!("infeasible path: {}", named(e))))?;
    // the vertical acceleration of each segment within the thrust limits of (P12)
    let up = (gains.max_thrust_to_weight - 1.0) * g;
    let down = (1.0 - gains.min_thrust_to_weight) * g;
    for (i, w) in path.points().windows(2).enumerate() {
        let a = crate::math::abs(w[1].x[2] - w[0].x[2]) * SMOOTHSTEP9_PEAK_ACCEL
            / (w[1].time * w[1].time);
        let lim = up.min(down);
        if a > lim {
            bail!(
                    "infeasible path: the segment to {} (z = {} m in {} s) peaks at {a:.2} m/s^2 vertically, beyond the thrust limits' {lim:.2} m/s^2; give it more time",
                    name(i + 1),
                    w[1].x[2],
                    w[1].time
                );
        }
    }
    let figure = match &f.figure_eight {
        None => None,
        Some(fe) => {
            range("[figure_eight] a_x", fe.a_x)?;
            range("[figure_eight] a_y", fe.a_y)?;
            let last = path.points()[path.points().len() - 1];
            if last.x[2] < MIN_ALTITUDE_M {
                bail!("[figure_eight] needs to start in the air (the path ends on the ground)");
            }
            let r = PositionReference::FigureEight {
                center: Vec3::from(last.x),
                a_x: fe.a_x,
                a_y: fe.a_y,
                period: fe.period,
                ramp: fe.ramp,
                psi: last.psi_deg.to_radians(),
            };
            r.validate(g, gains.tilt_max)
                .map_err(|e| MissionFileError(format!("[figure_eight] {e}")))?;
            Some(r)
        }
    };
    Mission::new(path, figure, lands).map_err(|e| MissionFileError(e.to_string()))
}

/// Why a mission file cannot be read.
#[derive(Debug)]
pub enum LoadError {
    /// The file cannot be read.
    Read {
        /// The file.
        path: std::path::PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The file is larger than a mission file can be ([`MAX_FILE_BYTES`]): refused before it
    /// is read.
    TooLarge {
        /// The file.
        path: std::path::PathBuf,
        /// Its size.
        bytes: u64,
    },
    /// The file's mission is refused; the error names the field or the waypoint.
    Invalid {
        /// The file.
        path: std::path::PathBuf,
        /// Why.
        source: MissionFileError,
    },
}

impl core::fmt::Display for LoadError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            LoadError::Read { path, source } => {
                write!(f, "cannot read mission {}: {source}", path.display())
            }
            LoadError::TooLarge { path, bytes } => write!(
                f,
                "mission {}: {bytes} bytes, more than a mission file's {MAX_FILE_BYTES} (at most {MAX_WAYPOINTS} waypoints)",
                path.display()
            ),
            LoadError::Invalid { path, source } => {
                write!(f, "in mission {}: {source}", path.display())
            }
        }
    }
}

/// The message names the cause itself (no `source()`, so that a chain prints it once).
impl core::error::Error for LoadError {}

/// Reads and checks the mission file `path` against gravity `g` and the position law's
/// limits (the flight binary's, the SIL's and the simulator's one reader). A file larger
/// than [`MAX_FILE_BYTES`] is refused before it is read.
pub fn load(path: &std::path::Path, g: f64, gains: &PositionGains) -> Result<Mission, LoadError> {
    let read = |source| LoadError::Read {
        path: path.to_path_buf(),
        source,
    };
    let bytes = std::fs::metadata(path).map_err(read)?.len();
    if bytes > MAX_FILE_BYTES as u64 {
        return Err(LoadError::TooLarge {
            path: path.to_path_buf(),
            bytes,
        });
    }
    let text = std::fs::read_to_string(path).map_err(read)?;
    from_toml_str(&text, g, gains).map_err(|source| LoadError::Invalid {
        path: path.to_path_buf(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::string::String;

    const G: f64 = 9.8;

    fn load(text: &str) -> Result<Mission, MissionFileError> {
        from_toml_str(text, G, &PositionGains::default())
    }

    #[test]
    fn a_mission_table_expands_to_take_off_hold_waypoints_land() {
        let m = load(
            "[mission]\ntakeoff_z = 0.6\ntakeoff_time = 4\nhold = 10\nland_time = 5\n\n[[waypoint]]\nx = [1.0, 0.0, 0.6]\ntime = 4\nhold = 2\n",
        )
        .unwrap();
        assert_eq!(m.points().len(), 4);
        assert!(m.lands());
        assert_eq!(m.path_duration(), 4.0 + 10.0 + 4.0 + 2.0 + 5.0);
        assert_eq!(m.at(0.0).x, Vec3::zeros());
        assert!((m.at(10.0).x - Vec3::new(0.0, 0.0, 0.6)).norm() < 1e-12);
        assert!((m.at(19.0).x - Vec3::new(1.0, 0.0, 0.6)).norm() < 1e-12);
        assert!((m.at(100.0).x - Vec3::new(1.0, 0.0, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn a_figure_eight_follows_the_hold_and_starts_at_rest() {
        let m = load("[mission]\ntakeoff_z = 0.6\nhold = 5\nland = false\n\n[figure_eight]\na_x = 1.0\na_y = 0.5\n").unwrap();
        assert!(!m.lands());
        let d = m.path_duration();
        let a = m.at(d - 1e-9);
        let b = m.at(d + 1e-9);
        assert!((a.x - b.x).norm() < 1e-9 && b.v.norm() < 1e-9);
        assert!((m.at(d + 25.0).x - Vec3::new(0.0, 0.0, 0.6)).norm() < 2.0);
    }

    #[test]
    fn bad_missions_name_the_field() {
        for (text, want) in [
            ("[mission]\ntakeoff_z = 30", "[mission] `takeoff_z`"),
            ("[mission]\ntakeoff_z = nan", "[mission] `takeoff_z`"),
            ("[mission]\ntakeoff_z = 0.6\nhold = -1", "[mission] `hold`"),
            ("[mission]\ntakeoff_z = 0.6\ntakeoff_time = 0.1", "takeoff_time"),
            ("[mission]\ntakeoff_z = 0.6\naltitude = 1", "unknown field"),
            (
                "[mission]\ntakeoff_z = 0.6\n[[waypoint]]\nx = [20.0, 0.0, 0.6]\ntime = 2\n",
                "infeasible",
            ),
            (
                "[mission]\ntakeoff_z = 0.6\n[[waypoint]]\nx = [1.0, 0.0, 0.0]\ntime = 5\n",
                "[[waypoint]] 1: `z`",
            ),
            ("[mission]\ntakeoff_z = 5\ntakeoff_time = 1", "vertically"),
            (
                "[mission]\ntakeoff_z = 0.6\n[figure_eight]\na_x = 1\na_y = 0.5\n",
                "land = false",
            ),
            (
                "[mission]\ntakeoff_z = 0.6\nland = false\n[figure_eight]\na_x = 10\na_y = 5\nperiod = 2\nramp = 2\n",
                "[figure_eight]",
            ),
            ("[[waypoint]]\nx = [1.0, 0.0, 0.0]\n", "take-off point"),
            ("", "nothing to fly"),
        ] {
            let e = format!("{}", load(text).unwrap_err());
            assert!(e.contains(want), "{text:?}: {e}");
        }
    }

    #[test]
    fn problems_name_the_file_s_own_waypoint_and_read_short_numbers() {
        // the file's first [[waypoint]] is waypoint 1, with or without a [mission] table
        // (which puts the start and the take-off point before it in the path)
        let e = format!(
            "{:#}",
            load("[mission]\ntakeoff_z = 0.6\n[[waypoint]]\nx = [1.0, 0.0, 0.6]\ntime = 0.01\n")
                .unwrap_err()
        );
        assert!(e.contains("[[waypoint]] 1: time"), "{e}");
        let e = format!(
            "{:#}",
            load("[[waypoint]]\nx = [0.0, 0.0, 0.0]\n[[waypoint]]\nx = [0.0, 0.0, 0.5]\ntime = 0.01\n")
                .unwrap_err()
        );
        assert!(e.contains("[[waypoint]] 2: time"), "{e}");
        let e = format!(
            "{:#}",
            load("[mission]\ntakeoff_z = 0.6\n[[waypoint]]\nx = [3.0, 0.0, 0.6]\ntime = 0.5\n")
                .unwrap_err()
        );
        assert!(e.contains("infeasible"), "{e}");
        // a tiny value reads as 1e-300, not as 300 digits
        let e = format!("{}", load("[mission]\ntakeoff_z = 1e-300\n").unwrap_err());
        assert!(e.contains("1e-300") && e.len() < 200, "{e}");
    }

    #[test]
    fn a_file_too_large_or_with_too_many_waypoints_is_refused_before_it_is_parsed() {
        let big = "#".repeat(MAX_FILE_BYTES + 1);
        let e = format!("{}", load(&big).unwrap_err());
        assert!(e.contains("at most 64 waypoints"), "{e}");
        let many: String = (0..62)
            .map(|k| format!("[[waypoint]]\nx = [{}.0, 0.0, 0.6]\ntime = 5\n", k % 2))
            .collect();
        let e = format!(
            "{:#}",
            load(&format!("[mission]\ntakeoff_z = 0.6\n{many}")).unwrap_err()
        );
        assert!(e.contains("62 [[waypoint]] tables: at most 61"), "{e}");
    }

    #[test]
    fn a_plain_waypoint_list_from_the_ground_is_a_mission() {
        let m = load(
            "[[waypoint]]\nx = [0.0, 0.0, 0.0]\n[[waypoint]]\nx = [0.0, 0.0, 0.5]\ntime = 4\nhold = 3\n[[waypoint]]\nx = [0.0, 0.0, 0.0]\ntime = 4\n",
        )
        .unwrap();
        assert!(m.lands());
        assert_eq!(m.path_duration(), 11.0);
    }
}
