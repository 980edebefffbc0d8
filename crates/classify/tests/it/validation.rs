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
        ClassifierConfig::Nn(NnConfig {
            hidden_units: 0,
            ..NnConfig::default()
        }),
        ClassifierConfig::Nn(NnConfig {
            lambda_grid: vec![-1.0],
            ..NnConfig::default()
        }),
        ClassifierConfig::Nn(NnConfig {
            gradient_tolerance: 0.0,
            ..NnConfig::default()
        }),
        ClassifierConfig::Nn(NnConfig {
            max_iterations: 0,
            ..NnConfig::default()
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
    for kind in ClassifierKind::ALL {
        assert_eq!(kind.name().parse::<ClassifierKind>().expect("name"), kind);
        assert_eq!(
            ClassifierConfig::from_name(kind.name())
                .expect("config")
                .kind(),
            kind
        );
    }
    assert_eq!(
        "nn".parse::<ClassifierKind>().expect("nn"),
        ClassifierKind::Nn
    );
    let unknown = ClassifierConfig::from_name("wide-nn")
        .expect_err("unknown")
        .to_string();
    assert!(unknown.contains("nn, knn"), "{unknown}");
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

/// Each cause is reported once: wrapped errors keep their cause as `source()` and do not
/// repeat it in their own message.
#[test]
fn wrapped_causes_are_sources_not_repeated_in_messages() {
    let errors = [
        ClassifyError::from(std::io::Error::other("disk quota exceeded")),
        ClassifyError::from(linfa::Error::Parameters("min weight is negative".into())),
        ClassifyError::Network {
            source: "line search found no descent".into(),
        },
        ModelFile::from_json("{ not json").expect_err("bad json"),
    ];
    for err in &errors {
        let source = std::error::Error::source(err)
            .expect("has a source")
            .to_string();
        assert!(!source.is_empty());
        assert!(
            !err.to_string().contains(&source),
            "{err} repeats its source {source}"
        );
    }
}
