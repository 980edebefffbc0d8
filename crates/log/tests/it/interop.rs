//! Interoperability: inspect of our files, the official Python reader, indexes and CRCs, records with trailing fields.

use super::*;

/// What a test of the official Python reader skips without it (`.ci/run` creates the venv).
const NO_PYTHON: &str =
    "MOTORDIAG_PYTHON is not set (a python with tests/python/requirements.txt; .ci/run makes one)";

#[test]
fn inspect_reports_our_file() {
    let log = noisy_log(2000, 10_000.0, 5);
    let bytes = write_mem(&log, &WriterConfig::default());
    let info = inspect(
        Cursor::new(&bytes),
        &ReadConfig::default().check().expect("c"),
    )
    .expect("inspect");
    assert_eq!(info.file_size_bytes, bytes.len() as u64);
    assert!(info.has_summary);
    assert!(info.chunk_count >= 1);
    assert_eq!(info.compressions, ["zstd"]);
    assert_eq!(info.message_count, 2000);
    assert_eq!(info.metadata, log.metadata);
    assert_eq!(info.schemas[0].encoding, "ros2msg");
    assert_eq!(info.channels[0].message_encoding, "cdr");
    assert_eq!(
        info.channels[0]
            .metadata
            .get("sample_rate_hz")
            .map(String::as_str),
        Some("10000")
    );
    let c = info.currents.expect("currents");
    assert_eq!(c.sample_count, 2000);
    assert_eq!(c.sample_rate_hz, Some(10_000.0));
    assert_eq!(c.duration_s, Some(0.2));
    assert!(info.problems.is_empty(), "{:?}", info.problems);
    // It serialises (the CLI's --json).
    let json = serde_json::to_string(&c).expect("json");
    assert!(json.contains("\"layout\":\"cdr\""), "{json}");
}

