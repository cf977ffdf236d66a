//! Shared helpers of the tests that read real data.

use std::path::PathBuf;

/// Set to 1 to let a test whose real data is missing pass as skipped instead of failing.
pub const ALLOW_MISSING: &str = "FAIRWAY_ALLOW_MISSING_DATA";

/// `../shared/data/<rel>` beside the checkout. Missing, the test fails, unless
/// `FAIRWAY_ALLOW_MISSING_DATA=1` allows the skip: then `None`, with the reason printed.
pub fn shared_data(rel: &str) -> Option<PathBuf> {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/data")
        .join(rel);
    if p.exists() {
        return Some(p);
    }
    let why = format!(
        "{} is missing (the real data lives in ../shared/data beside the checkout)",
        p.display()
    );
    if std::env::var(ALLOW_MISSING).is_ok_and(|v| v == "1") {
        println!("SKIPPED: {why}; {ALLOW_MISSING}=1 allows it");
        None
    } else {
        panic!("{why}; set {ALLOW_MISSING}=1 to skip the tests that need it");
    }
}
