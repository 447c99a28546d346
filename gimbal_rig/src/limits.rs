//! The documented range of every numeric input of the rig (CLI flags, log settings, log
//! columns, simulator and gains files), and the checks that enforce them before anything
//! runs or any file is touched. Every error names the field and its range.
//!
//! The same bounds also bound every loop and allocation that depends on input:
//!
//! | input | range | what it bounds |
//! |---|---|---|
//! | `amplitude_deg` | (0, 120] deg | servo travel |
//! | `frequencies_hz` / `--freq` | 1..=[`MAX_FREQUENCIES`] values, each in [0.01, 50] Hz | segments, report charts |
//! | `duration_s` / `--duration` | (0, 3600] s per segment | run length |
//! | `rate_hz` / `--rate` | [1, 1000] Hz | |
//! | `duration_s x len(frequencies_hz) x rate_hz` | at most [`MAX_ROWS`] cycles | a run's cycles, its period statistics, the log it writes |
//! | `k_p` / `--kp` | (0, 1000] rad/s | |
//! | `k_b` / `--kb` | [0, 100] | |
//! | `acc_cutoff_hz`, `gyro_cutoff_hz`, `mag_cutoff_hz` | absent (none) or (0, 10000] Hz (the estimator's rows) | |
//! | `--grid` | [2, [`MAX_GRID`]] points per axis | tune: grid^2 evaluations + at most [`MAX_REFINE`] |
//! | `--kp-range` | 0 < LO < HI <= 1000 | |
//! | `--kb-range` | 0 < LO < HI <= 100 | |
//! | `--warmup` | [0, 3600] s | |
//! | log rows | 1..=[`MAX_ROWS`] | memory of a read log (200 bytes a row) |
//! | log `t` | finite, strictly increasing | |
//! | log `freq_hz` | finite, [0, 50] Hz, at most [`MAX_FREQUENCIES`] distinct values | report charts |
//! | other required log columns | finite | |

use crate::error::{refuse, Result};

/// Most frequency segments in a run or distinct `freq_hz` values in a log.
pub const MAX_FREQUENCIES: usize = 64;
/// Most grid points per axis of `tune` / `report` (40 000 evaluations at most).
pub const MAX_GRID: usize = 200;
/// Most evaluations of the refinement after the grid.
pub const MAX_REFINE: usize = 200;
/// Most rows of a log that is read back (2 000 000 rows: 10 000 s at 200 Hz, 400 MB).
pub const MAX_ROWS: usize = 2_000_000;

/// Amplitude (deg).
pub const AMPLITUDE_DEG: (f64, f64) = (0.0, 120.0);
/// One sinusoid frequency (Hz).
pub const FREQ_HZ: (f64, f64) = (0.01, 50.0);
/// Segment duration (s), lower bound exclusive.
pub const DURATION_S: (f64, f64) = (0.0, 3600.0);
/// Loop rate (Hz).
pub const RATE_HZ: (f64, f64) = (1.0, 1000.0);
/// `k_p` (rad/s), lower bound exclusive: the estimator's range.
pub const K_P: (f64, f64) = (0.0, controller::estimation::filter::K_P_MAX);
/// `k_b`: the estimator's range.
pub const K_B: (f64, f64) = (0.0, controller::estimation::filter::K_B_MAX);
/// Warm-up left out of the scores (s).
pub const WARMUP_S: (f64, f64) = (0.0, 3600.0);
/// `freq_hz` column of a log (Hz); 0 marks a static segment.
pub const LOG_FREQ_HZ: (f64, f64) = (0.0, 50.0);
/// Simulated gyro bias component (rad/s).
pub const GYRO_BIAS: (f64, f64) = (-1.0, 1.0);
/// Fault injection time (simulated s).
pub const FAULT_T: (f64, f64) = (0.0, 1e6);

/// `lo <= x <= hi`, finite.
pub fn closed(field: &str, x: f64, (lo, hi): (f64, f64)) -> Result<f64> {
    if !x.is_finite() || x < lo || x > hi {
        refuse!("{field} = {x} is out of range: must be finite in [{lo}, {hi}]");
    }
    Ok(x)
}

/// `lo < x <= hi`, finite.
pub fn open_closed(field: &str, x: f64, (lo, hi): (f64, f64)) -> Result<f64> {
    if !x.is_finite() || x <= lo || x > hi {
        refuse!("{field} = {x} is out of range: must be finite in ({lo}, {hi}]");
    }
    Ok(x)
}

/// A log-spaced search range `0 < lo < hi <= max`.
pub fn search_range(field: &str, v: &[f64], max: f64) -> Result<(f64, f64)> {
    match v {
        [lo, hi] if lo.is_finite() && hi.is_finite() && *lo > 0.0 && hi > lo && *hi <= max => {
            Ok((*lo, *hi))
        }
        _ => refuse!("{field} {v:?}: give two finite numbers LO,HI with 0 < LO < HI <= {max}"),
    }
}

/// The grid size per axis.
pub fn grid(field: &str, n: usize) -> Result<usize> {
    if !(2..=MAX_GRID).contains(&n) {
        refuse!("{field} = {n} is out of range: must be in [2, {MAX_GRID}] points per axis");
    }
    Ok(n)
}

/// The sinusoid frequencies of a run.
pub fn frequencies(field: &str, f: &[f64]) -> Result<()> {
    if f.is_empty() || f.len() > MAX_FREQUENCIES {
        refuse!(
            "{field}: {} values: give 1 to {MAX_FREQUENCIES} frequencies, e.g. 0.5,1,2",
            f.len()
        );
    }
    for (i, x) in f.iter().enumerate() {
        closed(&format!("{field}[{i}]"), *x, FREQ_HZ)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_name_the_field_and_the_range() {
        let e = closed("k_b", f64::NAN, K_B).unwrap_err().to_string();
        assert!(e.contains("k_b") && e.contains("[0, 100]"), "{e}");
        let e = open_closed("--kp", 0.0, K_P).unwrap_err().to_string();
        assert!(e.contains("--kp") && e.contains("(0, 1000]"), "{e}");
        assert!(search_range("--kb-range", &[0.1, f64::INFINITY], 100.0).is_err());
        assert!(search_range("--kb-range", &[0.1, 1.0], 100.0).is_ok());
        assert!(grid("--grid", 100_000).is_err());
        assert!(frequencies("--freq", &[1.0, f64::NAN]).is_err());
    }
}
