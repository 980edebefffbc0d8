//! Benchmarks of motordiag-twin (being written).
fn main() {}
