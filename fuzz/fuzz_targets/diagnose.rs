//! Arbitrary bytes through the whole diagnosis (`motordiag diagnose` without the file): the
//! reader, its checks, the feature extraction and the built-in model. It writes nothing; it
//! must return a verdict or an error, never panic, hang or allocate without bound, and every
//! verdict must be well formed. `crates/diagnose/tests/it/fuzz_diagnose.rs` runs the same
//! function over the conformance files and corrupted logs without cargo-fuzz.
#![no_main]

use std::sync::{Arc, LazyLock};

use libfuzzer_sys::fuzz_target;
use motordiag_diagnose::DiagnosisModel;

static MODEL: LazyLock<Arc<DiagnosisModel>> = LazyLock::new(DiagnosisModel::builtin);

fuzz_target!(|data: &[u8]| {
    if let Ok(v) = motordiag_diagnose::diagnose_bytes(data, "input.mcap", &MODEL) {
        let verdict = &v.verdict;
        assert_eq!(verdict.per_window.len(), verdict.windows);
        assert!(verdict.decided <= verdict.windows);
        for w in &verdict.per_window {
            let p = w.verdict.probability();
            assert!((0.0..=1.0).contains(&p), "{w:?}");
            assert!(w.supply_hz.is_none_or(f64::is_finite), "{w:?}");
        }
    }
});
