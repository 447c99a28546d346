//! The one error of every parameter set's check (the vehicle's parameters, the estimator,
//! the position filter and gains, the flight core, the realistic profile): which field,
//! its value, and the range or rule it breaks, named as in configuration files.

use core::fmt;

/// What a field must satisfy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Range {
    /// Finite and in the closed interval `[lo, hi]`.
    Closed(f64, f64),
    /// Finite and in a documented range, in words, e.g. `(0, 1000] rad/s`.
    Words(&'static str),
    /// A rule in words, e.g. `must be finite and positive`.
    Rule(&'static str),
}

/// A setting that fails its check.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FieldError {
    /// The field, as named in configuration files (e.g. `J[2]`, `k_p`).
    pub field: &'static str,
    /// Its value.
    pub value: f64,
    /// What it must satisfy.
    pub range: Range,
}

impl FieldError {
    /// `Ok` if `ok`, else the error naming `field`, its `value` and `range`.
    pub fn check(ok: bool, field: &'static str, value: f64, range: Range) -> Result<(), Self> {
        if ok {
            Ok(())
        } else {
            Err(Self {
                field,
                value,
                range,
            })
        }
    }

    /// `Ok` when `value` is finite and in `[lo, hi]`.
    pub fn closed(field: &'static str, value: f64, lo: f64, hi: f64) -> Result<(), Self> {
        Self::check(
            value.is_finite() && value >= lo && value <= hi,
            field,
            value,
            Range::Closed(lo, hi),
        )
    }

    /// The closed interval the value must lie in, when the range is one.
    pub fn bounds(&self) -> Option<(f64, f64)> {
        match self.range {
            Range::Closed(lo, hi) => Some((lo, hi)),
            _ => None,
        }
    }
}

/// What the value must satisfy, in words: `must be finite and in [lo, hi]`.
impl fmt::Display for Range {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Range::Closed(lo, hi) => write!(f, "must be finite and in [{lo}, {hi}]"),
            Range::Words(w) => write!(f, "must be finite and in {w}"),
            Range::Rule(r) => f.write_str(r),
        }
    }
}

impl fmt::Display for FieldError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (field, v) = (self.field, self.value);
        match self.range {
            Range::Rule(r) => write!(f, "parameter `{field}` = {v:?} is invalid: it {r}"),
            range => write!(f, "`{field}` = {v:?} {range}"),
        }
    }
}

impl core::error::Error for FieldError {}

#[cfg(test)]
mod tests {
    use super::*;
    use std::string::ToString;

    #[test]
    fn every_form_names_the_field_the_value_and_the_range() {
        let e = FieldError::closed("k_b", -1.0, 0.0, 100.0).unwrap_err();
        assert_eq!(e.bounds(), Some((0.0, 100.0)));
        let s = e.to_string();
        assert!(
            s.starts_with("`k_b` = -1.0 must be finite and in [0, 100]"),
            "{s}"
        );
        // a value reads as short as it is: 1e-300, not 300 digits
        let tiny = FieldError::closed("c_t", 1e-300, 1e-9, 1e-3).unwrap_err();
        assert!(
            tiny.to_string().starts_with("`c_t` = 1e-300 must"),
            "{tiny}"
        );
        assert!(FieldError::closed("k_b", f64::NAN, 0.0, 100.0).is_err());
        assert!(FieldError::closed("k_b", 100.0, 0.0, 100.0).is_ok());
        let w = FieldError {
            field: "k_p",
            value: 0.0,
            range: Range::Words("(0, 1000] rad/s"),
        };
        assert!(w
            .to_string()
            .starts_with("`k_p` = 0.0 must be finite and in (0, 1000] rad/s"));
        let r = FieldError::check(false, "m", 0.0, Range::Rule("must be positive")).unwrap_err();
        assert!(r
            .to_string()
            .starts_with("parameter `m` = 0.0 is invalid: it must be positive"));
        assert_eq!(r.bounds(), None);
    }
}
