//! criterion benchmarks of the kinematics.
fn main() {}
