//! motordiag-twin (placeholder, being written).
