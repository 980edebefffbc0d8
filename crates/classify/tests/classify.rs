//! Tests of motordiag-classify that can fail: closed forms, hand-computed metrics, leakage
//! checks, round trips and error paths.

use motordiag_classify::{
    detection_at_false_alarm, evaluate_folds, group_k_fold, hold_out_keys, leave_one_key_out,
    ClassifierConfig, ClassifierKind, ClassifyError, ConfusionMatrix, Dataset, EvaluationOptions,
    KnnConfig, LdaConfig, Metrics, ModelFile, SvmConfig, TrainedClassifier, TreeConfig,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

fn names(prefix: &str, n: usize) -> Vec<String> {
    (0..n).map(|i| format!("{prefix}{i}")).collect()
}

/// `k` Gaussian blobs in `d` dimensions, `runs` groups per class of `per_run` windows each;
/// class centres `sep` apart along separate axes, unit noise. Each run gets its own small
/// offset, as a real log would.
fn blobs(k: usize, d: usize, runs: usize, per_run: usize, sep: f64, seed: u64) -> Dataset {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut x, mut y, mut g) = (vec![], vec![], vec![]);
    for c in 0..k {
        for r in 0..runs {
            let offset: Vec<f64> = (0..d)
                .map(|_| 0.2 * rng.sample::<f64, _>(StandardNormal))
                .collect();
            for _ in 0..per_run {
                let row: Vec<f64> = (0..d)
                    .map(|j| {
                        let centre = if j == c { sep } else { 0.0 };
                        centre + offset[j] + Distribution::<f64>::sample(&StandardNormal, &mut rng)
                    })
                    .collect();
                x.push(row);
                y.push(c);
                g.push(format!("c{c}r{r}"));
            }
        }
    }
    Dataset::new(x, y, names("class", k), g, names("f", d)).expect("valid blobs")
}

fn small_svm() -> ClassifierConfig {
    ClassifierConfig::Svm(SvmConfig {
        c_grid: vec![1.0, 10.0],
        gamma_relative_grid: vec![0.3, 1.0],
        cv_folds: 3,
        ..SvmConfig::default()
    })
}

#[test]
fn well_separated_blobs_svm_near_perfect_and_knn_agrees() {
    let data = blobs(4, 12, 6, 10, 8.0, 1);
    let folds = group_k_fold(data.labels(), data.groups(), 3, 7).expect("folds");
    let opts = EvaluationOptions::default();
    let svm =
        evaluate_folds(&small_svm().check().expect("ok"), &data, &folds, &opts).expect("svm cv");
    let knn = evaluate_folds(
        &ClassifierConfig::from_name("knn")
            .expect("knn")
            .check()
            .expect("ok"),
        &data,
        &folds,
        &opts,
    )
    .expect("knn cv");
    assert!(svm.report.metrics.accuracy >= 0.98, "{:?}", svm.report);
    assert!(knn.report.metrics.accuracy >= 0.98, "{:?}", knn.report);
    // Same folds, same order of test predictions: compare sample by sample.
    let agree = svm
        .predictions
        .iter()
        .zip(&knn.predictions)
        .inspect(|(a, b)| assert_eq!(a.index, b.index))
        .filter(|(a, b)| a.prediction.class == b.prediction.class)
        .count();
    assert!(agree as f64 >= 0.98 * data.len() as f64, "agree {agree}");
    // Every sample tested exactly once; scores are distributions.
    assert_eq!(svm.report.n_test, data.len());
    for p in &svm.predictions {
        let s: f64 = p.prediction.scores.iter().sum();
        assert!((s - 1.0).abs() < 1e-12, "scores sum {s}");
    }
    // Faults far from healthy: detection at 1 % false alarms is (near) complete.
    let det = svm.report.detection.expect("detection");
    assert!(det.false_alarm_rate <= 0.01);
    assert!(det.detection_rate >= 0.98, "{det:?}");
}

#[test]
fn lda_and_tree_learn_separable_blobs() {
    let data = blobs(3, 6, 5, 8, 8.0, 2);
    let folds = group_k_fold(data.labels(), data.groups(), 5, 3).expect("folds");
    for kind in [ClassifierKind::Lda, ClassifierKind::Tree] {
        let cfg = ClassifierConfig::default_for(kind).check().expect("ok");
        let cv = evaluate_folds(&cfg, &data, &folds, &EvaluationOptions::default()).expect("cv");
        assert!(
            cv.report.metrics.accuracy >= 0.95,
            "{kind}: {:?}",
            cv.report.metrics
        );
    }
}

