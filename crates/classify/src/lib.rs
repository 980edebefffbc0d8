//! motordiag-classify (placeholder, being written).
