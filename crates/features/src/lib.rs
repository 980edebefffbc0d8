//! motordiag-features (placeholder, being written).