/// The official Python reader (`mcap` + `mcap-ros2-support`) decodes our CDR and JSON files
/// to the same samples.
#[test]
fn python_mcap_reader_decodes_our_files() {
    let Some(python) = std::env::var_os("MOTORDIAG_PYTHON") else {
        crate::missing_environment(NO_PYTHON);
        return;
    };
    let script = workspace_root().join("tests/python/read_currents.py");
    let dir = tempfile::tempdir().expect("tempdir");
    let log = noisy_log(400, 2000.0, 21);
    for layout in [Layout::Cdr, Layout::Json] {
        let path = dir.path().join(format!("{layout}.mcap"));
        write_log_file(&path, &log, &layout_config(layout)).expect("write");
        let out = std::process::Command::new(&python)
            .arg(&script)
            .arg(&path)
            .output()
            .expect("run python");
        assert!(
            out.status.success(),
            "python failed on {layout}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let parsed: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
        let times = parsed["log_time_ns"].as_array().expect("times");
        assert_eq!(times.len(), 400);
        for (k, phase) in [("ia", &log.ia), ("ib", &log.ib), ("ic", &log.ic)] {
            // Python prints repr(float), the shortest round-trip form: exact comparison.
            let got: Vec<f64> = parsed[k]
                .as_array()
                .expect("array")
                .iter()
                .map(|v| v.as_f64().expect("number"))
                .collect();
            assert_eq!(bits(&got), bits(phase), "{layout} {k}");
        }
        let t5 = times[5].as_u64().expect("u64");
        assert_eq!(t5, log.start_time_ns + 5 * 500_000);
        assert_eq!(parsed["metadata"]["condition"]["seed"], "21");
    }
}

/// Our MCAP writer, checked record by record against the `mcap` crate's readers and the spec:
/// many chunks, metadata in the data section, statistics, chunk and message indexes that
/// point at the right bytes, and the three CRCs (chunk, data section, summary).
#[test]
fn written_files_are_valid_mcap_with_indexes_and_crcs() {
    let crc = crc32fast::hash;
    let u64_at = |b: &[u8], at: usize| u64::from_le_bytes(b[at..at + 8].try_into().expect("8"));
    let log = noisy_log(3000, 10_000.0, 5);
    let expected_times: Vec<u64> = (0..3000)
        .map(|i| motordiag_log::sample_time_ns(log.start_time_ns, i, 10_000.0).expect("time"))
        .collect();
    let cases = [Layout::Cdr, Layout::Json, Layout::Block]
        .into_iter()
        .map(|l| (l, Compression::Zstd))
        .chain([
            (Layout::Cdr, Compression::None),
            (Layout::Block, Compression::None),
        ]);
    for (layout, compression) in cases {
        let config = WriterConfig {
            layout,
            chunk_size_bytes: 4096, // dozens of chunks
            block_len: 100,
            compression,
            ..Default::default()
        };
        let bytes = write_mem(&log, &config);
        let back = read_mem(&bytes, &ReadConfig::default()).expect("read back");
        assert_eq!(back.log, log, "{layout} {compression:?}");
        let messages = if layout == Layout::Block { 30 } else { 3000 };
        let summary = mcap::Summary::read(&bytes)
            .expect("summary parses")
            .expect("summary present");
        let stats = summary.stats.as_ref().expect("statistics");
        assert_eq!(stats.message_count, messages, "{layout}");
        assert_eq!(stats.metadata_count, 2);
        assert_eq!(stats.schema_count, 1);
        assert_eq!(stats.channel_count, 1);
        assert_eq!(stats.chunk_count as usize, summary.chunk_indexes.len());
        assert!(summary.chunk_indexes.len() > 2, "{layout}: one chunk only");
        assert_eq!(stats.message_start_time, expected_times[0]);
        let last = if layout == Layout::Block {
            expected_times[2900]
        } else {
            expected_times[2999]
        };
        assert_eq!(stats.message_end_time, last);
        let (&id, channel) = summary.channels.iter().next().expect("channel");
        assert_eq!(channel.topic, "/motor/currents");
        assert_eq!(stats.channel_message_counts.get(&id), Some(&messages));

        // Chunk indexes point at chunks whose messages the message indexes locate.
        let mut times = Vec::new();
        for index in &summary.chunk_indexes {
            let streamed: Vec<u64> = summary
                .stream_chunk(&bytes, index)
                .expect("chunk")
                .map(|m| m.expect("message").log_time)
                .collect();
            let entries = summary.read_message_indexes(&bytes, index).expect("index");
            let entries = &entries[channel];
            let indexed: Vec<u64> = entries.iter().map(|e| e.log_time).collect();
            assert_eq!(indexed, streamed, "{layout}");
            assert_eq!(index.message_start_time, streamed[0]);
            assert_eq!(index.message_end_time, *streamed.last().expect("one"));
            let name = if compression == Compression::None {
                ""
            } else {
                "zstd"
            };
            assert_eq!(index.compression, name);
            if compression == Compression::None {
                assert_eq!(index.compressed_size, index.uncompressed_size);
            }
            // The chunk record's opcode sits at the indexed offset.
            assert_eq!(bytes[index.chunk_start_offset as usize], 0x06);
            times.extend(streamed);
        }
        let step = if layout == Layout::Block { 100 } else { 1 };
        let want: Vec<u64> = expected_times.iter().step_by(step).copied().collect();
        assert_eq!(times, want, "{layout}");

        // Linear reading with chunk CRC checks sees every message in order.
        let options = mcap::read::Options::ValidateChunkCrcs.into();
        let linear: Vec<u64> = mcap::MessageStream::new_with_options(&bytes, options)
            .expect("stream")
            .map(|m| m.expect("message, chunk CRC ok").log_time)
            .collect();
        assert_eq!(linear, want);

        // Metadata indexes point at the Metadata records.
        assert_eq!(summary.metadata_indexes.len(), 2);
        for m in &summary.metadata_indexes {
            let at = m.offset as usize;
            assert_eq!(bytes[at], 0x0c);
            assert_eq!(u64_at(&bytes, at + 1) + 9, m.length);
        }

        // Footer (last 8 bytes are the magic): summary start, summary offset start, CRC of
        // the summary section through the footer's summary_offset_start field.
        let footer = bytes.len() - 8 - 29;
        assert_eq!(bytes[footer], 0x02);
        assert_eq!(u64_at(&bytes, footer + 1), 20);
        let summary_start = u64_at(&bytes, footer + 9) as usize;
        let summary_crc =
            u32::from_le_bytes(bytes[footer + 25..footer + 29].try_into().expect("4"));
        assert_eq!(summary_crc, crc(&bytes[summary_start..footer + 25]));
        // Data End sits just before the summary, with the CRC of everything before it.
        let data_end = summary_start - 13;
        assert_eq!(bytes[data_end], 0x0f);
        let data_crc =
            u32::from_le_bytes(bytes[data_end + 9..data_end + 13].try_into().expect("4"));
        assert_eq!(data_crc, crc(&bytes[..data_end]));
    }
}

/// A hand-built MCAP file whose records (all but messages and the footer) carry trailing
/// bytes after their known fields, as the spec allows for fields added by later versions
/// (the `pad` variants of the MCAP conformance suite): chunked (uncompressed or zstd) or
/// not, with metadata and an attachment.
fn padded_file(chunk: Option<&str>) -> Vec<u8> {
    const PAD: &[u8] = b"\x07future";
    fn rec(out: &mut Vec<u8>, op: u8, body: &[u8], pad: bool) {
        out.push(op);
        let extra = if pad { PAD.len() } else { 0 };
        out.extend_from_slice(&((body.len() + extra) as u64).to_le_bytes());
        out.extend_from_slice(body);
        if pad {
            out.extend_from_slice(PAD);
        }
    }
    fn str32(b: &mut Vec<u8>, s: &[u8]) {
        b.extend_from_slice(&(s.len() as u32).to_le_bytes());
        b.extend_from_slice(s);
    }
    let mut f = mcap::MAGIC.to_vec();
    let mut b = Vec::new();
    str32(&mut b, b"");
    str32(&mut b, b"pad-test");
    rec(&mut f, 0x01, &b, true); // Header
    b.clear();
    b.extend_from_slice(&1u16.to_le_bytes());
    str32(&mut b, CDR_SCHEMA.0.as_bytes());
    str32(&mut b, CDR_SCHEMA.1.as_bytes());
    str32(&mut b, CDR_SCHEMA.2.as_bytes());
    rec(&mut f, 0x03, &b, true); // Schema
    b.clear();
    b.extend_from_slice(&1u16.to_le_bytes()); // channel id
    b.extend_from_slice(&1u16.to_le_bytes()); // schema id
    str32(&mut b, b"/motor/currents");
    str32(&mut b, b"cdr");
    b.extend_from_slice(&0u32.to_le_bytes()); // empty metadata map
    rec(&mut f, 0x04, &b, true); // Channel
    let mut messages = Vec::new();
    let mut index = Vec::new();
    for (i, (t, data)) in uniform(20, 1000).into_iter().enumerate() {
        index.extend_from_slice(&t.to_le_bytes());
        index.extend_from_slice(&(messages.len() as u64).to_le_bytes());
        let mut m = 1u16.to_le_bytes().to_vec();
        m.extend_from_slice(&(i as u32).to_le_bytes());
        m.extend_from_slice(&t.to_le_bytes());
        m.extend_from_slice(&t.to_le_bytes());
        m.extend_from_slice(&data);
        rec(&mut messages, 0x05, &m, false);
    }
    match chunk {
        None => f.extend_from_slice(&messages),
        Some(compression) => {
            let stored = match compression {
                "zstd" => zstd::bulk::compress(&messages, 3).expect("zstd"),
                _ => messages.clone(),
            };
            b.clear();
            b.extend_from_slice(&1000u64.to_le_bytes());
            b.extend_from_slice(&20_000u64.to_le_bytes());
            b.extend_from_slice(&(messages.len() as u64).to_le_bytes());
            b.extend_from_slice(&crc32fast::hash(&messages).to_le_bytes());
            str32(&mut b, compression.as_bytes());
            b.extend_from_slice(&(stored.len() as u64).to_le_bytes());
            b.extend_from_slice(&stored);
            rec(&mut f, 0x06, &b, true); // Chunk
            b.clear();
            b.extend_from_slice(&1u16.to_le_bytes());
            b.extend_from_slice(&(index.len() as u32).to_le_bytes());
            b.extend_from_slice(&index);
            rec(&mut f, 0x07, &b, true); // Message Index
        }
    }
    b.clear();
    str32(&mut b, b"condition");
    let mut map = Vec::new();
    str32(&mut map, b"label");
    str32(&mut map, b"healthy");
    b.extend_from_slice(&(map.len() as u32).to_le_bytes());
    b.extend_from_slice(&map);
    rec(&mut f, 0x0c, &b, true); // Metadata
    b.clear();
    b.extend_from_slice(&5u64.to_le_bytes()); // log time
    b.extend_from_slice(&6u64.to_le_bytes()); // create time
    str32(&mut b, b"notes.txt");
    str32(&mut b, b"text/plain");
    b.extend_from_slice(&3u64.to_le_bytes());
    b.extend_from_slice(b"abc");
    b.extend_from_slice(&crc32fast::hash(b"abc").to_le_bytes());
    rec(&mut f, 0x09, &b, true); // Attachment
    rec(&mut f, 0x0f, &0u32.to_le_bytes(), true); // Data End (no CRC)
    rec(&mut f, 0x02, &[0; 20], false); // Footer: no summary
    f.extend_from_slice(mcap::MAGIC);
    f
}

#[test]
fn records_with_trailing_fields_are_read_like_plain_ones() {
    let config = ReadConfig::default().check().expect("config");
    for chunk in [None, Some(""), Some("zstd")] {
        let bytes = padded_file(chunk);
        let back = read_mem(&bytes, &ReadConfig::default()).expect("padded file reads");
        assert_eq!(back.log.len(), 20, "{chunk:?}");
        assert_eq!(back.log.ib[3], -3.0);
        assert_eq!(back.log.sample_rate_hz, 1e6);
        assert_eq!(back.log.metadata[0].entries["label"], "healthy");
        let sized = read_currents_seekable(Cursor::new(bytes.as_slice()), &config).expect("ok");
        assert_eq!(sized, back);
        let info = inspect(Cursor::new(&bytes), &config).expect("inspect");
        assert_eq!(info.attachments.len(), 1, "{chunk:?}");
        assert_eq!(info.attachments[0].name, "notes.txt");
        assert!(info.problems.is_empty(), "{chunk:?}: {:?}", info.problems);
        // The official reader agrees that the file is valid, when it is at hand.
        let python = std::env::var_os("MOTORDIAG_PYTHON");
        if python.is_none() {
            crate::missing_environment(NO_PYTHON);
        }
        if let Some(python) = python {
            let dir = tempfile::tempdir().expect("tempdir");
            let path = dir.path().join("padded.mcap");
            std::fs::write(&path, &bytes).expect("write");
            let script = "import sys\nfrom mcap.reader import NonSeekingReader\n\
                with open(sys.argv[1], 'rb') as f:\n    \
                n = sum(1 for _ in NonSeekingReader(f, validate_crcs=True).iter_messages())\n\
                print(n)\n";
            let out = std::process::Command::new(&python)
                .arg("-c")
                .arg(script)
                .arg(&path)
                .output()
                .expect("python");
            assert_eq!(
                String::from_utf8_lossy(&out.stdout).trim(),
                "20",
                "{chunk:?}: {}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
    }
}

/// The official Python reader, both ways: the linear reader with chunk and data-section CRC
/// checks, and the indexed reader through the summary, on a many-chunk file.
#[test]
fn python_mcap_reader_validates_crcs_and_indexes_of_many_chunks() {
    let Some(python) = std::env::var_os("MOTORDIAG_PYTHON") else {
        crate::missing_environment(NO_PYTHON);
        return;
    };
    let script = r#"
import sys
from mcap.reader import NonSeekingReader, SeekingReader
path, want = sys.argv[1], int(sys.argv[2])
with open(path, "rb") as f:
    linear = [m.log_time for _, _, m in NonSeekingReader(f, validate_crcs=True).iter_messages()]
with open(path, "rb") as f:
    r = SeekingReader(f, validate_crcs=True)
    s = r.get_summary()
    indexed = [m.log_time for _, _, m in r.iter_messages(start_time=linear[1])]
    backwards = [m.log_time for _, _, m in r.iter_messages(reverse=True)]
    meta = sorted(m.name for m in r.iter_metadata())
assert len(linear) == want, len(linear)
assert indexed == linear[1:], "indexed read differs"
assert backwards == linear[::-1], "reverse read differs"
assert s.statistics.message_count == want
assert len(s.chunk_indexes) == s.statistics.chunk_count > 2
assert meta == ["condition", "motor"], meta
print("ok")
"#;
    let dir = tempfile::tempdir().expect("tempdir");
    let log = noisy_log(3000, 10_000.0, 8);
    let cases = [
        (Layout::Cdr, Compression::Zstd),
        (Layout::Block, Compression::Zstd),
        (Layout::Cdr, Compression::None),
    ];
    for (layout, compression) in cases {
        let path = dir.path().join(format!("{layout}-{compression:?}.mcap"));
        let config = WriterConfig {
            layout,
            chunk_size_bytes: 4096,
            block_len: 100,
            compression,
            ..Default::default()
        };
        write_log_file(&path, &log, &config).expect("write");
        let want = if layout == Layout::Block {
            "30"
        } else {
            "3000"
        };
        let out = std::process::Command::new(&python)
            .arg("-c")
            .arg(script)
            .arg(&path)
            .arg(want)
            .output()
            .expect("run python");
        assert!(
            out.status.success() && out.stdout.starts_with(b"ok"),
            "python on {layout}: {}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

/// The official Python reader (`mcap` + Foxglove's `mcap-ros2-support` CDR decoder) decodes a
/// log with phase voltages: the voltage schema with its six float64 fields, and every
/// current and voltage bit for bit.
#[test]
fn python_mcap_reader_decodes_a_log_with_voltages() {
    let Some(python) = std::env::var_os("MOTORDIAG_PYTHON") else {
        crate::missing_environment(NO_PYTHON);
        return;
    };
    let log = noisy_log(300, 2000.0, 23);
    let mut rng = ChaCha8Rng::seed_from_u64(24);
    let volts: [Vec<f64>; 3] =
        std::array::from_fn(|_| (0..300).map(|_| rng.random_range(-400.0..400.0)).collect());
    let config = WriterConfig {
        voltages: true,
        ..Default::default()
    };
    let mut w = CurrentWriter::new(Cursor::new(Vec::new()), &config, 2000.0, 0).expect("w");
    for record in &log.metadata {
        w.write_metadata(record).expect("metadata");
    }
    let [va, vb, vc] = &volts;
    w.push_with_voltages(&log.ia, &log.ib, &log.ic, va, vb, vc)
        .expect("push");
    let bytes = w.finish().expect("finish").0.into_inner();
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("voltages.mcap");
    std::fs::write(&path, bytes).expect("write");
    let out = std::process::Command::new(&python)
        .arg(workspace_root().join("tests/python/read_currents.py"))
        .arg(&path)
        .output()
        .expect("run python");
    assert!(
        out.status.success(),
        "python failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let parsed: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    assert_eq!(parsed["schema_name"], motordiag_log::VOLTAGE_SCHEMA_NAME);
    let fields: Vec<String> = parsed["schema_fields"]
        .as_array()
        .expect("fields")
        .iter()
        .map(|f| {
            format!(
                "{} {}",
                f[0].as_str().unwrap_or(""),
                f[1].as_str().unwrap_or("")
            )
        })
        .collect();
    let want: Vec<String> = ["ia", "ib", "ic", "va", "vb", "vc"]
        .iter()
        .map(|n| format!("float64 {n}"))
        .collect();
    assert_eq!(fields, want);
    let series = |k: &str| -> Vec<f64> {
        parsed[k]
            .as_array()
            .unwrap_or_else(|| panic!("no {k}"))
            .iter()
            .map(|v| v.as_f64().expect("number"))
            .collect()
    };
    for (k, want) in [
        ("ia", &log.ia),
        ("ib", &log.ib),
        ("ic", &log.ic),
        ("va", va),
        ("vb", vb),
        ("vc", vc),
    ] {
        assert_eq!(bits(&series(k)), bits(want), "{k}");
    }
    assert_eq!(parsed["log_time_ns"][7].as_u64(), Some(7 * 500_000));
}
