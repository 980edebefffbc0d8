//! Calibrated SVM probabilities: Platt's sigmoid against closed forms and known logistic
//! data, the pairwise coupling against a hand-solved 3-class system, and the whole chain
//! against Bayes posteriors of Gaussian classes.

use crate::*;
use motordiag_classify::*;

/// Standard normal draws (Box–Muller on a seeded ChaCha stream).
fn normal(rng: &mut ChaCha8Rng) -> f64 {
    Distribution::<f64>::sample(&StandardNormal, rng)
}

/// With only two distinct decision values the two-parameter sigmoid fits both empirical
/// (Platt-smoothed) rates exactly: at `f = v`, `p(v) = (m_v t₊ + (n_v − m_v) t₋) / n_v` with
/// `t₊ = (N₊+1)/(N₊+2)`, `t₋ = 1/(N₋+2)`, so `A v + B = ln((1 − p(v)) / p(v))` at `v = ±1`.
#[test]
fn platt_fit_recovers_closed_form_on_two_decision_values() {
    // f = +1: 30 positives, 10 negatives; f = −1: 5 positives, 25 negatives.
    let mut f = vec![];
    let mut y = vec![];
    for (v, pos, neg) in [(1.0, 30, 10), (-1.0, 5, 25)] {
        f.extend(std::iter::repeat_n(v, pos + neg));
        y.extend(std::iter::repeat_n(true, pos));
        y.extend(std::iter::repeat_n(false, neg));
    }
    let (n_pos, n_neg) = (35.0, 35.0);
    let (hi, lo) = ((n_pos + 1.0) / (n_pos + 2.0), 1.0 / (n_neg + 2.0));
    let p_plus = (30.0 * hi + 10.0 * lo) / 40.0;
    let p_minus = (5.0 * hi + 25.0 * lo) / 30.0;
    let logit = |p: f64| ((1.0 - p) / p).ln();
    let a = (logit(p_plus) - logit(p_minus)) / 2.0;
    let b = (logit(p_plus) + logit(p_minus)) / 2.0;
    let s = PlattSigmoid::fit(&f, &y).expect("fit");
    assert!((s.a - a).abs() < 1e-5, "A {} vs {a}", s.a);
    assert!((s.b - b).abs() < 1e-5, "B {} vs {b}", s.b);
    assert!((s.probability(1.0) - p_plus).abs() < 1e-6);
    assert!(s.a < 0.0);
    assert!(PlattSigmoid::fit(&f, &y[1..]).is_err());
    assert!(PlattSigmoid::fit(&[], &[]).is_err());
    assert!(PlattSigmoid::fit(&[f64::NAN], &[true]).is_err());
}

/// Labels drawn from a known sigmoid (A = −2, B = 0.5) over uniform decision values: the
/// maximum-likelihood fit recovers both within a few standard errors (n = 20 000; the target
/// smoothing moves them by O(1/n)).
#[test]
fn platt_fit_recovers_known_logistic_parameters() {
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let truth = PlattSigmoid { a: -2.0, b: 0.5 };
    let (mut f, mut y) = (vec![], vec![]);
    for _ in 0..20_000 {
        let v = rng.random_range(-3.0..3.0);
        f.push(v);
        y.push(rng.random::<f64>() < truth.probability(v));
    }
    let s = PlattSigmoid::fit(&f, &y).expect("fit");
    assert!((s.a - truth.a).abs() < 0.1, "A {}", s.a);
    assert!((s.b - truth.b).abs() < 0.08, "B {}", s.b);
    // Far out the probability saturates without overflow.
    assert_eq!(s.probability(1e6), 1.0);
    assert_eq!(s.probability(-1e6), 0.0);
}

