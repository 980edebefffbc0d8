//! motordiag-log (placeholder, being written).
