//! The Park's vector locus as an ellipse: its axis ratio by principal component analysis.
//!
//! For `n` points `(x_i, y_i)` with means `(x̄, ȳ)`, the sample covariance is
//!
//! ```text
//! C = [[s_xx, s_xy], [s_xy, s_yy]],   s_xy = (1/n) Σ (x_i - x̄)(y_i - ȳ)
//! ```
//!
//! and its eigenvalues, in closed form for a symmetric 2 × 2 matrix,
//!
//! ```text
//! λ± = (s_xx + s_yy)/2 ± sqrt(((s_xx - s_yy)/2)² + s_xy²).
//! ```
//!
//! A point that runs uniformly in phase round an ellipse with semi-axes `a ≥ b` (any centre,
//! any orientation), over a whole number of turns, has `λ+ = a²/2` and `λ- = b²/2`, so
//! `sqrt(λ+/λ-) = a/b` exactly. The Park's vector of a motor in steady state is such a point
//! (it turns at the supply frequency), so over whole supply periods the ratio is the locus's
//! axis ratio: 1 for a circle (a healthy, balanced motor) and growing with the negative
//! sequence component that an inter-turn fault adds. Over a fraction of a period the estimate
//! is biased; use whole periods (at 10 kHz one second holds 20–50 of them, the error of the
//! last partial turn is then below a few per cent).
//!
//! PCA was chosen over an algebraic (conic least-squares) fit because it needs no matrix
//! solve, cannot return a hyperbola, and is exact for the uniform-phase case above.

use super::ReportError;

/// Axis ratio `sqrt(λmax / λmin) ≥ 1` of the points `(x[i], y[i])` by PCA (see the module
/// page). Units cancel: any consistent unit (amperes for a Park's vector locus) gives the
/// same ratio.
///
/// # Errors
/// [`ReportError::LengthMismatch`] if `x` and `y` differ in length,
/// [`ReportError::TooFewPoints`] below 3 points, [`ReportError::NonFinite`] for a NaN or
/// infinite coordinate, and [`ReportError::DegenerateLocus`] if the points lie on a line or a
/// single point (the smaller eigenvalue is not positive).
pub fn axis_ratio(x: &[f64], y: &[f64]) -> Result<f64, ReportError> {
    const WHAT: &str = "Park's vector locus";
    if x.len() != y.len() {
        return Err(ReportError::LengthMismatch {
            what: WHAT,
            expected: x.len(),
            found: y.len(),
        });
    }
    if x.len() < 3 {
        return Err(ReportError::TooFewPoints {
            what: WHAT,
            needed: 3,
            found: x.len(),
        });
    }
    if let Some(index) = x.iter().chain(y).position(|v| !v.is_finite()) {
        return Err(ReportError::NonFinite {
            what: WHAT,
            index: index % x.len(),
        });
    }
    let n = x.len() as f64;
    let mx = x.iter().sum::<f64>() / n;
    let my = y.iter().sum::<f64>() / n;
    let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
    for (xi, yi) in x.iter().zip(y) {
        let (dx, dy) = (xi - mx, yi - my);
        sxx += dx * dx;
        syy += dy * dy;
        sxy += dx * dy;
    }
    let (sxx, syy, sxy) = (sxx / n, syy / n, sxy / n);
    let half_trace = 0.5 * (sxx + syy);
    let radius = (0.25 * (sxx - syy).powi(2) + sxy * sxy).sqrt();
    let lambda_max = half_trace + radius;
    let lambda_min = half_trace - radius;
    // Relative test: rounding leaves λmin around 1e-16 λmax for collinear points.
    if lambda_min <= lambda_max * 1e-12 || lambda_max <= 0.0 {
        return Err(ReportError::DegenerateLocus { what: WHAT });
    }
    Ok((lambda_max / lambda_min).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    /// `n` points uniform in phase over `turns` turns of an ellipse with semi-axes `a`, `b`,
    /// rotated by `rot` rad and centred at `(cx, cy)`.
    fn ellipse(
        n: usize,
        turns: f64,
        a: f64,
        b: f64,
        rot: f64,
        cx: f64,
        cy: f64,
    ) -> (Vec<f64>, Vec<f64>) {
        (0..n)
            .map(|i| {
                let th = TAU * turns * i as f64 / n as f64;
                let (u, v) = (a * th.cos(), b * th.sin());
                (
                    cx + u * rot.cos() - v * rot.sin(),
                    cy + u * rot.sin() + v * rot.cos(),
                )
            })
            .unzip()
    }

    #[test]
    fn circle_has_ratio_one() {
        let (x, y) = ellipse(1000, 1.0, 3.0, 3.0, 0.0, 0.0, 0.0);
        let r = axis_ratio(&x, &y).unwrap();
        assert!((r - 1.0).abs() < 1e-9, "ratio {r}");
    }

    #[test]
    fn two_to_one_ellipse_has_ratio_two_whatever_centre_and_orientation() {
        for rot in [0.0, 0.3, 1.2, 2.9] {
            let (x, y) = ellipse(777, 3.0, 4.0, 2.0, rot, 5.0, -7.0);
            let r = axis_ratio(&x, &y).unwrap();
            assert!((r - 2.0).abs() < 1e-9, "rot {rot}: ratio {r}");
        }
    }

    #[test]
    fn ratio_does_not_depend_on_scale_or_on_swapping_the_axes() {
        let (x, y) = ellipse(500, 2.0, 1.0, 1.3, 0.7, 0.1, 0.2);
        let r = axis_ratio(&x, &y).unwrap();
        let xs: Vec<f64> = x.iter().map(|v| v * 250.0).collect();
        let ys: Vec<f64> = y.iter().map(|v| v * 250.0).collect();
        assert!((axis_ratio(&xs, &ys).unwrap() - r).abs() < 1e-9);
        assert!((axis_ratio(&y, &x).unwrap() - r).abs() < 1e-9);
        assert!((r - 1.3).abs() < 1e-9);
    }

    #[test]
    fn partial_last_turn_biases_little() {
        // 20.3 turns: the extra 0.3 turn weighs 1.5 % of the points.
        let (x, y) = ellipse(20_300, 20.3, 1.0, 1.0, 0.0, 0.0, 0.0);
        let r = axis_ratio(&x, &y).unwrap();
        assert!((r - 1.0).abs() < 0.05, "ratio {r}");
    }

    #[test]
    fn bad_inputs_are_errors_that_say_what_to_do() {
        let e = axis_ratio(&[1.0, 2.0], &[1.0]).unwrap_err();
        assert!(matches!(
            e,
            ReportError::LengthMismatch {
                expected: 2,
                found: 1,
                ..
            }
        ));
        assert!(matches!(
            axis_ratio(&[1.0, 2.0], &[1.0, 2.0]).unwrap_err(),
            ReportError::TooFewPoints { found: 2, .. }
        ));
        let e = axis_ratio(&[1.0, 2.0, f64::NAN], &[1.0, 2.0, 3.0]).unwrap_err();
        assert!(matches!(e, ReportError::NonFinite { index: 2, .. }));
        let e = axis_ratio(&[1.0, 2.0, 3.0], &[2.0, 4.0, 6.0]).unwrap_err();
        assert!(matches!(e, ReportError::DegenerateLocus { .. }));
        assert!(e.to_string().contains("line"), "{e}");
    }
}
