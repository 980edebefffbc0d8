//! Benchmarks of motordiag-twin: simulated seconds per wall second for the default motor at
//! 10 kHz output (healthy, a solid fault, and the stiff fault), and the cost of one RK4 step.
//!
//! Run: `cargo bench --bench twin -- --warm-up-time 1 --measurement-time 3`. Each
//! `simulate_1s/*` iteration simulates one second, so its time is wall time per simulated
//! second (1 / real-time factor).

// criterion_group! and criterion_main! generate undocumented items.
#![allow(missing_docs)]

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use motordiag_twin::ode::{rk4_step, System};
use motordiag_twin::{Fault, SimConfig, Simulation};

fn simulate_one_second(c: &mut Criterion) {
    let mut g = c.benchmark_group("simulate_1s");
    let cases = [
        ("healthy", Fault::healthy()),
        (
            "fault_mu5pct_rf0.2",
            Fault {
                fraction: 0.05,
                resistance_ohm: 0.2,
                ..Fault::healthy()
            },
        ),
        (
            "fault_mu0.5pct_rf1000_stiff",
            Fault {
                fraction: 0.005,
                resistance_ohm: 1000.0,
                ..Fault::healthy()
            },
        ),
    ];
    for (name, fault) in cases {
        let cfg = SimConfig {
            fault,
            ..SimConfig::default()
        };
        // Validation and the operating-point solve stay out of the timing.
        let sim = Simulation::new(&cfg).expect("default config is valid");
        g.bench_function(name, |b| b.iter(|| black_box(sim.run().expect("runs"))));
    }
    g.finish();
}

/// A 5-state linear system of the machine's size: isolates the integrator's own cost.
struct Linear5 {
    a: [[f64; 5]; 5],
}

impl System<5> for Linear5 {
    fn derivative(&self, t: f64, y: &[f64; 5], d: &mut [f64; 5]) {
        for (di, row) in d.iter_mut().zip(&self.a) {
            *di = row.iter().zip(y).map(|(a, x)| a * x).sum::<f64>();
        }
        d[0] += t.cos();
    }
}

fn rk4_one_step(c: &mut Criterion) {
    let mut a = [[0.0; 5]; 5];
    for (i, row) in a.iter_mut().enumerate() {
        for (j, e) in row.iter_mut().enumerate() {
            *e = if i == j {
                -1.0
            } else {
                0.1 / (1.0 + (i + j) as f64)
            };
        }
    }
    let sys = Linear5 { a };
    let mut y = [1.0, 0.5, -0.2, 0.1, 0.0];
    let mut n: u64 = 0;
    c.bench_function("rk4_step_linear5", |b| {
        b.iter(|| {
            let h = 25e-6;
            rk4_step(&sys, n as f64 * h, (n + 1) as f64 * h, black_box(&mut y));
            n += 1;
        })
    });
}

criterion_group!(benches, simulate_one_second, rk4_one_step);
criterion_main!(benches);
