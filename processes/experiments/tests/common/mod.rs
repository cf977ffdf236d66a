//! Shared helpers of the tests that read real data.

pub use fairway_testdata::shared_data;
