//! End-to-end tests of the twin through its public API, one module per topic.

mod asymmetry;
mod chunks;
mod config;
mod fault;
mod nameplate;
mod sensor;
mod steady;
mod supply;
mod voltages;

use std::f64::consts::TAU;

use motordiag_twin::{
    equivalent_circuit, fault_current_steady_state, fault_sequence_currents, ie3_efficiency,
    negative_sequence_admittance, negative_sequence_admittance_with_speed_ripple, operating_point,
    simulate, Complex64, Connection, Fault, Harmonic, Load, MotorParams, Nameplate, Phase, Ramp,
    SensorModel, SimConfig, SimOutput, Start, StatorAsymmetry, Supply, TwinError, KW_PER_HP,
};

fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

/// Park modulus (paper eq. 1 and 3) of the three currents.
fn park_modulus(out: &SimOutput) -> Vec<f64> {
    (0..out.len())
        .map(|k| {
            let (a, b, c) = (out.ia[k], out.ib[k], out.ic[k]);
            let d = (2.0f64 / 3.0).sqrt() * a - b / 6f64.sqrt() - c / 6f64.sqrt();
            let q = (b - c) / 2f64.sqrt();
            d.hypot(q)
        })
        .collect()
}

fn ripple_pp(x: &[f64]) -> f64 {
    let (lo, hi) = x
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    hi - lo
}

fn run_fault(mu: f64, rf: f64) -> SimOutput {
    simulate(&SimConfig {
        fault: Fault {
            fraction: mu,
            resistance_ohm: rf,
            ..Fault::healthy()
        },
        duration_s: 0.1,
        ..SimConfig::default()
    })
    .expect("runs")
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}
