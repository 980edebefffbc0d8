//! Bad hyper-parameters and bad datasets are typed errors that name the problem.

use crate::*;
use motordiag_classify::*;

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
