//! Benchmarks of motordiag-log (being written).
fn main() {}
