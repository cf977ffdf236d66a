//! `[observer]`: settings of the observer process (documented in config/scenarios/README.md).

use crate::InvalidValue;
use serde::{Deserialize, Serialize};

/// `[observer]`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields, default)]
pub struct ObserverConfig {}

impl ObserverConfig {
    /// Checks ranges; the key of an error is relative to `[observer]`.
    ///
    /// # Errors
    /// [`InvalidValue`].
    pub fn validate(&self) -> Result<(), InvalidValue> {
        Ok(())
    }
}
