//! The one range check every section's `validate()` uses.
//!
//! A [`Range`] says which ends are included in its constructor's name, so a call reads as the
//! rule it enforces and the error message is written from it:
//!
//! ```
//! use fairway_scenario::check::Range;
//! let rate = Range::above(0.0).at_most(50.0);
//! assert!(rate.check("rate_hz", 10.0).is_ok());
//! let e = rate.check("rate_hz", 0.0).unwrap_err();
//! assert_eq!((e.key.as_str(), e.expected.as_str(), e.found.as_str()),
//!            ("rate_hz", "a number with 0 < x <= 50", "0"));
//! assert!(Range::at_least(1_u32).at_most(128).check("horizon", 0).is_err());
//! assert!(Range::above(0.5).below(1.0).check("f", 1.0).is_err());
//! assert!(rate.check("rate_hz", f64::NAN).is_err(), "NaN is in no range");
//! ```

use std::fmt;

/// A value of a section is out of range: `key` is relative to the section that reports it, and
/// [`InvalidValue::under`] prefixes the enclosing sections.
#[derive(Debug, Clone, PartialEq)]
pub struct InvalidValue {
    /// Key inside the section (e.g. `horizon`, `start.north_m`, `[2].id`).
    pub key: String,
    /// What a valid value looks like.
    pub expected: String,
    /// What the file holds.
    pub found: String,
}

impl InvalidValue {
    /// An error for `key`.
    pub fn new(
        key: impl Into<String>,
        expected: impl Into<String>,
        found: impl fmt::Display,
    ) -> Self {
        Self {
            key: key.into(),
            expected: expected.into(),
            found: found.to_string(),
        }
    }

    /// The same error with why the range is what it is, e.g. `at most clock.plant_rate_hz`.
    #[must_use]
    pub fn because(mut self, reason: &str) -> Self {
        self.expected = format!("{} ({reason})", self.expected);
        self
    }

    /// The same error seen from the enclosing `section`: `kp_surge` under `pid` is
    /// `pid.kp_surge`, `[1].id` under `targets` is `targets[1].id`; an empty `section` is the
    /// top level.
    #[must_use]
    pub fn under(mut self, section: &str) -> Self {
        self.key = match (section.is_empty(), self.key.is_empty()) {
            (true, _) => self.key,
            (false, true) => section.to_string(),
            (false, false) if self.key.starts_with('[') => format!("{section}{}", self.key),
            (false, false) => format!("{section}.{}", self.key),
        };
        self
    }
}

/// A number a [`Range`] can check: finite floats and the integer types of the config.
pub trait Number: Copy + PartialOrd {
    /// How the expected value is described: "a number", "an integer".
    const KIND: &'static str;
    /// False for NaN and infinities.
    fn is_finite(self) -> bool;
    /// The value as written in an error: integers plainly, floats without a trailing `.0` and
    /// in exponent notation when very large or very small (`1e300`, not 301 digits).
    fn show(self) -> String;
}

impl Number for f64 {
    const KIND: &'static str = "a number";
    fn is_finite(self) -> bool {
        f64::is_finite(self)
    }
    fn show(self) -> String {
        let a = self.abs();
        if a.is_finite() && a != 0.0 && !(1e-4..1e7).contains(&a) {
            format!("{self:e}")
        } else {
            self.to_string()
        }
    }
}

macro_rules! integer_number {
    ($($t:ty),*) => {$(
        impl Number for $t {
            const KIND: &'static str = "an integer";
            fn is_finite(self) -> bool {
                true
            }
            fn show(self) -> String {
                self.to_string()
            }
        }
    )*};
}
integer_number!(u32, u64, usize);

/// One end of a [`Range`].
#[derive(Debug, Clone, Copy, PartialEq)]
enum End<T> {
    Included(T),
    Excluded(T),
    Unbounded,
}

/// An interval of valid values, built from its lower end: `Range::at_least(lo)` (lo <= x) or
/// `Range::above(lo)` (lo < x), then optionally `.at_most(hi)` (x <= hi) or `.below(hi)`
/// (x < hi). A float must also be finite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range<T> {
    lo: End<T>,
    hi: End<T>,
}

impl<T: Number> Range<T> {
    /// `lo <= x`.
    pub const fn at_least(lo: T) -> Self {
        Self {
            lo: End::Included(lo),
            hi: End::Unbounded,
        }
    }

    /// `lo < x`.
    pub const fn above(lo: T) -> Self {
        Self {
            lo: End::Excluded(lo),
            hi: End::Unbounded,
        }
    }

    /// Any finite value.
    pub const fn finite() -> Self {
        Self {
            lo: End::Unbounded,
            hi: End::Unbounded,
        }
    }

