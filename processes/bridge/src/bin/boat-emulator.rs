//! `fairway-boat-emulator`: placeholder until the emulator lands.
fn main() {}
