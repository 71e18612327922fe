//! uavca-agent.
fn main() {}
