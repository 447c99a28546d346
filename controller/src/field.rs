//! The parameter schema: one table per parameter set (the vehicle and its attitude gains,
//! the estimator and its calibration, the position filter and gains, the failsafes, the
//! realistic unit), each row a [`Field`] with its name as in configuration files, its range,
//! unit and meaning; the defaults are the set's `Default`. Each set's `validate` checks its
//! values against its table, then the rules that tie fields together; the FMU variables, the
//! campaign spec and `docs/parameters.md` read the same tables. A failed check is the one
//! [`FieldError`]: which field, its value, and the range or rule it breaks.

use core::fmt;

/// One setting of a parameter set's table: its name as in configuration files (a vector's
/// components as `k_x[1]`, `k_x[2]`, `k_x[3]`), the interval its value must lie in (finite,
/// each end open or closed), its unit and what it is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Field {
    /// The name, as in configuration files.
    pub name: &'static str,
    /// Lower end of the range.
    pub lo: f64,
    /// Upper end of the range.
    pub hi: f64,
    /// The lower end is excluded: `(lo, ...`.
    pub lo_open: bool,
    /// The upper end is excluded: `..., hi)`.
    pub hi_open: bool,
    /// The unit (FMI-style `m/s2`, `1/s`; or `deg`, `mg`, `gauss`, ...; empty: none).
    pub unit: &'static str,
    /// What it is, in one line.
    pub doc: &'static str,
}

impl Field {
    /// A setting in `[lo, hi]`.
    pub const fn closed(
        name: &'static str,
        lo: f64,
        hi: f64,
        unit: &'static str,
        doc: &'static str,
    ) -> Self {
        Self {
            name,
            lo,
            hi,
            lo_open: false,
            hi_open: false,
            unit,
            doc,
        }
    }

    /// A setting in `(lo, hi]`.
    pub const fn above(
        name: &'static str,
        lo: f64,
        hi: f64,
        unit: &'static str,
        doc: &'static str,
    ) -> Self {
        Self {
            lo_open: true,
            ..Self::closed(name, lo, hi, unit, doc)
        }
    }

    /// A setting in `(lo, hi)`.
    pub const fn open(
        name: &'static str,
        lo: f64,
        hi: f64,
        unit: &'static str,
        doc: &'static str,
    ) -> Self {
        Self {
            lo_open: true,
            hi_open: true,
            ..Self::closed(name, lo, hi, unit, doc)
        }
    }

    /// Whether `v` is finite and in the range.
    pub fn contains(&self, v: f64) -> bool {
        v.is_finite()
            && if self.lo_open {
                v > self.lo
            } else {
                v >= self.lo
            }
            && if self.hi_open {
                v < self.hi
            } else {
                v <= self.hi
            }
    }

    /// The range as a [`Range`].
    pub const fn range(&self) -> Range {
        Range::Interval {
            lo: self.lo,
            hi: self.hi,
            lo_open: self.lo_open,
            hi_open: self.hi_open,
            unit: self.unit,
        }
    }

    /// `Ok` when `v` is in the range, else the error naming this field.
    pub fn check(&self, v: f64) -> Result<(), FieldError> {
        FieldError::check(self.contains(v), self.name, v, self.range())
    }

    /// The base name of a vector's component (`k_x` of `k_x[2]`), or the name.
    pub fn base(&self) -> &'static str {
        match self.name.find('[') {
            Some(i) => &self.name[..i],
            None => self.name,
        }
    }
}

/// Checks `values` against `table`, row by row; the first value out of its range is the
/// error.
pub fn check_all(table: &[Field], values: &[f64]) -> Result<(), FieldError> {
    debug_assert_eq!(table.len(), values.len());
    for (f, v) in table.iter().zip(values) {
        f.check(*v)?;
    }
    Ok(())
}

/// The row of `table` named `name`.
///
/// # Panics
/// If there is none: a table and its reader disagree, a programming error.
pub fn row(table: &'static [Field], name: &str) -> &'static Field {
    match table.iter().find(|f| f.name == name) {
        Some(f) => f,
        None => panic!("no such parameter in the table"),
    }
}

/// What a field must satisfy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Range {
    /// Finite and in an interval, each end open or closed, with its unit.
    Interval {
        /// Lower end.
        lo: f64,
        /// Upper end.
        hi: f64,
        /// The lower end is excluded.
        lo_open: bool,
        /// The upper end is excluded.
        hi_open: bool,
        /// The unit (empty: none).
        unit: &'static str,
    },
    /// A rule in words, e.g. `must be below k_x k_v on its axis`.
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

    /// `Ok` when `value` is finite and in `[lo, hi]` (a range of no table).
    pub fn closed(field: &'static str, value: f64, lo: f64, hi: f64) -> Result<(), Self> {
        Field::closed(field, lo, hi, "", "").check(value)
    }

    /// The interval the value must lie in, when the range is one.
    pub fn bounds(&self) -> Option<(f64, f64)> {
        match self.range {
            Range::Interval { lo, hi, .. } => Some((lo, hi)),
            Range::Rule(_) => None,
        }
    }
}

