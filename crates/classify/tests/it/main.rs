//! Tests of motordiag-classify that can fail: closed forms, hand-computed metrics, leakage
//! checks, round trips and error paths.

mod calibration;
mod classifiers;
mod metrics;
mod model_file;
mod nn;
mod splits;
mod validation;

use motordiag_classify::{ClassifierConfig, Dataset, SvmConfig};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

pub(crate) fn names(prefix: &str, n: usize) -> Vec<String> {
    (0..n).map(|i| format!("{prefix}{i}")).collect()
}

/// `k` Gaussian blobs in `d` dimensions, `runs` groups per class of `per_run` windows each;
/// class centres `sep` apart along separate axes, unit noise. Each run gets its own small
/// offset, as a real log would.
pub(crate) fn blobs(
    k: usize,
    d: usize,
    runs: usize,
    per_run: usize,
    sep: f64,
    seed: u64,
) -> Dataset {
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

pub(crate) fn small_svm() -> ClassifierConfig {
    ClassifierConfig::Svm(SvmConfig {
        c_grid: vec![1.0, 10.0],
        gamma_relative_grid: vec![0.3, 1.0],
        cv_folds: 3,
        ..SvmConfig::default()
    })
}

pub(crate) fn random_groups(n: usize, n_groups: usize, seed: u64) -> (Vec<usize>, Vec<String>) {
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
