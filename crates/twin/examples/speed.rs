//! Wall time per simulated second of the default twin at 10 kHz output (healthy, a solid
//! fault, the stiff fault, 5th/7th harmonics), best of 20 runs. Run with
//! `cargo run --release -p motordiag-twin --example speed`.

use std::time::Instant;

use motordiag_twin::{Fault, Harmonic, Phase, SimConfig, Simulation, Supply, TwinError};

fn main() -> Result<(), TwinError> {
    let harmonics = Supply {
        harmonics: vec![
            Harmonic {
                order: 5,
                fraction: 0.04,
                phase_rad: 0.0,
            },
            Harmonic {
                order: 7,
                fraction: 0.02,
                phase_rad: 0.0,
            },
        ],
        ..Supply::default()
    };
    let cases = [
        ("healthy", Fault::healthy(), Supply::default()),
        (
            "fault_mu5pct_rf0.2",
            Fault::on(Phase::A, 0.05, 0.2),
            Supply::default(),
        ),
        (
            "fault_stiff",
            Fault::on(Phase::A, 0.005, 1000.0),
            Supply::default(),
        ),
        ("healthy_5th_7th", Fault::healthy(), harmonics),
    ];
    for (name, fault, supply) in cases {
        let sim = Simulation::new(&SimConfig {
            fault,
            supply,
            ..SimConfig::default()
        })?;
        let mut best = f64::INFINITY;
        let mut digest = 0u64;
        for _ in 0..20 {
            let t = Instant::now();
            let out = sim.run()?;
            best = best.min(t.elapsed().as_secs_f64());
            digest = out
                .ia
                .iter()
                .chain(&out.ib)
                .fold(0xcbf2_9ce4_8422_2325, |h, x| {
                    (h ^ x.to_bits()).wrapping_mul(0x100_0000_01b3)
                });
        }
        println!(
            "{name:22} {:.3} ms per simulated second ({:.0}x real time), digest {digest:016x}",
            best * 1e3,
            1.0 / best
        );
    }
    Ok(())
}
