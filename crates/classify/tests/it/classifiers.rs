//! Each classifier on data with a known answer: separable blobs, closed-form duals, symmetric boundaries, and the scaler's training-only statistics.

use crate::*;
use motordiag_classify::*;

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
