//! Ctrl-C / SIGTERM handling shared by every process: a flag the main loops check at every
//! wake-up (they never block longer than a poll slice).

use std::sync::atomic::AtomicBool;
use std::sync::{Arc, OnceLock};

static STOP: OnceLock<Arc<AtomicBool>> = OnceLock::new();

/// Installs the SIGINT/SIGTERM handler once and returns the stop flag it sets.
///
/// A handler that cannot be installed is logged and the flag is still returned: the process
/// then stops only at the end of its scenario or when killed.
pub fn stop_flag() -> Arc<AtomicBool> {
    STOP.get_or_init(|| {
        let flag = Arc::new(AtomicBool::new(false));
        let handler_flag = flag.clone();
        if let Err(e) = ctrlc::set_handler(move || {
            handler_flag.store(true, std::sync::atomic::Ordering::SeqCst);
        }) {
            tracing::warn!("cannot install the Ctrl-C handler: {e}");
        }
        flag
    })
    .clone()
}
