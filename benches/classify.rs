//! Benchmarks of motordiag-classify: training and per-window prediction on a realistic
//! feature matrix (600 windows × 101 AMI-like features, 4 classes; the same matrix as
//! `crates/classify/examples/libsvm_compare.rs`, which times LIBSVM side by side).
//!
//! `cargo bench --bench classify -- --warm-up-time 1 --measurement-time 3`

// criterion_group! generates an undocumented public function.
#![allow(missing_docs)]

use criterion::{criterion_group, criterion_main, Criterion};
use motordiag_classify::{ClassifierConfig, ClassifierKind, SvmConfig};

#[path = "../crates/classify/examples/common/synthetic.rs"]
mod synthetic;

use synthetic::synthetic;

fn fixed_svm() -> ClassifierConfig {
    ClassifierConfig::Svm(SvmConfig {
        c_grid: vec![10.0],
        gamma_relative_grid: vec![1.0],
        ..SvmConfig::default()
    })
}

fn bench_train(c: &mut Criterion) {
    let data = synthetic();
    let mut group = c.benchmark_group("classify/train_600x101_4class");
    group.sample_size(10);
    group.bench_function("svm_fixed_c_gamma", |b| {
        b.iter(|| fixed_svm().fit(&data).expect("fit"))
    });
    // The default search: 4 C × 4 γ, grouped 5-fold CV, then the refit (81 OvO fits).
    let grid = ClassifierConfig::Svm(SvmConfig::default());
    group.bench_function("svm_grid_4x4_cv5", |b| {
        b.iter(|| grid.fit(&data).expect("fit"))
    });
    for kind in [
        ClassifierKind::Knn,
        ClassifierKind::Lda,
        ClassifierKind::Tree,
    ] {
        let cfg = ClassifierConfig::default_for(kind);
        group.bench_function(kind.name(), |b| b.iter(|| cfg.fit(&data).expect("fit")));
    }
    group.finish();
}

fn bench_predict(c: &mut Criterion) {
    let data = synthetic();
    let mut group = c.benchmark_group("classify/predict_one_window_101");
    let svm = fixed_svm().fit(&data).expect("fit");
    let others = [
        ClassifierKind::Knn,
        ClassifierKind::Lda,
        ClassifierKind::Tree,
    ]
    .map(|k| (k, ClassifierConfig::default_for(k).fit(&data).expect("fit")));
    let models = std::iter::once((ClassifierKind::Svm, svm)).chain(others);
    for (kind, model) in models {
        let mut i = 0;
        group.bench_function(kind.name(), |b| {
            b.iter(|| {
                i = (i + 1) % data.len();
                model.predict(data.row(i)).expect("predict")
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench_train, bench_predict);
criterion_main!(benches);
