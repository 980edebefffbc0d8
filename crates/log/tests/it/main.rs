//! Integration tests of motordiag-log, one module per area; the helpers that build logs and
//! raw MCAP files for several of them live here.

use std::collections::BTreeMap;
use std::io::Cursor;
use std::path::{Path, PathBuf};

use motordiag_log::{
    inspect, read_currents, read_currents_seekable, stream_currents, write_log, write_log_file,
    Compression, CurrentLog, CurrentWriter, FieldNames, Layout, LogError, MetadataRecord, Phase,
    ReadConfig, Warning, WriterConfig, CDR_ZSTD_LEVEL,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

mod bad_input;
mod checks;
mod conformance;
mod csv;
mod footer;
mod import;
mod interop;
mod roundtrip;
mod streaming;
mod voltages;
mod writer;

fn noisy_log(n: usize, fs: f64, seed: u64) -> CurrentLog {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut phase = || -> Vec<f64> { (0..n).map(|_| rng.random_range(-20.0..20.0)).collect() };
    let (ia, ib, mut ic) = (phase(), phase(), phase());
    // Values that break careless encoders: signed zero, subnormal, extremes, many digits.
    let special = [
        -0.0,
        f64::MIN_POSITIVE / 4.0,
        1e300,
        -1e-300,
        0.1 + 0.2,
        f64::MAX,
    ];
    for (x, s) in ic.iter_mut().zip(special) {
        *x = s;
    }
    let mut motor = MetadataRecord {
        name: "motor".into(),
        ..Default::default()
    };
    motor.entries.insert("rs_ohm".into(), "2.3".into());
    motor
        .entries
        .insert("note".into(), "μ = 0.5 %, \"quoted\"\n".into());
    let mut condition = MetadataRecord {
        name: "condition".into(),
        ..Default::default()
    };
    condition.entries.insert("supply_hz".into(), "50".into());
    condition.entries.insert("seed".into(), seed.to_string());
    CurrentLog {
        sample_rate_hz: fs,
        start_time_ns: 1_700_000_000_000_000_000,
        ia,
        ib,
        ic,
        metadata: vec![motor, condition],
    }
}

fn write_mem(log: &CurrentLog, config: &WriterConfig) -> Vec<u8> {
    write_log(Cursor::new(Vec::new()), log, config)
        .expect("write")
        .0
        .into_inner()
}

fn read_mem(bytes: &[u8], config: &ReadConfig) -> Result<motordiag_log::ReadOutcome, LogError> {
    read_currents(Cursor::new(bytes), &config.check().expect("config"))
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

fn layout_config(layout: Layout) -> WriterConfig {
    WriterConfig {
        layout,
        block_len: 333, // does not divide the sample count: a short last block
        ..Default::default()
    }
}

/// A raw MCAP writer for files our writer would refuse to produce.
fn raw_file(
    schema: Option<(&str, &str, &str)>,
    message_encoding: &str,
    channel_meta: &[(&str, &str)],
    messages: &[(u64, Vec<u8>)],
) -> Vec<u8> {
    let mut w = mcap::Writer::new(Cursor::new(Vec::new())).expect("writer");
    let schema_id = match schema {
        Some((name, enc, text)) => w.add_schema(name, enc, text.as_bytes()).expect("schema"),
        None => 0,
    };
    let meta: BTreeMap<String, String> = channel_meta
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    let ch = w
        .add_channel(schema_id, "/motor/currents", message_encoding, &meta)
        .expect("channel");
    for (i, (t, data)) in messages.iter().enumerate() {
        let header = mcap::records::MessageHeader {
            channel_id: ch,
            sequence: i as u32,
            log_time: *t,
            publish_time: *t,
        };
        w.write_to_known_channel(&header, data).expect("message");
    }
    w.finish().expect("finish");
    w.into_inner().into_inner()
}

const CDR_SCHEMA: (&str, &str, &str) = (
    "motordiag_msgs/msg/PhaseCurrents",
    "ros2msg",
    "float64 ia\nfloat64 ib\nfloat64 ic\n",
);

fn cdr(a: f64, b: f64, c: f64) -> Vec<u8> {
    let mut v = vec![0, 1, 0, 0];
    for x in [a, b, c] {
        v.extend_from_slice(&x.to_le_bytes());
    }
    v
}

fn uniform(n: u64, period: u64) -> Vec<(u64, Vec<u8>)> {
    (0..n)
        .map(|i| (1000 + i * period, cdr(i as f64, -(i as f64), 0.5)))
        .collect()
}

const BLOCK_SCHEMA: (&str, &str, &str) = (
    "motordiag_msgs/msg/PhaseCurrentBlock",
    "ros2msg",
    "float64 sample_rate_hz\nfloat64[] ia\nfloat64[] ib\nfloat64[] ic\n",
);

/// A block-layout message: CDR header, rate, then three float64 sequences.
fn cdr_block(rate: f64, phases: [&[f64]; 3]) -> Vec<u8> {
    let mut m = vec![0, 1, 0, 0];
    m.extend_from_slice(&rate.to_le_bytes());
    for p in phases {
        m.extend_from_slice(&(p.len() as u32).to_le_bytes());
        m.extend_from_slice(&[0; 4]); // align the float64 elements to 8
        for x in p {
            m.extend_from_slice(&x.to_le_bytes());
        }
    }
    m
}

#[path = "../../../../tests/support/environment.rs"]
mod environment;
pub use environment::missing_environment;

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}
