//! Integration tests of motordiag-features: physical identities, independent references,
//! Cramér–Rao bounds and error paths.

mod common;

mod ami;
mod errors;
mod freq;
mod harmonics;
mod park;
mod stream;
mod voltage;
mod windows;
