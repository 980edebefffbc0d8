//! The sequence components of a log with phase voltages, beside the healthy twin's, and
//! their phasor diagram.
//!
//! Per three phases (voltages or currents), [`sequence_phasors`] fits the fundamental phasors
//! at the estimated supply frequency f̂ by least squares and combines them into the positive
//! and negative sequences `X₊`, `X₋`. A time shift rotates every phasor of a window by the
//! same angle, so each one is given relative to the log's `V₊` (rotated by `−arg V₊`): `V₊`
//! lies on the positive real axis.
//!
//! A healthy motor on a supply with the negative sequence `V₋` draws `I₋ = Y₋ V₋`, `Y₋` the
//! negative-sequence admittance at slip `2 − s` (`docs/design.md` §5.4). The
//! healthy twin, driven with the log's measured unbalance `V₋/V₊` (magnitude and angle) and
//! run without sensor noise, gives `Y₋ = I₋,twin / V₋,twin`; the expected current is `Y₋ V₋` with the log's own `V₋`,
//! and the residual `ΔI₋ = I₋ − Y₋ V₋` is what the supply does not explain (an inter-turn
//! fault, or a stator asymmetry).

use std::fmt::Write as _;

use motordiag_features::{sequence_phasors, HarmonicOrders, SequencePhasors};
use motordiag_twin::Complex64;

use crate::{ReportError, Svg};

/// The sequence components drawn in the phasor figure: complex peak phasors relative to the
/// log's positive-sequence voltage (its angle is 0), volts and amperes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SequenceComponents {
    /// Positive-sequence voltage `V₊` of the log (real: the angle reference), V.
    pub v_pos: Complex64,
    /// Negative-sequence voltage `V₋` of the log, V.
    pub v_neg: Complex64,
    /// Positive-sequence current `I₊` of the log, A.
    pub i_pos: Complex64,
    /// Negative-sequence current `I₋` of the log, A.
    pub i_neg: Complex64,
    /// The healthy motor's negative-sequence current on this supply, `Y₋ V₋`, A.
    pub i_neg_expected: Complex64,
    /// The residual `ΔI₋ = I₋ − Y₋ V₋`, A.
    pub i_neg_residual: Complex64,
    /// Standard error of `|ΔI₋|` from the fits' residuals (`I₋` and `Y₋ V₋`; the twin's
    /// own `Y₋` taken as exact), A.
    pub i_neg_residual_se: f64,
    /// The healthy twin's `I₊` relative to its own `V₊` (noise-free run), A.
    pub twin_i_pos: Complex64,
    /// The healthy twin's `V₊` (real), V.
    pub twin_v_pos: Complex64,
    /// The healthy twin's negative-sequence admittance `Y₋ = I₋/V₋`, S (zero when the twin's
    /// supply is balanced, as it is for a log with `V₋ = 0`).
    pub twin_y_neg: Complex64,
}

impl SequenceComponents {
    /// The measured voltage unbalance `|V₋|/|V₊|` (%) and the angle of `V₋` relative to
    /// `V₊` (degrees): how to drive the twin ([`motordiag_twin::Supply`] takes this pair).
    pub fn unbalance(&self) -> (f64, f64) {
        unbalance_of(self.v_pos, self.v_neg)
    }
}

fn unbalance_of(v_pos: Complex64, v_neg: Complex64) -> (f64, f64) {
    let z = v_neg / v_pos;
    (100.0 * z.norm(), z.arg().to_degrees())
}

/// The largest supply voltage unbalance the report drives the twin with (%): far above the
/// 1–3 % of real supplies, far below the ≈ 100 % of two swapped voltage channels.
pub const MAX_UNBALANCE_PCT: f64 = 20.0;

/// The sequence fits of one set of voltages and currents.
#[derive(Debug, Clone)]
pub(crate) struct Measured {
    volts: SequencePhasors,
    amps: SequencePhasors,
}

fn cx(p: &motordiag_features::Phasor) -> Complex64 {
    Complex64::new(p.re, p.im)
}

impl Measured {
    /// Fits voltages and currents at `frequency_hz`, with the default harmonic orders (so
    /// that a distorted supply does not inflate the errors).
    pub(crate) fn fit(
        currents: [&[f64]; 3],
        voltages: [&[f64]; 3],
        sample_rate_hz: f64,
        frequency_hz: f64,
        whose: &'static str,
    ) -> Result<Self, ReportError> {
        let orders = HarmonicOrders::default();
        let fit = |phases, signals| {
            sequence_phasors(phases, sample_rate_hz, frequency_hz, &orders).map_err(|source| {
                ReportError::SequenceFit {
                    whose,
                    signals,
                    source,
                }
            })
        };
        let volts = fit(voltages, "voltages")?;
        let amps = fit(currents, "currents")?;
        Ok(Self { volts, amps })
    }