/// Pairwise coupling (Wu, Lin & Weng method 2) against the exact minimiser of
/// `Σ_i Σ_{j≠i} (r_ji p_i − r_ij p_j)²` on the simplex, solved by hand: `Q p = β e`,
/// `eᵀp = 1`, with `Q_tt = Σ_{j≠t} r_jt²` and `Q_tj = −r_jt r_tj`, by Cramer's rule.
#[test]
fn pairwise_coupling_matches_hand_solved_three_class_system() {
    let r = vec![
        vec![0.0, 0.6, 0.7],
        vec![0.4, 0.0, 0.5],
        vec![0.3, 0.5, 0.0],
    ];
    // Q = [[.25, −.24, −.21], [−.24, .61, −.25], [−.21, −.25, .74]].
    let q = [
        [0.25, -0.24, -0.21],
        [-0.24, 0.61, -0.25],
        [-0.21, -0.25, 0.74],
    ];
    let det = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let mut x = [0.0; 3];
    for (c, xc) in x.iter_mut().enumerate() {
        let mut m = q;
        m.iter_mut().for_each(|row| row[c] = 1.0);
        *xc = det(m) / det(q);
    }
    let sum: f64 = x.iter().sum();
    let exact: Vec<f64> = x.iter().map(|v| v / sum).collect();
    // ≈ (0.4785, 0.2869, 0.2347).
    assert!((exact[0] - 0.4785).abs() < 1e-4, "{exact:?}");
    let p = couple_pairwise(&r).expect("couple");
    assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    for (a, b) in p.iter().zip(&exact) {
        // LIBSVM's stopping rule max_t |(Qp)_t − pᵀQp| < 0.005 / k leaves ~1e-3.
        assert!((a - b).abs() < 2e-3, "{p:?} vs {exact:?}");
    }
    // Consistent pairwise probabilities r_ij = p_i / (p_i + p_j) give p back.
    let truth = [0.5, 0.3, 0.15, 0.05];
    let r: Vec<Vec<f64>> = (0..4)
        .map(|i| (0..4).map(|j| truth[i] / (truth[i] + truth[j])).collect())
        .collect();
    let p = couple_pairwise(&r).expect("couple");
    for (a, b) in p.iter().zip(&truth) {
        assert!((a - b).abs() < 1e-3, "{p:?}");
    }
    assert!(couple_pairwise(&[vec![0.0, 1.5], vec![0.5, 0.0]]).is_err());
    assert!(couple_pairwise(&[vec![0.0, 0.5]]).is_err());
}

/// Points drawn from Gaussian classes with identity covariance and equal priors, each its
/// own group; the Bayes posterior is `softmax_c(μ_cᵀx − ‖μ_c‖²/2)`.
fn gaussian_classes(means: &[Vec<f64>], n_per_class: usize, seed: u64) -> Dataset {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let d = means[0].len();
    let (mut x, mut y) = (vec![], vec![]);
    for i in 0..n_per_class * means.len() {
        let c = i % means.len();
        x.push((0..d).map(|j| means[c][j] + normal(&mut rng)).collect());
        y.push(c);
    }
    let g = names("p", x.len());
    Dataset::new(x, y, names("c", means.len()), g, names("x", d)).expect("valid")
}

fn bayes_posterior(means: &[Vec<f64>], x: &[f64]) -> Vec<f64> {
    let logits: Vec<f64> = means
        .iter()
        .map(|m| {
            m.iter().zip(x).map(|(a, b)| a * b).sum::<f64>()
                - 0.5 * m.iter().map(|a| a * a).sum::<f64>()
        })
        .collect();
    let max = logits.iter().fold(f64::NEG_INFINITY, |a, &b| a.max(b));
    let e: Vec<f64> = logits.iter().map(|l| (l - max).exp()).collect();
    let s: f64 = e.iter().sum();
    e.iter().map(|v| v / s).collect()
}

