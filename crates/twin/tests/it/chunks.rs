//! A run in pieces ([`Simulation::chunks`]) is the whole run ([`Simulation::run`]), bit for
//! bit: healthy and faulted (with an onset inside a piece), with settling, voltages, sensor
//! noise, gain, offset and quantisation, for pieces of one sample, odd sizes and one piece.

use motordiag_twin::{Fault, Phase, SensorModel, SimConfig, SimOutput, Simulation, Start, Supply};

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

fn joined(sim: &Simulation, chunk: usize) -> SimOutput {
    let mut all: Option<SimOutput> = None;
    for piece in sim.chunks(chunk) {
        let piece = piece.expect("a piece");
        let out = piece.output;
        match &mut all {
            None => {
                assert_eq!(piece.first_index, 0);
                all = Some(out);
            }
            Some(a) => {
                assert_eq!(piece.first_index, a.len());
                assert!(out.len() <= chunk);
                // The piece's first sample time is the whole run's, to the bit.
                assert_eq!(out.start_time_s.to_bits(), a.time_s(a.len()).to_bits());
                a.ia.extend(out.ia);
                a.ib.extend(out.ib);
                a.ic.extend(out.ic);
                a.speed_rad_s.extend(out.speed_rad_s);
                a.torque_nm.extend(out.torque_nm);
                a.fault_current_a.extend(out.fault_current_a);
                a.va.extend(out.va);
                a.vb.extend(out.vb);
                a.vc.extend(out.vc);
            }
        }
    }
    all.expect("at least one piece")
}

#[test]
fn chunked_run_is_bit_identical_to_the_whole_run() {
    let configs = [
        SimConfig {
            duration_s: 0.05,
            ..SimConfig::default()
        },
        SimConfig {
            fault: Fault {
                fraction: 0.05,
                resistance_ohm: 0.2,
                phase: Phase::B,
                onset_s: Some(0.0123),
            },
            sensor: SensorModel {
                noise_std_a: 0.01,
                adc_lsb_a: 1e-3,
                seed: 7,
                gain: [1.01, 0.99, 1.0],
                offset_a: [0.01, 0.0, -0.02],
                voltage_noise_std_v: 0.3,
            },
            supply: Supply {
                frequency_hz: 40.0,
                ..Supply::default()
            },
            duration_s: 0.04,
            sample_rate_hz: 5000.0,
            settling_s: 0.01,
            record_voltages: true,
            ..SimConfig::default()
        },
        SimConfig {
            start: Start::Standstill,
            duration_s: 0.02,
            ..SimConfig::default()
        },
    ];
    for cfg in configs {
        let sim = Simulation::new(&cfg).expect("a valid run");
        let whole = sim.run().expect("the run");
        assert_eq!(whole.len(), sim.samples());
        for chunk in [1, 7, 333, sim.samples(), 10 * sim.samples()] {
            let parts = joined(&sim, chunk);
            assert_eq!(parts.start_time_s.to_bits(), whole.start_time_s.to_bits());
            for (a, b) in [
                (&parts.ia, &whole.ia),
                (&parts.ib, &whole.ib),
                (&parts.ic, &whole.ic),
                (&parts.speed_rad_s, &whole.speed_rad_s),
                (&parts.torque_nm, &whole.torque_nm),
                (&parts.fault_current_a, &whole.fault_current_a),
                (&parts.va, &whole.va),
                (&parts.vb, &whole.vb),
                (&parts.vc, &whole.vc),
            ] {
                assert_eq!(bits(a), bits(b), "chunk {chunk}, {cfg:?}");
            }
        }
    }
}

#[test]
fn a_chunked_run_that_diverges_ends_with_the_error() {
    let cfg = SimConfig {
        motor: motordiag_twin::MotorParams {
            pole_pairs: 100_000,
            ..motordiag_twin::MotorParams::paper_500w()
        },
        duration_s: 0.1,
        ..SimConfig::default()
    };
    let sim = Simulation::new(&cfg).expect("checks pass; the run diverges");
    let results: Vec<_> = sim.chunks(1).collect();
    let last = results.last().expect("pieces");
    assert!(
        matches!(last, Err(motordiag_twin::TwinError::Diverged { .. })),
        "{last:?}"
    );
    assert!(results.len() < sim.samples());
}

/// Pieces filled into recycled outputs ([`SimChunks::recycle`]) are those of fresh ones, bit
/// for bit, whatever the given-back output held: a longer piece, voltages the run does not
/// record, another start time.
#[test]
fn recycled_pieces_are_the_fresh_pieces() {
    let cfg = SimConfig {
        fault: Fault::on(Phase::C, 0.05, 0.5),
        sensor: SensorModel {
            noise_std_a: 0.02,
            seed: 11,
            voltage_noise_std_v: 0.2,
            ..SensorModel::default()
        },
        duration_s: 0.03,
        record_voltages: true,
        ..SimConfig::default()
    };
    let sim = Simulation::new(&cfg).expect("a valid run");
    let chunk = 64;
    let fresh: Vec<SimOutput> = sim
        .chunks(chunk)
        .map(|p| p.expect("a piece").output)
        .collect();
    // A stale output from another run: more samples, other values, other times.
    let other = Simulation::new(&SimConfig {
        duration_s: 0.05,
        record_voltages: true,
        ..SimConfig::default()
    })
    .expect("a valid run")
    .run()
    .expect("the run");
    assert!(other.len() > chunk);
    let mut pieces = sim.chunks(chunk);
    pieces.recycle(other);
    let mut k = 0;
    while let Some(piece) = pieces.next() {
        let out = piece.expect("a piece").output;
        let want = &fresh[k];
        assert_eq!(
            out.start_time_s.to_bits(),
            want.start_time_s.to_bits(),
            "piece {k}"
        );
        for (a, b) in [
            (&out.ia, &want.ia),
            (&out.ib, &want.ib),
            (&out.ic, &want.ic),
            (&out.speed_rad_s, &want.speed_rad_s),
            (&out.torque_nm, &want.torque_nm),
            (&out.fault_current_a, &want.fault_current_a),
            (&out.va, &want.va),
            (&out.vb, &want.vb),
            (&out.vc, &want.vc),
        ] {
            assert_eq!(bits(a), bits(b), "piece {k}");
        }
        // Every piece given back is filled again.
        pieces.recycle(out);
        k += 1;
    }
    assert_eq!(k, fresh.len());
    // A run without voltages leaves them empty in a recycled output that had some.
    let plain = Simulation::new(&SimConfig {
        duration_s: 0.01,
        ..SimConfig::default()
    })
    .expect("a valid run");
    let mut pieces = plain.chunks(chunk);
    pieces.recycle(fresh[0].clone());
    let out = pieces.next().expect("a piece").expect("no error").output;
    assert!(out.va.is_empty() && out.vb.is_empty() && out.vc.is_empty());
    assert_eq!(out.len(), chunk);
}
