//! The wide neural network: a problem no linear rule solves, determinism down to the bytes,
//! and model-file round trips.

use crate::*;
use motordiag_classify::*;

/// XOR in 2-D: four clusters at (±1, ±1) with noise σ = 0.35, class 1 where the signs agree.
/// The classes have equal means, so every linear rule is near chance.
fn xor(n: usize, seed: u64) -> Dataset {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut x, mut y) = (vec![], vec![]);
    for i in 0..n {
        let (sx, sy) = (
            if i % 2 == 0 { 1.0 } else { -1.0 },
            if (i / 2) % 2 == 0 { 1.0 } else { -1.0 },
        );
        let row = vec![
            sx + 0.35 * Distribution::<f64>::sample(&StandardNormal, &mut rng),
            sy + 0.35 * Distribution::<f64>::sample(&StandardNormal, &mut rng),
        ];
        x.push(row);
        y.push(usize::from(sx * sy > 0.0));
    }
    let g = names("p", n);
    Dataset::new(x, y, names("c", 2), g, names("x", 2)).expect("valid")
}

fn accuracy(model: &Model, data: &Dataset) -> f64 {
    let preds = model.predict_dataset(data).expect("predict");
    let hits = preds
        .iter()
        .zip(data.labels())
        .filter(|(p, &t)| p.class == t)
        .count();
    hits as f64 / data.len() as f64
}

#[test]
fn network_solves_xor_that_lda_cannot() {
    let train = xor(200, 1);
    let test = xor(1000, 2);
    let lda = ClassifierConfig::default_for(ClassifierKind::Lda)
        .fit(&train)
        .expect("lda");
    // The default network (100 ReLU units, L-BFGS up to 1000 iterations) with a shorter
    // penalty search, to keep the test fast.
    let nn = ClassifierConfig::Nn(NnConfig {
        lambda_grid: vec![1e-2, 1e-1],
        cv_folds: 3,
        ..NnConfig::default()
    })
    .fit(&train)
    .expect("nn fit");
    let (a_lda, a_nn) = (accuracy(&lda, &test), accuracy(&nn, &test));
    assert!(a_lda < 0.6, "LDA {a_lda}");
    assert!(a_nn > 0.95, "NN {a_nn}");
    assert_eq!(nn.kind(), ClassifierKind::Nn);
    let TrainedClassifier::Nn(m) = nn.classifier() else {
        panic!("not a network")
    };
    assert_eq!(m.hidden_units(), 100);
    assert_eq!(m.search.len(), 2, "one CV score per λ");
    assert!(m.search.iter().any(|p| p.lambda == m.lambda));
    assert!(m.iterations >= 1 && m.iterations <= 1000);
    // Softmax outputs: probabilities equal scores and sum to 1.
    for p in nn.predict_dataset(&test).expect("predict").iter().take(50) {
        assert_eq!(p.probabilities, p.scores);
        assert!((p.scores.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert_eq!(p.class, p.vote_class);
    }
}

#[test]
fn network_training_is_deterministic_and_round_trips() {
    let data = blobs(3, 6, 4, 5, 2.0, 21);
    let cfg = ClassifierConfig::Nn(NnConfig {
        hidden_units: 20,
        lambda_grid: vec![1e-3, 1e-1],
        cv_folds: 3,
        seed: 5,
        ..NnConfig::default()
    });
    let a = ModelFile::new(cfg.fit(&data).expect("a"), serde_json::Value::Null);
    let b = ModelFile::new(cfg.fit(&data).expect("b"), serde_json::Value::Null);
    let (ja, jb) = (a.to_json().expect("a"), b.to_json().expect("b"));
    assert_eq!(ja, jb, "same data and seed, same bytes");
    let back = ModelFile::from_json(&ja).expect("read");
    assert_eq!(back, a);
    assert_eq!(
        back.model.predict_dataset(&data).expect("back"),
        a.model.predict_dataset(&data).expect("a")
    );
    // Another seed, other initial weights, other bytes.
    let other = ClassifierConfig::Nn(NnConfig {
        hidden_units: 20,
        lambda_grid: vec![1e-3, 1e-1],
        cv_folds: 3,
        seed: 6,
        ..NnConfig::default()
    });
    let c = ModelFile::new(other.fit(&data).expect("c"), serde_json::Value::Null);
    assert_ne!(c.to_json().expect("c"), ja);
    // A weight vector of the wrong length is a corrupt file.
    let mut v: serde_json::Value = serde_json::from_str(&ja).expect("value");
    v["model"]["classifier"]["params"]
        .as_array_mut()
        .expect("params")
        .pop();
    assert!(ModelFile::from_json(&v.to_string()).is_err());
    assert_eq!(v["model"]["classifier"]["kind"], "nn");
}
