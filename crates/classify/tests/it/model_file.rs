//! Model files: round trips, deterministic bytes, typed errors for corrupted files.

use crate::*;
use motordiag_classify::*;

/// The error's message and those of its sources, joined by ": ".
fn chain(err: &dyn std::error::Error) -> String {
    let mut parts = vec![err.to_string()];
    let mut at = err.source();
    while let Some(e) = at {
        parts.push(e.to_string());
        at = e.source();
    }
    parts.join(": ")
}

#[test]
fn saved_and_loaded_models_predict_identically() {
    let data = blobs(3, 5, 4, 6, 3.0, 4);
    let probe = blobs(3, 5, 2, 5, 3.0, 99);
    for kind in ClassifierKind::ALL {
        let cfg = match kind {
            ClassifierKind::Svm => small_svm(),
            ClassifierKind::Nn => ClassifierConfig::Nn(NnConfig {
                hidden_units: 30,
                lambda_grid: vec![1e-2],
                ..NnConfig::default()
            }),
            k => ClassifierConfig::default_for(k),
        };
        let model = cfg.fit(&data).expect("fit");
        let file = ModelFile::new(model, serde_json::json!({"window_s": 1.0, "set": "ami"}));
        let mut bytes = Vec::new();
        file.write_to(&mut bytes).expect("write");
        let back = ModelFile::read_from(bytes.as_slice()).expect("read");
        assert_eq!(back, file, "{kind}: round trip changes the model");
        assert_eq!(back.feature_config["set"], "ami");
        let a = file.model.predict_dataset(&probe).expect("a");
        let b = back.model.predict_dataset(&probe).expect("b");
        assert_eq!(a, b, "{kind}");
    }
}

#[test]
fn training_is_deterministic() {
    let data = blobs(3, 5, 4, 6, 2.0, 5);
    let a = ModelFile::new(small_svm().fit(&data).expect("a"), serde_json::Value::Null);
    let b = ModelFile::new(small_svm().fit(&data).expect("b"), serde_json::Value::Null);
    assert_eq!(a.to_json().expect("a"), b.to_json().expect("b"));
}

#[test]
fn corrupted_or_foreign_model_files_are_typed_errors() {
    let data = blobs(2, 3, 3, 4, 3.0, 6);
    let file = ModelFile::new(small_svm().fit(&data).expect("fit"), serde_json::json!({}));
    let json = file.to_json().expect("json");
    // Truncated.
    assert!(matches!(
        ModelFile::from_json(&json[..json.len() / 2]),
        Err(ClassifyError::ModelJson(_))
    ));
    // Another version.
    let mut v: serde_json::Value = serde_json::from_str(&json).expect("value");
    v["format_version"] = serde_json::json!(2);
    assert!(matches!(
        ModelFile::from_json(&v.to_string()),
        Err(ClassifyError::UnsupportedModelVersion {
            found: 2,
            supported: 1
        })
    ));
    // Inconsistent: a scaler of the wrong length.
    let mut v: serde_json::Value = serde_json::from_str(&json).expect("value");
    v["model"]["scaler"]["mean"] = serde_json::json!([0.0]);
    let err = ModelFile::from_json(&v.to_string()).expect_err("must fail");
    assert!(chain(&err).contains("scaler"), "{}", chain(&err));
    // Inconsistent: a support-vector index past the matrix.
    let mut v: serde_json::Value = serde_json::from_str(&json).expect("value");
    v["model"]["classifier"]["machines"][0]["sv"][0] = serde_json::json!(100000);
    let err = ModelFile::from_json(&v.to_string()).expect_err("must fail");
    assert!(chain(&err).contains("support vectors"), "{}", chain(&err));
    // Wrong feature length at predict time.
    assert!(matches!(
        file.model.predict(&[1.0, 2.0]),
        Err(ClassifyError::FeatureLength {
            expected: 3,
            found: 2
        })
    ));
    assert!(matches!(
        file.model.predict(&[1.0, f64::NAN, 0.0]),
        Err(ClassifyError::NonFiniteInput { column: 1, .. })
    ));
}