/// A number as short as it reads: six significant digits, `1e-9` rather than
/// `0.000000001`, `34.3` rather than `34.300000000000004`, `50` rather than `50.0`.
pub struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        if !x.is_finite() || x == 0.0 {
            return write!(f, "{x}");
        }
        // rounded to six significant digits through the exponent form, then written in
        // Rust's shortest round-trip form
        let mut buf = [0u8; 32];
        let mut w = Buf {
            buf: &mut buf,
            len: 0,
        };
        let _ = fmt::write(&mut w, format_args!("{x:.5e}"));
        let len = w.len;
        let r: f64 = core::str::from_utf8(&buf[..len])
            .ok()
            .and_then(|t| t.parse().ok())
            .unwrap_or(x);
        if crate::math::abs(r) < 1e15 && (r as i64) as f64 == r {
            write!(f, "{}", r as i64)
        } else {
            write!(f, "{r:?}")
        }
    }
}

/// A fixed buffer to format into without a heap.
struct Buf<'a> {
    buf: &'a mut [u8],
    len: usize,
}

impl fmt::Write for Buf<'_> {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        let end = self.len + s.len();
        if end > self.buf.len() {
            return Err(fmt::Error);
        }
        self.buf[self.len..end].copy_from_slice(s.as_bytes());
        self.len = end;
        Ok(())
    }
}

/// The interval as written in the docs: `(0, 1000] rad/s`.
pub struct Interval<'a>(pub &'a Range);

impl fmt::Display for Interval<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self.0 {
            Range::Interval {
                lo,
                hi,
                lo_open,
                hi_open,
                unit,
            } => {
                let (a, b) = (
                    if lo_open { '(' } else { '[' },
                    if hi_open { ')' } else { ']' },
                );
                write!(f, "{a}{}, {}{b}", Num(lo), Num(hi))?;
                if !unit.is_empty() {
                    write!(f, " {unit}")?;
                }
                Ok(())
            }
            Range::Rule(r) => f.write_str(r),
        }
    }
}

/// What the value must satisfy, in words: `must be finite and in [lo, hi] unit`.
impl fmt::Display for Range {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Range::Interval { .. } => write!(f, "must be finite and in {}", Interval(self)),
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
        let k_p = Field::above("k_p", 0.0, 1000.0, "rad/s", "");
        let w = k_p.check(0.0).unwrap_err();
        assert!(w
            .to_string()
            .starts_with("`k_p` = 0.0 must be finite and in (0, 1000] rad/s"));
        assert!(k_p.check(1000.0).is_ok() && k_p.check(1e-300).is_ok());
        let b = Field::open("beta_max", 0.0, 1.5, "rad", "");
        assert!(b.check(1.5).is_err() && b.check(0.0).is_err() && b.check(0.7).is_ok());
        assert!(b.check(f64::INFINITY).is_err());
        let r = FieldError::check(false, "m", 0.0, Range::Rule("must be positive")).unwrap_err();
        assert!(r
            .to_string()
            .starts_with("parameter `m` = 0.0 is invalid: it must be positive"));
        assert_eq!(r.bounds(), None);
    }

    #[test]
    fn numbers_read_short() {
        for (x, s) in [
            (34.300000000000004, "34.3"),
            (1e-9, "1e-9"),
            (50.0, "50"),
            (core::f64::consts::FRAC_PI_2, "1.5708"),
            (-1e4, "-10000"),
            (0.0, "0"),
            (6.567e-8, "6.567e-8"),
        ] {
            assert_eq!(Num(x).to_string(), s);
        }
    }

    #[test]
    fn a_table_is_checked_row_by_row_and_names_the_first_bad_row() {
        static T: [Field; 2] = [
            Field::closed("a[1]", 0.0, 1.0, "m", "a"),
            Field::closed("a[2]", 0.0, 1.0, "m", "a"),
        ];
        assert!(check_all(&T, &[0.5, 1.0]).is_ok());
        assert_eq!(check_all(&T, &[0.5, 2.0]).unwrap_err().field, "a[2]");
        assert_eq!(row(&T, "a[2]").base(), "a");
    }
}
