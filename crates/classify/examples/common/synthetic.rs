//! The synthetic feature matrix shared by `benches/classify.rs` and the `libsvm_compare`
//! example (included by `#[path]`), so that both time the same data.

use motordiag_classify::Dataset;

// The matrix's draws are splitmix64's, as `docs/results.md`'s SVM and network timings were
// measured on them (see the file for why not rand_chacha).
#[path = "../../../../benches/common/splitmix64.rs"]
mod splitmix64;
use splitmix64::SplitMix64;

/// A standard normal by Box–Muller on [0, 1) uniforms, the smallest `u` raised to the
/// smallest positive double (this matrix's own draws, not the features bench's).
fn normal(rng: &mut SplitMix64) -> f64 {
    let u = rng.next_f64().max(f64::MIN_POSITIVE);
    let v = rng.next_f64();
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

/// 4 classes × 15 runs × 10 windows = 600 rows of 101 AMI-like features: a class-dependent
/// bump over the lags, a per-run offset, and AR(1) noise (adjacent lags correlated, ρ = 0.9).
pub fn synthetic() -> Dataset {
    let (k, runs, per_run, d) = (4, 15, 10, 101);
    let mut rng = SplitMix64(2024);
    let (mut x, mut y, mut g) = (vec![], vec![], vec![]);
    for c in 0..k {
        for r in 0..runs {
            let offset = 0.3 * normal(&mut rng);
            for _ in 0..per_run {
                let mut e = normal(&mut rng);
                let row = (0..d)
                    .map(|j| {
                        e = 0.9 * e + (1.0f64 - 0.81).sqrt() * normal(&mut rng);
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
