//! Side-by-side timing against LIBSVM: writes the bench's synthetic feature matrix
//! (standardised, so both solvers see identical inputs) to CSV and times our one-vs-one SVM
//! training at a fixed (C, γ).
//!
//! ```text
//! cargo run --release -p motordiag-classify --example libsvm_compare -- /tmp/svm_features.csv
//! /tmp/skl/bin/python crates/classify/scripts/libsvm_compare.py /tmp/svm_features.csv
//! ```

use std::io::Write;
use std::time::Instant;

use motordiag_classify::{ClassifierConfig, SvmConfig, TrainedClassifier};

#[path = "common/synthetic.rs"]
mod synthetic;

use synthetic::synthetic;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "/tmp/svm_features.csv".into());
    let data = synthetic();
    let (c, gamma_rel) = (10.0, 1.0);
    let gamma = gamma_rel / data.n_features() as f64;
    // LIBSVM's script trains without `-b 1`: no Platt sigmoids here either.
    let cfg = ClassifierConfig::Svm(SvmConfig {
        c_grid: vec![c],
        gamma_relative_grid: vec![gamma_rel],
        probability: false,
        ..SvmConfig::default()
    });
    // Standardise exactly as the model does, and write label + features.
    let model = cfg.fit(&data)?;
    let scaler = model.scaler().clone();
    let mut out = std::io::BufWriter::new(std::fs::File::create(&path)?);
    let mut z = vec![0.0; data.n_features()];
    for i in 0..data.len() {
        scaler.transform_into(data.row(i), &mut z);
        write!(out, "{}", data.labels()[i])?;
        for v in &z {
            write!(out, ",{v:.17e}")?;
        }
        writeln!(out)?;
    }
    out.flush()?;
    // Time training: best of 7 and median, single thread and default pool.
    let reps = 7;
    for threads in [1usize, 0] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()?;
        let mut times: Vec<f64> = (0..reps)
            .map(|_| {
                let t = Instant::now();
                let m = pool.install(|| cfg.fit(&data)).expect("fit");
                std::hint::black_box(&m);
                t.elapsed().as_secs_f64() * 1e3
            })
            .collect();
        times.sort_by(f64::total_cmp);
        let label = if threads == 1 {
            "1 thread"
        } else {
            "all cores"
        };
        println!(
            "ours ({label}): train 600x101, 4 classes, C={c}, gamma={gamma:.6}: best {:.2} ms, median {:.2} ms",
            times[0],
            times[reps / 2]
        );
    }
    // All cores, best and median of 3: the fixed (C, γ) with Platt sigmoids (five more
    // binary fits per pair), the default search (4 C × 4 γ, grouped 5-fold CV, refit,
    // sigmoids: what `train` runs), and the wide network (100 ReLU units, λ by grouped
    // 5-fold CV over 4 values, refit; L-BFGS up to 1000 iterations).
    let calibrated = ClassifierConfig::Svm(SvmConfig {
        c_grid: vec![c],
        gamma_relative_grid: vec![gamma_rel],
        ..SvmConfig::default()
    });
    let runs = [
        ("svm fixed C, gamma + Platt sigmoids", calibrated),
        (
            "svm default grid 4x4, 5-fold grouped CV + refit + sigmoids",
            ClassifierConfig::Svm(SvmConfig::default()),
        ),
        (
            "nn 100 ReLU, lambda grid 4, 5-fold grouped CV + refit",
            ClassifierConfig::from_name("nn")?,
        ),
    ];
    for (label, cfg) in runs {
        let mut last = None;
        let mut times: Vec<f64> = (0..3)
            .map(|_| {
                let t = Instant::now();
                let m = cfg.fit(&data).expect("fit");
                let ms = t.elapsed().as_secs_f64() * 1e3;
                last = Some(m);
                ms
            })
            .collect();
        times.sort_by(f64::total_cmp);
        let m = last.expect("three fits");
        let hits = m
            .predict_dataset(&data)?
            .iter()
            .zip(data.labels())
            .filter(|(p, &l)| p.class == l)
            .count();
        let extra = match m.classifier() {
            TrainedClassifier::Nn(nn) => format!(
                ", lambda {:.2e}, {} L-BFGS iterations in the refit",
                nn.lambda, nn.iterations
            ),
            _ => String::new(),
        };
        println!(
            "ours (all cores): {label}: best {:.1} ms, median {:.1} ms; training accuracy {:.3}{extra}",
            times[0],
            times[1],
            hits as f64 / data.len() as f64
        );
    }
    let TrainedClassifier::Svm(svm) = model.classifier() else {
        unreachable!("configured as SVM")
    };
    let preds = model.predict_dataset(&data)?;
    let acc = preds
        .iter()
        .zip(data.labels())
        .filter(|(p, &l)| p.class == l)
        .count() as f64
        / data.len() as f64;
    // FNV-1a of the model file: equal across builds (debug/release) and machines when the
    // training arithmetic is reproducible.
    let json =
        motordiag_classify::ModelFile::new(model.clone(), serde_json::Value::Null).to_json()?;
    let hash = json.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
        (h ^ b as u64).wrapping_mul(0x100_0000_01b3)
    });
    println!(
        "ours: {} distinct support vectors, training accuracy {:.4}, model hash {hash:016x}; wrote {path}",
        svm.n_support_vectors(),
        acc
    );
    Ok(())
}
