//! The sequence components of a log with voltages: the phasor figure, and its numbers
//! against the negative-sequence equivalent circuit computed here.

use motordiag_diagnose::DiagnosisModel;
use motordiag_experiment::{Condition, MotorSpec, Noise};
use motordiag_log::{Compression, Layout};
use motordiag_report::{diagnosis_report, render_html, BuiltReport, DiagnosisFigures};
use motordiag_twin::{equivalent_circuit, operating_point, Complex64, Load, MotorParams};

const F: f64 = 40.0;

fn condition(mu: f64, unbalance_pct: f64, voltages: bool) -> Condition {
    Condition {
        supply_hz: F,
        fault_fraction: mu,
        fault_resistance_ohm: 0.5,
        noise: Noise::PercentOfPeak(0.5),
        unbalance_pct,
        unbalance_angle_deg: 40.0,
        voltage_noise_pct: voltages.then_some(0.5),
        duration_s: 1.2,
        seed: 9,
        ..Condition::new(MotorSpec::resolve("paper-500w").unwrap())
    }
}

fn report(c: &Condition, dir: &std::path::Path) -> (BuiltReport, DiagnosisFigures) {
    let path = dir.join(format!("{}-{}.mcap", c.label(), c.unbalance_pct));
    let out = motordiag_twin::simulate(&c.sim_config().unwrap()).unwrap();
    c.write_mcap(out, &path, Layout::Cdr, Compression::Zstd)
        .unwrap();
    diagnosis_report(&DiagnosisModel::builtin(), "built-in", None, &path, 0.1).unwrap()
}

/// The healthy motor's negative-sequence admittance at slip 2 − s, from the T-circuit.
fn y_neg_circuit() -> Complex64 {
    let params = MotorParams::paper_500w();
    let motor = params.check().unwrap();
    let v = params.rated_voltage_peak_v * F / params.rated_frequency_hz;
    let s = operating_point(&motor, v, F, &Load::default())
        .unwrap()
        .slip;
    equivalent_circuit(&motor, 1.0, F, 2.0 - s).stator_current
}

fn rel(a: Complex64, b: Complex64) -> f64 {
    (a - b).norm() / b.norm()
}

#[test]
fn a_healthy_log_with_voltages_gets_the_phasor_figure_and_the_circuits_negative_sequence() {
    let dir = tempfile::tempdir().unwrap();
    let (built, numbers) = report(&condition(0.0, 2.0, true), dir.path());
    let c = numbers.sequences.expect("sequence components");
    // The measured unbalance is the simulated one.
    let (pct, deg) = c.unbalance();
    assert!((pct - 2.0).abs() < 0.01, "{pct} %");
    assert!((deg - 40.0).abs() < 0.5, "{deg}°");
    assert_eq!(c.v_pos.im, 0.0, "V+ is the angle reference");
    // Expected I− against Y− of the equivalent circuit times the measured V−.
    let circuit = y_neg_circuit() * c.v_neg;
    assert!(
        rel(c.i_neg_expected, circuit) < 0.01,
        "{c:?} vs {circuit:?}"
    );
    assert!(rel(c.i_neg, circuit) < 0.01, "{c:?} vs {circuit:?}");
    // A healthy motor leaves no residual beyond its noise.
    assert!(
        c.i_neg_residual.norm() < 4.0 * c.i_neg_residual_se,
        "{} ± {}",
        c.i_neg_residual.norm(),
        c.i_neg_residual_se
    );
    assert!(rel(c.twin_i_pos, c.i_pos) < 0.01);
    // The figure is on the page and among the files.
    let (_, svg) = built
        .figures
        .iter()
        .find(|(name, _)| name == "phasors")
        .expect("phasors figure");
    let doc = roxmltree::Document::parse(svg.as_str()).unwrap();
    let texts: Vec<&str> = doc.descendants().filter_map(|n| n.text()).collect();
    for want in ["V+", "I+ healthy twin", "V−", "I− log", "residual ΔI−"] {
        assert!(texts.iter().any(|t| t.contains(want)), "{want}: {texts:?}");
    }
    let page = render_html(&built.page);
    assert!(page.contains("Sequence components"));
    assert!(page.contains(svg.as_str()));
}

#[test]
fn a_fault_shows_as_a_residual_and_a_log_without_voltages_has_no_phasor_figure() {
    let dir = tempfile::tempdir().unwrap();
    let (_, numbers) = report(&condition(0.05, 1.0, true), dir.path());
    let c = numbers.sequences.expect("sequence components");
    // The supply's part is still the circuit's; the fault adds far more than the noise.
    assert!(rel(c.i_neg_expected, y_neg_circuit() * c.v_neg) < 0.01);
    assert!(
        c.i_neg_residual.norm() > 50.0 * c.i_neg_residual_se,
        "{} ± {}",
        c.i_neg_residual.norm(),
        c.i_neg_residual_se
    );
    assert!(rel(c.i_neg_residual + c.i_neg_expected, c.i_neg) < 1e-9);

    let (built, numbers) = report(&condition(0.05, 1.0, false), dir.path());
    assert!(numbers.sequences.is_none());
    assert!(built.figures.iter().all(|(name, _)| name != "phasors"));
    assert!(!render_html(&built.page).contains("Sequence components"));
}

#[test]
fn on_a_balanced_supply_the_twins_admittance_stays_the_circuits_and_nothing_is_left() {
    let dir = tempfile::tempdir().unwrap();
    let (_, numbers) = report(&condition(0.0, 0.0, true), dir.path());
    let c = numbers.sequences.expect("sequence components");
    let (pct, _) = c.unbalance();
    assert!(pct < 0.05, "only the voltage sensors' noise: {pct} %");
    // Y₋ from the noise-free twin even at this tiny V₋.
    assert!(rel(c.twin_y_neg, y_neg_circuit()) < 0.01, "{c:?}");
    assert!(
        c.i_neg_residual.norm() < 4.0 * c.i_neg_residual_se,
        "{} ± {}",
        c.i_neg_residual.norm(),
        c.i_neg_residual_se
    );
}
