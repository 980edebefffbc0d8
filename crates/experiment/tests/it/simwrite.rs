//! A run written piece by piece ([`simulate_to_files`]) is the run written whole: the same
//! MCAP bytes as [`Condition::write_mcap`] and the same CSV bytes as [`write_sim_csv`], over
//! several pieces (a duration of 2.5 pieces), with and without voltages and a fault onset.

use motordiag_experiment::{
    simulate_to_files, write_sim_csv, Condition, McapTarget, MotorSpec, Noise, SIM_CHUNK_SAMPLES,
};
use motordiag_log::{Compression, Layout};

fn cond(voltages: bool) -> Condition {
    let fs = 10_000.0;
    Condition {
        supply_hz: 40.0,
        fault_fraction: 0.05,
        fault_onset_s: Some(7.0),
        noise: Noise::PercentOfPeak(0.5),
        unbalance_pct: 1.0,
        unbalance_angle_deg: 30.0,
        adc_lsb_a: 1e-3,
        voltage_noise_pct: voltages.then_some(0.2),
        duration_s: 2.5 * SIM_CHUNK_SAMPLES as f64 / fs,
        sample_rate_hz: fs,
        seed: 11,
        ..Condition::new(MotorSpec::resolve("paper-500w").unwrap())
    }
}

#[test]
fn streamed_simulation_writes_the_bytes_of_the_whole_run() {
    let dir = tempfile::tempdir().unwrap();
    for (voltages, layout) in [
        (false, Layout::Block),
        (false, Layout::Cdr),
        (true, Layout::Cdr),
    ] {
        let c = cond(voltages);
        let whole = motordiag_twin::simulate(&c.sim_config().unwrap()).unwrap();
        let mut want_csv = Vec::new();
        write_sim_csv(&whole, &mut want_csv).unwrap();
        let want_mcap = dir.path().join("whole.mcap");
        let n = whole.len();
        c.write_mcap(whole, &want_mcap, layout, Compression::Zstd)
            .unwrap();
        let (mcap, csv) = (dir.path().join("s.mcap"), dir.path().join("s.csv"));
        let samples = simulate_to_files(
            &c,
            Some(McapTarget {
                path: &mcap,
                layout,
                compression: Compression::Zstd,
            }),
            Some(&csv),
        )
        .unwrap();
        assert_eq!(samples as usize, n);
        assert!(n > 2 * SIM_CHUNK_SAMPLES);
        assert!(std::fs::read(&csv).unwrap() == want_csv, "CSV {layout}");
        assert!(
            std::fs::read(&mcap).unwrap() == std::fs::read(&want_mcap).unwrap(),
            "MCAP {layout}, voltages {voltages}"
        );
    }
    // A failed run leaves neither output.
    let bad = Condition {
        noise: Noise::PercentOfPeak(1e300),
        ..cond(false)
    };
    let (mcap, csv) = (dir.path().join("bad.mcap"), dir.path().join("bad.csv"));
    let target = McapTarget {
        path: &mcap,
        layout: Layout::Cdr,
        compression: Compression::Zstd,
    };
    assert!(simulate_to_files(&bad, Some(target), Some(&csv)).is_err());
    assert!(!mcap.exists() && !csv.exists());
}
