//! Benchmarks of motordiag-classify (being written).
fn main() {}
