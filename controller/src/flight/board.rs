//! What the flight board makes of a command: thrust as a whole-microsecond ESC pulse through
//! the thrust stand's calibration table, tilt as a whole AX-12A position unit, and back. The
//! flight binary encodes its commands with it, the SIL's board decodes them with it, and the
//! native loop and the plant FMU pass their commands through it ([`BoardMap::through`]), so
//! every simulator flies the quantised command the drone's actuators receive.

use super::Command;
use crate::allocation::Actuators;

/// Rows an ESC table may have.
pub const ESC_ROWS: (usize, usize) = (2, 64);
/// The thrusts a table row may have (N).
pub const ESC_THRUST_N: (f64, f64) = (0.0, 1000.0);
/// The pulses a table row and the stop pulse may have (us).
pub const ESC_PULSE_US: (f64, f64) = (500.0, 2500.0);
/// Units per radian of the AX-12A (1023 units over 300 deg).
pub const UNITS_PER_RAD: f64 = 1023.0 / 300.0 * 180.0 / core::f64::consts::PI;

/// Why an ESC table was refused (rows count from 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EscError {
    /// Not [`ESC_ROWS`] rows.
    Rows(usize),
    /// A row's thrust is not finite or outside [`ESC_THRUST_N`].
    Thrust {
        /// The row.
        row: usize,
        /// Its thrust (N).
        value: f64,
    },
    /// A row's pulse is not finite or outside [`ESC_PULSE_US`].
    Pulse {
        /// The row.
        row: usize,
        /// Its pulse (us).
        value: f64,
    },
    /// A row's thrust or pulse does not increase on the row before.
    NotIncreasing {
        /// The row.
        row: usize,
        /// The row before it.
        before: [f64; 2],
        /// It.
        this: [f64; 2],
    },
    /// The stop pulse is outside [`ESC_PULSE_US`].
    Stop(u16),
    /// The stop pulse is above the table's first pulse (it would spin the motors).
    StopAboveTable {
        /// The stop pulse (us).
        stop: u16,
        /// The table's first pulse (us).
        first: f64,
    },
}

impl core::fmt::Display for EscError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let (lo, hi) = ESC_PULSE_US;
        match *self {
            EscError::Rows(n) => write!(
                f,
                "table needs {} to {} [thrust_N, pulse_us] pairs, not {n}",
                ESC_ROWS.0, ESC_ROWS.1
            ),
            EscError::Thrust { row, value } => write!(
                f,
                "table row {row}: thrust {value:?} N must be finite and in [{}, {}]",
                ESC_THRUST_N.0, ESC_THRUST_N.1
            ),
            EscError::Pulse { row, value } => write!(
                f,
                "table row {row}: pulse {value:?} us must be finite and in [{lo}, {hi}]"
            ),
            EscError::NotIncreasing { row, before, this } => write!(
                f,
                "table row {row}: thrust and pulse must both increase ({before:?} -> {this:?})"
            ),
            EscError::Stop(us) => write!(f, "stop_us = {us} must be in [{lo}, {hi}]"),
            EscError::StopAboveTable { stop, first } => {
                write!(f, "stop_us {stop} is above the table's first pulse {first}")
            }
        }
    }
}

impl core::error::Error for EscError {}

/// The ESC calibration: pairs (thrust N, pulse us), both strictly increasing, linear in
/// between; and the pulse that stops the motors.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EscMap {
    rows: [[f64; 2]; ESC_ROWS.1],
    n: usize,
    stop_us: u16,
}

/// A static-thrust-like curve of the paper's 3.5 kg motor and propeller: 0 N at 1100 us to
/// 34.3 N at 1900 us, thrust roughly quadratic in the pulse.
pub const PAPER_ESC_TABLE: [[f64; 2]; 7] = [
    [0.0, 1100.0],
    [2.0, 1200.0],
    [6.0, 1330.0],
    [12.0, 1460.0],
    [20.0, 1600.0],
    [28.0, 1750.0],
    [34.3, 1900.0],
];
/// The stop pulse of [`PAPER_ESC_TABLE`]'s ESCs (us).
pub const PAPER_ESC_STOP_US: u16 = 1000;

