//! The synthetic feature matrix shared by `benches/classify.rs` and the `libsvm_compare`
//! example (included by `#[path]`), so that both time the same data.

use motordiag_classify::Dataset;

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
pub fn synthetic() -> Dataset {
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
