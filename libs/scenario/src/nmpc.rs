//! `[nmpc]`: settings of the nmpc process (documented in config/scenarios/README.md).

use crate::InvalidValue;
use serde::{Deserialize, Serialize};

/// `[nmpc]`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields, default)]
pub struct NmpcConfig {}

impl NmpcConfig {
    /// Checks ranges; the key of an error is relative to `[nmpc]`.
    ///
    /// # Errors
    /// [`InvalidValue`].
    pub fn validate(&self) -> Result<(), InvalidValue> {
        Ok(())
    }
}