    /// ... and `x <= hi`.
    pub const fn at_most(self, hi: T) -> Self {
        Self {
            hi: End::Included(hi),
            ..self
        }
    }

    /// ... and `x < hi`.
    pub const fn below(self, hi: T) -> Self {
        Self {
            hi: End::Excluded(hi),
            ..self
        }
    }

    /// Whether `x` is in the range.
    pub fn contains(&self, x: T) -> bool {
        let lo = match self.lo {
            End::Included(lo) => x >= lo,
            End::Excluded(lo) => x > lo,
            End::Unbounded => true,
        };
        let hi = match self.hi {
            End::Included(hi) => x <= hi,
            End::Excluded(hi) => x < hi,
            End::Unbounded => true,
        };
        x.is_finite() && lo && hi
    }

    /// `Ok` when `x` is in the range, else an error for `key` that says the range.
    ///
    /// # Errors
    /// [`InvalidValue`] naming `key`, the range and `x`.
    pub fn check(&self, key: &str, x: T) -> Result<(), InvalidValue> {
        if self.contains(x) {
            Ok(())
        } else {
            Err(InvalidValue::new(key, self.to_string(), x.show()))
        }
    }
}

impl<T: Number> fmt::Display for Range<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let lo = match self.lo {
            End::Included(lo) => format!("{} <= ", lo.show()),
            End::Excluded(lo) => format!("{} < ", lo.show()),
            End::Unbounded => String::new(),
        };
        let hi = match self.hi {
            End::Included(hi) => format!(" <= {}", hi.show()),
            End::Excluded(hi) => format!(" < {}", hi.show()),
            End::Unbounded => String::new(),
        };
        if lo.is_empty() && hi.is_empty() {
            write!(f, "a finite number")
        } else {
            write!(f, "{} with {lo}x{hi}", T::KIND)
        }
    }
}

/// The first error of a list of checks, each seen from its `section` (see
/// [`InvalidValue::under`]): how a `validate()` lists its parts.
///
/// # Errors
/// The first [`InvalidValue`] in list order.
pub fn first_error<'a>(
    checks: impl IntoIterator<Item = (&'a str, Result<(), InvalidValue>)>,
) -> Result<(), InvalidValue> {
    for (section, result) in checks {
        result.map_err(|e| e.under(section))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_say_the_range_and_the_value() {
        let e = Range::above(0.0).at_most(1e6).check("d", -1.0).unwrap_err();
        assert_eq!(e.expected, "a number with 0 < x <= 1000000");
        assert_eq!(e.found, "-1");
        let e = Range::at_least(-2e7)
            .at_most(2e7)
            .check("n", 1e300)
            .unwrap_err();
        assert_eq!(e.expected, "a number with -2e7 <= x <= 2e7");
        assert_eq!(e.found, "1e300");
        let e = Range::at_least(1_usize)
            .at_most(128)
            .check("h", 0)
            .unwrap_err();
        assert_eq!(e.expected, "an integer with 1 <= x <= 128");
        assert_eq!(Range::<f64>::finite().to_string(), "a finite number");
        assert_eq!(Range::at_least(0.5).to_string(), "a number with 0.5 <= x");
        assert_eq!(f64::INFINITY.show(), "inf");
        assert_eq!(1e-300.show(), "1e-300");
    }

    #[test]
    fn ends_are_included_only_when_the_name_says_so() {
        assert!(Range::at_least(0.0).at_most(1.0).contains(0.0));
        assert!(Range::at_least(0.0).at_most(1.0).contains(1.0));
        assert!(!Range::above(0.0).at_most(1.0).contains(0.0));
        assert!(!Range::above(0.0).below(1.0).contains(1.0));
        assert!(!Range::<f64>::finite().contains(f64::NEG_INFINITY));
        assert!(!Range::at_least(0.0).contains(f64::INFINITY));
    }

    #[test]
    fn keys_are_prefixed_by_their_sections() {
        let e = InvalidValue::new("kp", "x", 1);
        assert_eq!(
            e.clone().under("pid").under("controller").key,
            "controller.pid.kp"
        );
        assert_eq!(
            InvalidValue::new("[2].id", "x", 1).under("targets").key,
            "targets[2].id"
        );
        assert_eq!(
            InvalidValue::new("", "x", 1).under("targets").key,
            "targets"
        );
        assert_eq!(e.under("").key, "kp");
        let r = first_error([
            ("a", Ok(())),
            ("b", Err(InvalidValue::new("k", "x", 1))),
            ("c", Err(InvalidValue::new("j", "x", 1))),
        ]);
        assert_eq!(r.unwrap_err().key, "b.k");
    }
}
