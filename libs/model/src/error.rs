//! The one error type of parameter validation.
//!
//! Every `validate()` in this crate returns [`InvalidParam`], which names the offending field and
//! what was expected, so a config loader can report `file: key: expected ...` without string
//! matching.

use std::fmt;

/// A parameter failed validation.
#[derive(Debug, Clone, PartialEq)]
pub struct InvalidParam {
    /// The struct and field, e.g. `"WaveParams.tp_s"`.
    pub field: &'static str,
    /// What was expected, e.g. `"finite and > 0"`.
    pub expected: &'static str,
    /// The value found.
    pub value: f64,
}

impl InvalidParam {
    /// Builds the error.
    pub fn new(field: &'static str, expected: &'static str, value: f64) -> Self {
        Self {
            field,
            expected,
            value,
        }
    }
}

impl fmt::Display for InvalidParam {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}: expected {}, found {}",
            self.field, self.expected, self.value
        )
    }
}

impl std::error::Error for InvalidParam {}

/// `Ok` when `value` is finite and strictly positive.
pub(crate) fn positive(field: &'static str, value: f64) -> Result<(), InvalidParam> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(InvalidParam::new(field, "finite and > 0", value))
    }
}

/// `Ok` when `value` is finite and not negative.
pub(crate) fn non_negative(field: &'static str, value: f64) -> Result<(), InvalidParam> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(InvalidParam::new(field, "finite and >= 0", value))
    }
}

/// `Ok` when `value` is finite.
pub(crate) fn finite(field: &'static str, value: f64) -> Result<(), InvalidParam> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(InvalidParam::new(field, "finite", value))
    }
}
