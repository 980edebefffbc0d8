//! Benchmarks of motordiag-classify: training and per-window prediction on a realistic
//! feature matrix (600 windows × 101 AMI-like features, 4 classes; the same matrix as
//! `crates/classify/examples/libsvm_compare.rs`, which times LIBSVM side by side).
//!
//! `cargo bench --bench classify -- --warm-up-time 1 --measurement-time 3`

// criterion_group! generates an undocumented public function.
#![allow(missing_docs)]

use criterion::{criterion_group, criterion_main, Criterion};
use motordiag_classify::{ClassifierConfig, ClassifierKind, Dataset, SvmConfig};

/// SplitMix64: a tiny seeded generator, so that the bench and this example need no extra
/// dependencies and produce the same matrix.
struct SplitMix(u64);
impl SplitMix {
    fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        let u = self.next_f64().max(f64::MIN_POSITIVE);
        let v = self.next_f64();
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

/// 4 classes × 15 runs × 10 windows = 600 rows of 101 AMI-like features: a class-dependent
/// bump over the lags, a per-run offset, and AR(1) noise (adjacent lags correlated, ρ = 0.9).
fn synthetic() -> Dataset {
    let (k, runs, per_run, d) = (4, 15, 10, 101);
    let mut rng = SplitMix(2024);
    let (mut x, mut y, mut g) = (vec![], vec![], vec![]);
    for c in 0..k {
        for r in 0..runs {
            let offset = 0.3 * rng.normal();
            for _ in 0..per_run {
                let mut e = rng.normal();
                let row = (0..d)
                    .map(|j| {
                        e = 0.9 * e + (1.0f64 - 0.81).sqrt() * rng.normal();
                        let bump = (-((j as f64 - 50.0) / 20.0).powi(2)).exp();
                        0.6 * c as f64 * bump + offset + e
                    })
                    .collect();
                x.push(row);
                y.push(c);
                g.push(format!("c{c}r{r}"));
            }
        }
    }
    let names = |p: &str, n: usize| (0..n).map(|i| format!("{p}{i}")).collect();
    Dataset::new(x, y, names("class", k), g, names("ami", d)).expect("valid synthetic data")
}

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