    /// Whether the voltages are a supply the twin can be driven with: a positive sequence
    /// above its fit's noise and an unbalance `|V₋|/|V₊|` below [`MAX_UNBALANCE_PCT`]
    /// (swapped channels give ≈ 100 %, dead ones no positive sequence).
    pub(crate) fn check_unbalance(&self) -> Result<(), ReportError> {
        let p = &self.volts.positive;
        if !(p.magnitude.is_finite() && p.magnitude > 3.0 * p.magnitude_se) {
            return Err(ReportError::NoPositiveSequence {
                magnitude_v: p.magnitude,
                se_v: p.magnitude_se,
            });
        }
        let (pct, _) = self.unbalance();
        if pct.is_nan() || pct >= MAX_UNBALANCE_PCT {
            return Err(ReportError::Unbalanced {
                pct,
                max_pct: MAX_UNBALANCE_PCT,
            });
        }
        Ok(())
    }

    /// `|V₋|/|V₊|` (%) and the angle of `V₋` relative to `V₊` (degrees).
    pub(crate) fn unbalance(&self) -> (f64, f64) {
        unbalance_of(cx(&self.volts.positive), cx(&self.volts.negative))
    }

    /// The log's components (`self`) against the healthy twin's on the same unbalance.
    pub(crate) fn components(&self, twin: &Measured) -> SequenceComponents {
        let v_pos = cx(&self.volts.positive);
        let turn = Complex64::from_polar(1.0, -v_pos.arg());
        let v_neg = cx(&self.volts.negative);
        let i_neg = cx(&self.amps.negative);
        let tv_neg = cx(&twin.volts.negative);
        let y_neg = if tv_neg.norm() > 0.0 {
            cx(&twin.amps.negative) / tv_neg
        } else {
            Complex64::default()
        };
        let expected = y_neg * v_neg;
        let se = self
            .amps
            .negative
            .magnitude_se
            .hypot(y_neg.norm() * self.volts.negative.magnitude_se);
        let twin_turn = Complex64::from_polar(1.0, -cx(&twin.volts.positive).arg());
        SequenceComponents {
            v_pos: v_pos * turn,
            v_neg: v_neg * turn,
            i_pos: cx(&self.amps.positive) * turn,
            i_neg: i_neg * turn,
            i_neg_expected: expected * turn,
            i_neg_residual: (i_neg - expected) * turn,
            i_neg_residual_se: se,
            twin_i_pos: cx(&twin.amps.positive) * twin_turn,
            twin_v_pos: cx(&twin.volts.positive) * twin_turn,
            twin_y_neg: y_neg,
        }
    }
}

/// Colours: voltages (near black), the log's currents (blue), the twin (orange), the
/// residual (dark red).
const VOLT: &str = "#333333";
const LOG: &str = "#1f77b4";
const TWIN: &str = "#e67814";
const RESIDUAL: &str = "#aa143c";

/// One arrow of a panel: from `from` to `to` (already in the panel's units), dashed or not.
struct Arrow {
    from: Complex64,
    to: Complex64,
    colour: &'static str,
    dashed: bool,
    label: String,
}

/// The phasor diagram of a log with voltages: two panels, the positive sequence (`V₊`,
/// the log's `I₊` and the healthy twin's) and the negative sequence (`V₋`, `I₋`, the
/// expected `Y₋ V₋` from the twin, and the residual `ΔI₋` from the tip of the expected
/// current to the tip of the measured one). Angles are relative to `V₊`; each panel has a
/// voltage and a current scale (its outer circle), written under it.
///
/// # Errors
/// A non-finite component.
pub fn phasor_svg(c: &SequenceComponents) -> Result<Svg, ReportError> {
    let all = [
        c.v_pos,
        c.v_neg,
        c.i_pos,
        c.i_neg,
        c.i_neg_expected,
        c.i_neg_residual,
        c.twin_i_pos,
    ];
    if let Some(index) = all
        .iter()
        .position(|p| !(p.re.is_finite() && p.im.is_finite()))
    {
        return Err(ReportError::NonFinite {
            what: "phasor diagram",
            index,
        });
    }
    let (w, h) = (960.0, 590.0);
    let mut s = String::new();
    let _ = write!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif">"#
    );
    let _ = write!(
        s,
        r#"<rect width="{w}" height="{h}" fill="white"/><text x="{}" y="30" font-size="22" text-anchor="middle">Sequence components (angles relative to V+)</text>"#,
        w / 2.0
    );
    let zero = Complex64::default();
    let arrow = |from, to, colour, dashed, label: &str| Arrow {
        from,
        to,
        colour,
        dashed,
        label: label.to_string(),
    };
    let positive = vec![
        (true, arrow(zero, c.v_pos, VOLT, false, "V+")),
        (false, arrow(zero, c.i_pos, LOG, false, "I+ log")),
        (
            false,
            arrow(zero, c.twin_i_pos, TWIN, true, "I+ healthy twin"),
        ),
    ];
    let negative = vec![
        (true, arrow(zero, c.v_neg, VOLT, false, "V−")),
        (false, arrow(zero, c.i_neg, LOG, false, "I− log")),
        (
            false,
            arrow(
                zero,
                c.i_neg_expected,
                TWIN,
                true,
                "expected I− = Y−·V− (twin)",
            ),
        ),
        (
            false,
            arrow(c.i_neg_expected, c.i_neg, RESIDUAL, false, "residual ΔI−"),
        ),
    ];
    panel(&mut s, 240.0, "Positive sequence", &positive);
    panel(&mut s, 720.0, "Negative sequence", &negative);
    s.push_str("</svg>");
    Ok(Svg::from_renderer(s))
}