/// Mean absolute error against the Bayes posterior over all classes, and the reliability
/// diagram of `P(class c)` over all classes in 10 bins: (bins with ≥ 200 predictions,
/// worst |mean predicted − observed frequency|).
fn calibration_errors(model: &Model, test: &Dataset, means: &[Vec<f64>]) -> (f64, usize, f64) {
    let preds = model.predict_dataset(test).expect("predict");
    let k = means.len();
    let mut mae = 0.0;
    let mut bins = vec![(0usize, 0.0f64, 0.0f64); 10];
    for (i, p) in preds.iter().enumerate() {
        assert!((p.probabilities.iter().sum::<f64>() - 1.0).abs() < 1e-9);
        let truth = bayes_posterior(means, test.row(i));
        for (c, (&q, &t)) in p.probabilities.iter().zip(&truth).enumerate() {
            mae += (q - t).abs();
            let b = ((q * 10.0) as usize).min(9);
            bins[b].0 += 1;
            bins[b].1 += q;
            bins[b].2 += f64::from(u8::from(test.labels()[i] == c));
        }
    }
    mae /= (preds.len() * k) as f64;
    let populated: Vec<_> = bins.iter().filter(|b| b.0 >= 200).collect();
    let worst = populated
        .iter()
        .map(|b| ((b.1 - b.2) / b.0 as f64).abs())
        .fold(0.0, f64::max);
    (mae, populated.len(), worst)
}

fn calibrated_svm() -> ClassifierConfig {
    ClassifierConfig::Svm(SvmConfig {
        c_grid: vec![1.0, 10.0],
        gamma_relative_grid: vec![0.3, 1.0],
        cv_folds: 3,
        ..SvmConfig::default()
    })
}

/// 1-D classes N(−1.5, 1) and N(+1.5, 1): the posterior is σ(3x). The calibrated SVM
/// probabilities on 20 000 held-out points stay within 0.03 of it on average (measured
/// 0.014), and the reliability diagram within 0.1 in every populated bin (measured 0.03).
///
/// Platt's sigmoid is monotone in the decision value, so it can only be as good as the
/// decision values' ordering and spread: at N(±1, 1) (Bayes accuracy 84 %) the hinge loss
/// flattens `f` to a plateau near ±1 beyond the overlap and the error rises to 0.09.
#[test]
fn svm_probabilities_match_bayes_posterior_in_1d() {
    let means = vec![vec![-1.5], vec![1.5]];
    let train = gaussian_classes(&means, 300, 1);
    let test = gaussian_classes(&means, 10_000, 2);
    let model = calibrated_svm().fit(&train).expect("fit");
    let TrainedClassifier::Svm(svm) = model.classifier() else {
        panic!("not an SVM")
    };
    assert!(svm.is_calibrated());
    let (mae, populated, worst) = calibration_errors(&model, &test, &means);
    eprintln!("1-D: MAE {mae:.4}, {populated} bins, worst {worst:.4}");
    assert!(mae < 0.03, "MAE {mae}");
    assert!(populated >= 8, "{populated} bins");
    assert!(worst <= 0.1, "reliability {worst}");
}

/// 2-D, three classes at the corners of a triangle of side 2: the coupled probabilities
/// against the 3-class softmax posterior (measured MAE 0.032, reliability 0.058).
#[test]
fn svm_probabilities_match_bayes_posterior_in_2d_three_classes() {
    let means = vec![vec![0.0, 0.0], vec![2.0, 0.0], vec![1.0, 3f64.sqrt()]];
    let train = gaussian_classes(&means, 200, 3);
    let test = gaussian_classes(&means, 4_000, 4);
    let model = calibrated_svm().fit(&train).expect("fit");
    let (mae, populated, worst) = calibration_errors(&model, &test, &means);
    eprintln!("2-D: MAE {mae:.4}, {populated} bins, worst {worst:.4}");
    assert!(mae < 0.05, "MAE {mae}");
    assert!(populated >= 6, "{populated} bins");
    assert!(worst <= 0.1, "reliability {worst}");
    // The predicted class is the argmax of the probabilities; the vote is kept.
    let preds = model.predict_dataset(&test).expect("predict");
    let mut differ = 0;
    for p in &preds {
        let best = (0..3)
            .max_by(|&a, &b| p.probabilities[a].total_cmp(&p.probabilities[b]))
            .expect("3 classes");
        assert_eq!(p.class, best);
        assert_eq!(p.confidence(), p.probabilities[p.class]);
        differ += usize::from(p.class != p.vote_class);
    }
    // Near the boundaries the two may disagree, but rarely.
    assert!(differ < preds.len() / 20, "{differ} disagreements");
}

