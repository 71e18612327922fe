//! uavca-world.
fn main() {}