/// Two training points, hard margin: the dual has the closed form α = 1 / (1 − k),
/// ρ = 0, with k = exp(−γ‖x₁ − x₂‖²), so f(z) = (K(z₁, z) − K(z₂, z)) / (1 − k).
#[test]
fn two_point_svm_matches_closed_form_dual() {
    let data = Dataset::new(
        vec![vec![0.0], vec![2.0]],
        vec![0, 1],
        names("c", 2),
        names("g", 2),
        names("f", 1),
    )
    .expect("valid");
    let gamma = 0.2;
    let cfg = ClassifierConfig::Svm(SvmConfig {
        c_grid: vec![1e3],
        gamma_relative_grid: vec![gamma], // one feature: γ = gamma_relative
        tolerance: 1e-10,
        ..SvmConfig::default()
    });
    let model = cfg.fit(&data).expect("fit");
    // Standardised: mean 1, std 1, so the points are z = -1 and z = +1.
    assert_eq!(model.scaler().mean, vec![1.0]);
    assert_eq!(model.scaler().std, vec![1.0]);
    let TrainedClassifier::Svm(svm) = model.classifier() else {
        panic!("not an SVM")
    };
    let k12 = (-gamma * 4.0f64).exp();
    for z in [-1.5, -1.0, -0.3, 0.0, 0.4, 1.0, 2.0] {
        let kern = |c: f64| (-gamma * (z - c) * (z - c)).exp();
        let expect = (kern(-1.0) - kern(1.0)) / (1.0 - k12);
        let dv = svm.decision_values(&[z]);
        assert_eq!(dv.len(), 1);
        assert_eq!((dv[0].0, dv[0].1), (0, 1));
        assert!(
            (dv[0].2 - expect).abs() < 1e-6,
            "z={z}: {} vs {expect}",
            dv[0].2
        );
    }
    assert_eq!(model.predict(&[0.5]).expect("p").class, 0);
    assert_eq!(model.predict(&[1.5]).expect("p").class, 1);
}

/// Equal-variance, equal-prior 1-D classes at −2 and +2: the LDA boundary is at 0.
#[test]
fn lda_boundary_at_midpoint_for_symmetric_classes() {
    let x: Vec<Vec<f64>> = [-3.0, -2.0, -1.0, 1.0, 2.0, 3.0]
        .iter()
        .map(|&v| vec![v])
        .collect();
    let data = Dataset::new(
        x,
        vec![0, 0, 0, 1, 1, 1],
        names("c", 2),
        names("g", 6),
        names("f", 1),
    )
    .expect("valid");
    let m = ClassifierConfig::Lda(LdaConfig { shrinkage: 0.5 })
        .fit(&data)
        .expect("fit");
    let p0 = m.predict(&[0.0]).expect("p");
    assert!((p0.scores[0] - 0.5).abs() < 1e-12, "{p0:?}");
    assert_eq!(m.predict(&[-0.01]).expect("p").class, 0);
    assert_eq!(m.predict(&[0.01]).expect("p").class, 1);
}

/// truth  = [0,0,0,0,1,1,1,2,2,2], pred = [0,0,1,2,1,1,0,2,2,2]
/// class 0: TP 2, FP 1 (a 1 called 0), FN 2 → P 2/3, R 1/2, F1 4/7
/// class 1: TP 2, FP 1, FN 1 → P 2/3, R 2/3, F1 2/3
/// class 2: TP 3, FP 1, FN 0 → P 3/4, R 1,   F1 6/7
#[test]
fn metrics_equal_hand_computed_values() {
    let truth = [0, 0, 0, 0, 1, 1, 1, 2, 2, 2];
    let pred = [0, 0, 1, 2, 1, 1, 0, 2, 2, 2];
    let cm = ConfusionMatrix::new(&names("c", 3), &truth, &pred).expect("cm");
    assert_eq!(cm.counts, vec![vec![2, 1, 1], vec![1, 2, 0], vec![0, 0, 3]]);
    let m = Metrics::from_confusion(&cm);
    let close = |a: f64, b: f64| assert!((a - b).abs() < 1e-12, "{a} vs {b}");
    close(m.accuracy, 0.7);
    close(m.precision, (2.0 / 3.0 + 2.0 / 3.0 + 0.75) / 3.0);
    close(m.recall, (0.5 + 2.0 / 3.0 + 1.0) / 3.0);
    close(m.balanced_accuracy, (0.5 + 2.0 / 3.0 + 1.0) / 3.0);
    close(m.f1, (4.0 / 7.0 + 2.0 / 3.0 + 6.0 / 7.0) / 3.0);
    close(m.per_class[2].precision, 0.75);
    assert_eq!(m.per_class[0].support, 4);
}