impl Default for EscMap {
    /// [`PAPER_ESC_TABLE`] with [`PAPER_ESC_STOP_US`].
    fn default() -> Self {
        Self::new(&PAPER_ESC_TABLE, PAPER_ESC_STOP_US).expect("the paper's table is valid")
    }
}

fn interp(table: &[[f64; 2]], x: f64, from: usize) -> f64 {
    let to = 1 - from;
    if x <= table[0][from] {
        return table[0][to];
    }
    for w in table.windows(2) {
        if x <= w[1][from] {
            let u = (x - w[0][from]) / (w[1][from] - w[0][from]);
            return w[0][to] + u * (w[1][to] - w[0][to]);
        }
    }
    table[table.len() - 1][to]
}

impl EscMap {
    /// The table after its checks: [`ESC_ROWS`] rows, thrust in [`ESC_THRUST_N`] and pulse
    /// in [`ESC_PULSE_US`], both strictly increasing; `stop_us` in [`ESC_PULSE_US`] and not
    /// above the first pulse.
    pub fn new(table: &[[f64; 2]], stop_us: u16) -> Result<Self, EscError> {
        if !(ESC_ROWS.0..=ESC_ROWS.1).contains(&table.len()) {
            return Err(EscError::Rows(table.len()));
        }
        let within = |x: f64, (lo, hi): (f64, f64)| x.is_finite() && x >= lo && x <= hi;
        for (i, &[f, us]) in table.iter().enumerate() {
            if !within(f, ESC_THRUST_N) {
                return Err(EscError::Thrust {
                    row: i + 1,
                    value: f,
                });
            }
            if !within(us, ESC_PULSE_US) {
                return Err(EscError::Pulse {
                    row: i + 1,
                    value: us,
                });
            }
        }
        if !within(stop_us as f64, ESC_PULSE_US) {
            return Err(EscError::Stop(stop_us));
        }
        for (i, w) in table.windows(2).enumerate() {
            if !(w[1][0] > w[0][0] && w[1][1] > w[0][1]) {
                return Err(EscError::NotIncreasing {
                    row: i + 2,
                    before: w[0],
                    this: w[1],
                });
            }
        }
        if stop_us as f64 > table[0][1] {
            return Err(EscError::StopAboveTable {
                stop: stop_us,
                first: table[0][1],
            });
        }
        let mut rows = [[0.0; 2]; ESC_ROWS.1];
        rows[..table.len()].copy_from_slice(table);
        Ok(Self {
            rows,
            n: table.len(),
            stop_us,
        })
    }

    /// The table's rows.
    pub fn table(&self) -> &[[f64; 2]] {
        &self.rows[..self.n]
    }

    /// The pulse that stops the motors (us).
    pub fn stop_us(&self) -> u16 {
        self.stop_us
    }

    /// Pulse (us) for a thrust (N), clamped to the table, rounded to a whole microsecond;
    /// a non-finite thrust gets the table's first pulse (no thrust), never its last.
    pub fn pulse(&self, thrust: f64) -> u16 {
        let thrust = if thrust.is_finite() { thrust } else { 0.0 };
        libm::round(interp(self.table(), thrust, 0)) as u16
    }

    /// Thrust (N) for a pulse (us), clamped to the table; 0 below its first pulse.
    pub fn thrust(&self, pulse: u16) -> f64 {
        if pulse < libm::round(self.rows[0][1]) as u16 {
            return 0.0;
        }
        interp(self.table(), pulse as f64, 1)
    }
}

/// The tilt servos (AX-12A): the position at zero tilt and the direction of each (the two
/// are mounted mirrored).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ServoMap {
    /// Position (units) at zero tilt: left, right.
    pub offset: [f64; 2],
    /// +1 / -1: whether a positive tilt is a higher position.
    pub sign: [f64; 2],
}

impl Default for ServoMap {
    /// Centred (512) and mirrored: the paper's vehicle.
    fn default() -> Self {
        Self {
            offset: [512.0, 512.0],
            sign: [1.0, -1.0],
        }
    }
}

impl ServoMap {
    /// Servo goal (units) for a tilt (rad), rounded and clamped to 0..=1023; a non-finite
    /// tilt gets zero tilt.
    pub fn units(&self, i: usize, beta: f64) -> u16 {
        let beta = if beta.is_finite() { beta } else { 0.0 };
        libm::round(self.offset[i] + self.sign[i] * beta * UNITS_PER_RAD).clamp(0.0, 1023.0) as u16
    }

