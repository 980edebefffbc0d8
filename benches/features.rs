//! Benchmarks of motordiag-features (being written).
fn main() {}