#[test]
fn absent_class_is_left_out_of_macro_averages() {
    // Class 2 neither occurs nor is predicted: averages run over classes 0 and 1.
    let cm = ConfusionMatrix::new(&names("c", 3), &[0, 0, 1, 1], &[0, 1, 1, 1]).expect("cm");
    let m = Metrics::from_confusion(&cm);
    assert!((m.recall - (0.5 + 1.0) / 2.0).abs() < 1e-12);
    assert!((m.precision - (1.0 + 2.0 / 3.0) / 2.0).abs() < 1e-12);
}

#[test]
fn detection_threshold_is_set_on_healthy_scores() {
    // 10 healthy scores 0.0..0.9; at 10 % false alarms one may lie above the threshold,
    // so the threshold is the second largest, 0.8.
    let healthy: Vec<f64> = (0..10).map(|i| i as f64 / 10.0).collect();
    let faulty = [0.85, 0.95, 0.8, 0.5];
    let d = detection_at_false_alarm(&healthy, &faulty, 0.1).expect("det");
    assert_eq!(d.threshold, 0.8);
    assert!((d.false_alarm_rate - 0.1).abs() < 1e-12);
    assert!((d.detection_rate - 0.5).abs() < 1e-12); // 0.85 and 0.95; a tie at 0.8 is missed
                                                     // At 0 % no healthy sample may alarm: threshold is the maximum.
    let d0 = detection_at_false_alarm(&healthy, &faulty, 0.0).expect("det");
    assert_eq!(d0.threshold, 0.9);
    assert_eq!(d0.false_alarm_rate, 0.0);
    assert!((d0.detection_rate - 0.25).abs() < 1e-12);
    assert!(matches!(
        detection_at_false_alarm(&[], &faulty, 0.01),
        Err(ClassifyError::DetectionNeedsBoth { .. })
    ));
    assert!(detection_at_false_alarm(&healthy, &faulty, 1.0).is_err());
}

fn random_groups(n: usize, n_groups: usize, seed: u64) -> (Vec<usize>, Vec<String>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let groups: Vec<String> = (0..n)
        .map(|_| format!("g{}", rng.random_range(0..n_groups)))
        .collect();
    // Labels tied to the group, as one log has one condition.
    let labels = groups
        .iter()
        .map(|g| g[1..].parse::<usize>().expect("number") % 3)
        .collect();
    (labels, groups)
}

#[test]
fn group_k_fold_never_leaks_a_group_and_is_deterministic() {
    for seed in 0..20 {
        let (labels, groups) = random_groups(300, 17, seed);
        let folds = group_k_fold(&labels, &groups, 5, seed).expect("folds");
        assert_eq!(folds.len(), 5);
        let mut tested = vec![0usize; labels.len()];
        for f in &folds {
            let train_groups: std::collections::HashSet<&String> =
                f.train.iter().map(|&i| &groups[i]).collect();
            for &i in &f.test {
                tested[i] += 1;
                assert!(
                    !train_groups.contains(&groups[i]),
                    "group {} leaks",
                    groups[i]
                );
            }
            assert_eq!(f.train.len() + f.test.len(), labels.len());
        }
        assert!(tested.iter().all(|&t| t == 1), "every sample tested once");
        assert_eq!(
            folds,
            group_k_fold(&labels, &groups, 5, seed).expect("again")
        );
    }
    let (labels, groups) = random_groups(300, 17, 1);
    assert_ne!(
        group_k_fold(&labels, &groups, 5, 1).expect("a"),
        group_k_fold(&labels, &groups, 5, 2).expect("b"),
        "the seed should change the deal"
    );
    assert!(matches!(
        group_k_fold(&labels, &groups, 40, 0),
        Err(ClassifyError::TooFewGroups { folds: 40, .. })
    ));
}

