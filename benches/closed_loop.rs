//! Criterion benchmarks of the closed loop (placeholder replaced below).
fn main() {}
