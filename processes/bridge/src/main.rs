//! `fairway-bridge`: placeholder until the bridge lands.
fn main() {}