/// Well-separated blobs: held-out windows get a calibrated probability above 0.9 for their
/// class (measured minimum 0.93: points sit near the margins `|f| ≈ 1`, the machine that
/// does not involve their class reads `f ≈ 0`, and Platt's targets cap each pairwise
/// probability at `(N₊ + 1)/(N₊ + 2)`), and an uncalibrated SVM (`probability: false`) falls
/// back to its soft votes.
#[test]
fn well_separated_points_read_above_ninety_percent() {
    let data = blobs(3, 4, 8, 8, 12.0, 11);
    let probe = blobs(3, 4, 2, 10, 12.0, 12);
    let model = small_svm().fit(&data).expect("fit");
    for (i, p) in model
        .predict_dataset(&probe)
        .expect("predict")
        .iter()
        .enumerate()
    {
        assert_eq!(p.class, probe.labels()[i]);
        assert!(p.probabilities[p.class] > 0.9, "{p:?}");
    }
    let plain = ClassifierConfig::Svm(SvmConfig {
        probability: false,
        c_grid: vec![1.0, 10.0],
        gamma_relative_grid: vec![0.3, 1.0],
        cv_folds: 3,
        ..SvmConfig::default()
    })
    .fit(&data)
    .expect("fit");
    let TrainedClassifier::Svm(svm) = plain.classifier() else {
        panic!("not an SVM")
    };
    assert!(!svm.is_calibrated());
    for p in plain.predict_dataset(&probe).expect("predict") {
        assert_eq!(p.probabilities, p.scores);
        assert_eq!(p.class, p.vote_class);
    }
}

/// A model file written before calibration (no `sigmoid` in the machines) still loads and
/// predicts with the soft votes; a calibrated one round-trips its sigmoids.
#[test]
fn model_files_without_sigmoids_load_and_fall_back_to_scores() {
    let data = blobs(3, 4, 6, 5, 3.0, 13);
    let file = ModelFile::new(
        small_svm().fit(&data).expect("fit"),
        serde_json::Value::Null,
    );
    let json = file.to_json().expect("json");
    let back = ModelFile::from_json(&json).expect("read");
    assert_eq!(back, file);
    let mut v: serde_json::Value = serde_json::from_str(&json).expect("value");
    let machines = v["model"]["classifier"]["machines"]
        .as_array_mut()
        .expect("machines");
    for m in machines.iter_mut() {
        assert!(m.get("sigmoid").is_some(), "calibrated file stores A, B");
        m.as_object_mut().expect("object").remove("sigmoid");
    }
    let old = ModelFile::from_json(&v.to_string()).expect("old file loads");
    for i in 0..data.len() {
        let p = old.model.predict(data.row(i)).expect("predict");
        assert_eq!(p.probabilities, p.scores);
        assert_eq!(p.class, p.vote_class);
    }
}

/// LDA's scores are its posteriors; kNN and the tree report vote fractions: for all three
/// the probabilities are the scores and the class the classifier's own.
#[test]
fn other_classifiers_report_their_scores_as_probabilities() {
    let data = blobs(3, 4, 4, 6, 2.0, 14);
    for kind in [
        ClassifierKind::Knn,
        ClassifierKind::Lda,
        ClassifierKind::Tree,
    ] {
        let model = ClassifierConfig::default_for(kind).fit(&data).expect("fit");
        for p in model.predict_dataset(&data).expect("predict") {
            assert_eq!(p.probabilities, p.scores, "{kind}");
            assert_eq!(p.class, p.vote_class, "{kind}");
        }
    }
}