/// Draws one panel centred at `cx`: the frame circle, the V₊ axis, the arrows, the scales
/// and the legend.
fn panel(s: &mut String, cx: f64, title: &str, arrows: &[(bool, Arrow)]) {
    let (cy, r) = (260.0, 170.0);
    let reach = |volts: bool| {
        arrows
            .iter()
            .filter(|(v, _)| *v == volts)
            .flat_map(|(_, a)| [a.from.norm(), a.to.norm()])
            .fold(0.0f64, f64::max)
    };
    let scale = |m: f64| if m > 0.0 { 0.9 * r / m } else { 0.0 };
    let (vmax, imax) = (reach(true), reach(false));
    let (kv, ki) = (scale(vmax), scale(imax));
    let _ = write!(
        s,
        r##"<text x="{cx}" y="64" font-size="19" text-anchor="middle">{}</text><circle cx="{cx}" cy="{cy}" r="{r}" fill="none" stroke="#bbbbbb"/><line x1="{}" y1="{cy}" x2="{}" y2="{cy}" stroke="#bbbbbb"/><line x1="{cx}" y1="{}" x2="{cx}" y2="{}" stroke="#dddddd"/><text x="{}" y="{}" font-size="13" fill="#888888">0°</text>"##,
        crate::escape(title),
        cx - r,
        cx + r,
        cy - r,
        cy + r,
        cx + r + 4.0,
        cy + 4.0,
    );
    for (k, (volts, a)) in arrows.iter().enumerate() {
        let k_units = if *volts { kv } else { ki };
        let p = |z: Complex64| (cx + k_units * z.re, cy - k_units * z.im);
        let (x1, y1) = p(a.from);
        let (x2, y2) = p(a.to);
        let dash = if a.dashed {
            r#" stroke-dasharray="7 4""#
        } else {
            ""
        };
        let _ = write!(
            s,
            r#"<line x1="{x1:.2}" y1="{y1:.2}" x2="{x2:.2}" y2="{y2:.2}" stroke="{}" stroke-width="2.5"{dash}/>"#,
            a.colour
        );
        let (dx, dy) = (x2 - x1, y2 - y1);
        let len = dx.hypot(dy);
        if len > 1.0 {
            // An arrowhead: 12 px long, ±25°.
            let (ux, uy) = (dx / len, dy / len);
            let head = |turn: f64| {
                let (sn, cs) = turn.sin_cos();
                let (rx, ry) = (ux * cs - uy * sn, ux * sn + uy * cs);
                (x2 - 12.0 * rx, y2 - 12.0 * ry)
            };
            let (ax, ay) = head(0.44);
            let (bx, by) = head(-0.44);
            let _ = write!(
                s,
                r#"<polygon points="{x2:.2},{y2:.2} {ax:.2},{ay:.2} {bx:.2},{by:.2}" fill="{}"/>"#,
                a.colour
            );
        }
        // Legend line under the panel.
        let ly = cy + r + 40.0 + 20.0 * k as f64;
        let lx = cx - 150.0;
        let _ = write!(
            s,
            r#"<line x1="{lx}" y1="{}" x2="{}" y2="{}" stroke="{}" stroke-width="2.5"{dash}/><text x="{}" y="{ly}" font-size="15">{}</text>"#,
            ly - 5.0,
            lx + 30.0,
            ly - 5.0,
            a.colour,
            lx + 38.0,
            crate::escape(&a.label),
        );
    }
    let ly = cy + r + 40.0 + 20.0 * arrows.len() as f64;
    let _ = write!(
        s,
        r#"<text x="{cx}" y="{ly}" font-size="14" text-anchor="middle">circle: {} V (voltages), {} A (currents)</text>"#,
        significant(vmax / 0.9),
        significant(imax / 0.9),
    );
}

/// Four significant digits.
fn significant(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return "0".into();
    }
    let digits = (3 - x.abs().log10().floor() as i32).max(0) as usize;
    format!("{x:.digits$}")
}
