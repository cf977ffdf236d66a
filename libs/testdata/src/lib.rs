//! Where the tests find the real charts and logs: `../shared/data` beside the checkout, never
//! copied into the repository. One rule for every test crate: missing data fails the test,
//! unless `FAIRWAY_ALLOW_MISSING_DATA=1` allows the skip.

use std::path::PathBuf;

/// Set to 1 to let a test whose real data is missing pass as skipped instead of failing.
pub const ALLOW_MISSING: &str = "FAIRWAY_ALLOW_MISSING_DATA";

/// The folder `../shared/data` beside the checkout (it may not exist).
pub fn shared_data_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data")
}

/// `../shared/data/<rel>`. Missing, the test fails, unless `FAIRWAY_ALLOW_MISSING_DATA=1`
/// allows the skip: then `None`, with the reason printed.
///
/// # Panics
/// When the file is missing and the skip is not allowed: that is the test failing.
pub fn shared_data(rel: &str) -> Option<PathBuf> {
    let p = shared_data_dir().join(rel);
    if p.exists() {
        return Some(p);
    }
    missing(&format!(
        "{} is missing (the real data lives in ../shared/data beside the checkout)",
        p.display()
    ))
}

/// The bytes of `../shared/data/<rel>`, under the rule of [`shared_data`].
///
/// # Panics
/// When the file is missing or unreadable and the skip is not allowed.
pub fn shared_bytes(rel: &str) -> Option<Vec<u8>> {
    let p = shared_data(rel)?;
    match std::fs::read(&p) {
        Ok(bytes) => Some(bytes),
        Err(e) => missing(&format!("{}: {e}", p.display())),
    }
}

fn missing<T>(why: &str) -> Option<T> {
    if std::env::var(ALLOW_MISSING).is_ok_and(|v| v == "1") {
        println!("SKIPPED: {why}; {ALLOW_MISSING}=1 allows it");
        None
    } else {
        panic!("{why}; set {ALLOW_MISSING}=1 to skip the tests that need it");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_missing_file_fails_unless_the_skip_is_allowed() {
        let rel = "no-such-folder/no-such-file.bin";
        let allowed = std::env::var(ALLOW_MISSING).is_ok_and(|v| v == "1");
        let got = std::panic::catch_unwind(|| shared_data(rel));
        if allowed {
            assert!(matches!(got, Ok(None)));
        } else {
            let msg = got.expect_err("a missing file must fail the test");
            let text = msg.downcast_ref::<String>().cloned().unwrap_or_default();
            assert!(
                text.contains("no-such-file.bin") && text.contains(ALLOW_MISSING),
                "{text}"
            );
        }
    }
}