    /// Tilt (rad) for a servo position (units).
    pub fn beta(&self, i: usize, units: u16) -> f64 {
        (units as f64 - self.offset[i]) / (self.sign[i] * UNITS_PER_RAD)
    }
}

/// The board's two maps.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BoardMap {
    /// Thrust to ESC pulse.
    pub esc: EscMap,
    /// Tilt to servo position.
    pub servos: ServoMap,
}

impl BoardMap {
    /// What goes on the wire for a command: the ESC pulses (the stop pulse when disarmed)
    /// and the servo goals (centred when disarmed).
    pub fn encode(&self, c: &Command) -> ([u16; 2], [u16; 2]) {
        let a = if c.armed {
            c.actuators
        } else {
            Actuators::default()
        };
        let esc = if c.armed {
            [self.esc.pulse(a.f_l), self.esc.pulse(a.f_r)]
        } else {
            [self.esc.stop_us; 2]
        };
        (
            esc,
            [
                self.servos.units(0, a.beta_l),
                self.servos.units(1, a.beta_r),
            ],
        )
    }

    /// What the actuators are told by the wire's pulses and goals: thrust from the ESC
    /// pulses while armed (none otherwise), the servo goals as angles.
    pub fn decode(&self, esc_us: [u16; 2], servo: [u16; 2], armed: bool) -> Actuators {
        let f = |i: usize| {
            if armed {
                self.esc.thrust(esc_us[i])
            } else {
                0.0
            }
        };
        Actuators {
            f_l: f(0),
            f_r: f(1),
            beta_l: self.servos.beta(0, servo[0]),
            beta_r: self.servos.beta(1, servo[1]),
        }
    }

    /// A command as the actuators receive it: [`BoardMap::encode`] then
    /// [`BoardMap::decode`].
    pub fn through(&self, c: &Command) -> Actuators {
        let (esc, servo) = self.encode(c);
        self.decode(esc, servo, c.armed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_table_round_trips_within_a_pulse() {
        let e = EscMap::default();
        for f in [0.0, 1.0, 11.5, 23.03, 34.3] {
            assert!((e.thrust(e.pulse(f)) - f).abs() < 0.1, "{f}");
        }
        assert_eq!(e.pulse(100.0), 1900);
        assert_eq!(e.thrust(e.stop_us()), 0.0);
        // garbage is no thrust and no tilt, never full thrust
        assert_eq!(e.pulse(f64::NAN), 1100);
        assert_eq!(ServoMap::default().units(1, f64::NAN), 512);
    }

    #[test]
    fn bad_tables_are_named_by_row() {
        let e = EscMap::new(&[[0.0, 1500.0], [10.0, 1400.0]], 1000).unwrap_err();
        assert!(matches!(e, EscError::NotIncreasing { row: 2, .. }), "{e}");
        assert!(matches!(
            EscMap::new(&[[0.0, 1100.0]], 1000),
            Err(EscError::Rows(1))
        ));
        assert!(matches!(
            EscMap::new(&[[0.0, 1100.0], [f64::NAN, 1200.0]], 1000),
            Err(EscError::Thrust { row: 2, .. })
        ));
        assert!(matches!(
            EscMap::new(&PAPER_ESC_TABLE, 1200),
            Err(EscError::StopAboveTable { .. })
        ));
    }

    #[test]
    fn a_command_through_the_board_is_quantised_and_a_disarmed_one_is_off() {
        let b = BoardMap::default();
        let armed = Command {
            armed: true,
            actuators: Actuators {
                f_l: 11.53,
                f_r: 11.57,
                beta_l: 0.0123,
                beta_r: -0.0071,
            },
        };
        let a = b.through(&armed);
        assert!((a.f_l - 11.53).abs() < 0.05 && a.f_l != 11.53);
        assert!((a.beta_l - 0.0123).abs() <= 0.5 / UNITS_PER_RAD);
        assert!((a.beta_r + 0.0071).abs() <= 0.5 / UNITS_PER_RAD);
        let off = b.through(&Command {
            armed: false,
            ..armed
        });
        assert_eq!((off.f_l, off.f_r, off.beta_l), (0.0, 0.0, 0.0));
    }
}