#[test]
fn leave_one_key_out_and_hold_out_keys_split_by_key() {
    let keys: Vec<String> = ["20", "30", "20", "50", "30", "40"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let folds = leave_one_key_out(&keys).expect("folds");
    assert_eq!(
        folds.iter().map(|f| f.name.as_str()).collect::<Vec<_>>(),
        ["20", "30", "40", "50"]
    );
    for f in &folds {
        assert!(f.test.iter().all(|&i| keys[i] == f.name));
        assert!(f.train.iter().all(|&i| keys[i] != f.name));
    }
    let h = hold_out_keys(&keys, &["30".into(), "40".into()]).expect("split");
    assert_eq!(h.test, vec![1, 4, 5]);
    assert_eq!(h.train, vec![0, 2, 3]);
    assert!(matches!(
        hold_out_keys(&keys, &["60".into()]),
        Err(ClassifyError::EmptySplitSide { side: "test", .. })
    ));
}

#[test]
fn saved_and_loaded_models_predict_identically() {
    let data = blobs(3, 5, 4, 6, 3.0, 4);
    let probe = blobs(3, 5, 2, 5, 3.0, 99);
    for kind in ClassifierKind::ALL {
        let cfg = match kind {
            ClassifierKind::Svm => small_svm(),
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
    assert!(err.to_string().contains("scaler"), "{err}");
    // Inconsistent: a support-vector index past the matrix.
    let mut v: serde_json::Value = serde_json::from_str(&json).expect("value");
    v["model"]["classifier"]["machines"][0]["sv"][0] = serde_json::json!(100000);
    let err = ModelFile::from_json(&v.to_string()).expect_err("must fail");
    assert!(err.to_string().contains("support vectors"), "{err}");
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

#[test]
fn bad_hyper_parameters_are_rejected_before_fitting() {
    let bad = [
        ClassifierConfig::Svm(SvmConfig {
            c_grid: vec![1.0, 0.0],
            ..SvmConfig::default()
        }),
        ClassifierConfig::Svm(SvmConfig {
            c_grid: vec![-1.0],
            ..SvmConfig::default()
        }),
        ClassifierConfig::Svm(SvmConfig {
            gamma_relative_grid: vec![0.0],
            ..SvmConfig::default()
        }),
        ClassifierConfig::Svm(SvmConfig {
            gamma_relative_grid: vec![f64::NAN],
            ..SvmConfig::default()
        }),
        ClassifierConfig::Knn(KnnConfig { k: 0 }),
        ClassifierConfig::Lda(LdaConfig { shrinkage: 0.0 }),
        ClassifierConfig::Tree(TreeConfig {
            max_depth: 0,
            ..TreeConfig::default()
        }),
    ];
    for cfg in bad {
        let err = cfg.clone().check().expect_err("must be rejected");
        assert!(
            matches!(err, ClassifyError::InvalidParameter { .. }),
            "{cfg:?}: {err}"
        );
    }
    assert!(matches!(
        ClassifierConfig::from_name("wide-nn"),
        Err(ClassifyError::UnknownClassifier { .. })
    ));
    assert_eq!(
        "SVM".parse::<ClassifierKind>().expect("svm"),
        ClassifierKind::Svm
    );
}

#[test]
fn dataset_validation_names_the_problem() {
    let ok = || {
        (
            vec![vec![1.0, 2.0], vec![3.0, 4.0]],
            vec![0, 1],
            names("c", 2),
            names("g", 2),
            names("f", 2),
        )
    };
    let (x, y, c, g, f) = ok();
    assert!(Dataset::new(x, y, c, g, f).is_ok());
    let (mut x, y, c, g, f) = ok();
    x[1].pop();
    assert!(matches!(
        Dataset::new(x, y, c, g, f),
        Err(ClassifyError::RaggedRow { row: 1, .. })
    ));
    let (mut x, y, c, g, f) = ok();
    x[0][1] = f64::INFINITY;
    assert!(matches!(
        Dataset::new(x, y, c, g, f),
        Err(ClassifyError::NonFinite {
            row: 0,
            column: 1,
            ..
        })
    ));
    let (x, y, _, g, f) = ok();
    assert!(matches!(
        Dataset::new(x, y, names("c", 1), g, f),
        Err(ClassifyError::TooFewClasses { found: 1 })
    ));
    let (x, _, c, g, f) = ok();
    assert!(matches!(
        Dataset::new(x, vec![0, 2], c, g, f),
        Err(ClassifyError::LabelOutOfRange { label: 2, .. })
    ));
    let (x, y, c, _, f) = ok();
    assert!(matches!(
        Dataset::new(x, y, c, names("g", 3), f),
        Err(ClassifyError::LengthMismatch { what: "groups", .. })
    ));
}

#[test]
fn scaler_is_fitted_on_training_rows_only() {
    let data = blobs(2, 3, 4, 5, 3.0, 8);
    let folds = group_k_fold(data.labels(), data.groups(), 4, 1).expect("folds");
    let train = data.subset(&folds[0].train).expect("train");
    let model = ClassifierConfig::Knn(KnnConfig { k: 3 })
        .fit(&train)
        .expect("fit");
    for j in 0..3 {
        let col: Vec<f64> = folds[0].train.iter().map(|&i| data.row(i)[j]).collect();
        let mean = col.iter().sum::<f64>() / col.len() as f64;
        let var = col.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / col.len() as f64;
        assert!((model.scaler().mean[j] - mean).abs() < 1e-12);
        assert!((model.scaler().std[j] - var.sqrt()).abs() < 1e-12);
    }
}
