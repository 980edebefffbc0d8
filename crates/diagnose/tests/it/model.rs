//! Loading a model checks every field and names the wrong one.

use motordiag_diagnose::{DiagnosisModel, BUILTIN_MODEL_JSON};

/// The built-in model's JSON with `edit` applied.
fn edited(edit: impl FnOnce(&mut serde_json::Value)) -> String {
    let mut v: serde_json::Value = serde_json::from_str(BUILTIN_MODEL_JSON).expect("json");
    edit(&mut v);
    serde_json::to_string(&v).expect("json")
}

fn load_error(text: &str) -> String {
    let e = DiagnosisModel::from_json(text, "m.json").expect_err("refused");
    let mut s = e.to_string();
    let mut src = std::error::Error::source(&e);
    while let Some(c) = src {
        s.push_str(": ");
        s.push_str(&c.to_string());
        src = c.source();
    }
    s
}

#[test]
fn the_builtin_model_round_trips() {
    let m = DiagnosisModel::builtin();
    let again = DiagnosisModel::from_json(&m.to_json().expect("json"), "again").expect("loads");
    assert_eq!(again.to_json().expect("json"), m.to_json().expect("json"));
    assert_eq!(m.version(), 1);
    assert_eq!(m.class_names()[m.healthy_class()], "healthy");
}

#[test]
fn a_model_without_a_healthy_class_is_refused() {
    let text = edited(|v| {
        v["model"]["class_names"][0] = "mu1".into();
        v["feature_config"]["healthy_label"] = serde_json::Value::Null;
    });
    let e = load_error(&text);
    assert!(
        e.contains("m.json") && e.contains("model.class_names") && e.contains("no healthy class"),
        "{e}"
    );
}

#[test]
fn unordered_supply_range_is_refused() {
    let text = edited(|v| {
        v["feature_config"]["supply_hz_min"] = 60.0.into();
        v["feature_config"]["supply_hz_max"] = 20.0.into();
    });
    let e = load_error(&text);
    assert!(
        e.contains("supply_hz_min/max") && e.contains("ordered"),
        "{e}"
    );
}

#[test]
fn feature_names_must_be_those_of_the_feature_set() {
    let text = edited(|v| {
        v["model"]["feature_names"][2] = "twice_f_abs".into();
    });
    let e = load_error(&text);
    assert!(e.contains("model.feature_names"), "{e}");
}

#[test]
fn an_absurd_window_is_refused_before_anything_is_allocated() {
    let text = edited(|v| {
        v["feature_config"]["features"]["config"]["window"]["length"] =
            serde_json::json!({"seconds": 1e9});
    });
    let e = load_error(&text);
    assert!(
        e.contains("window.length") && e.contains("at most 600"),
        "{e}"
    );
}

#[test]
fn unknown_labels_and_garbage_are_refused_with_the_source_named() {
    let text = edited(|v| v["model"]["class_names"][1] = "sick".into());
    let e = load_error(&text);
    assert!(e.contains("\"sick\""), "{e}");
    let e = load_error("{ not json");
    assert!(
        e.starts_with("the model m.json is not a motordiag model file"),
        "{e}"
    );
}

#[test]
fn duplicate_classes_and_missing_machines_are_refused() {
    // Every class named healthy: the votes of the fault classes would read healthy.
    let text = edited(|v| {
        for c in v["model"]["class_names"].as_array_mut().expect("names") {
            *c = "healthy".into();
        }
    });
    let e = load_error(&text);
    assert!(
        e.contains("model.class_names") && e.contains("twice"),
        "{e}"
    );
    // One machine of the six one-vs-one pairs dropped.
    let text = edited(|v| {
        v["model"]["classifier"]["machines"]
            .as_array_mut()
            .expect("machines")
            .pop();
    });
    let e = load_error(&text);
    assert!(
        e.contains("5 binary machines") && e.contains("needs 6"),
        "{e}"
    );
}
