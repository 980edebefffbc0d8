//! Bad input: empty, random, truncated, lz4, fuzz findings, the conformance files and a generated matrix never panic.

use super::*;

#[test]
fn empty_random_and_truncated_inputs_give_clear_errors() {
    let err = read_mem(&[], &ReadConfig::default()).unwrap_err();
    assert!(matches!(err, LogError::EmptyFile), "{err}");
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for len in [1usize, 7, 8, 100, 5000] {
        let junk: Vec<u8> = (0..len).map(|_| rng.random()).collect();
        let err = read_mem(&junk, &ReadConfig::default()).unwrap_err();
        assert!(matches!(err, LogError::NotMcap), "{len}: {err}");
    }
    let good = write_mem(&noisy_log(3000, 1e4, 2), &WriterConfig::default());
    for cut in (9..good.len()).step_by(good.len() / 97) {
        let err = read_mem(&good[..cut], &ReadConfig::default()).unwrap_err();
        assert!(matches!(err, LogError::Truncated), "cut {cut}: {err}");
        assert!(
            inspect(
                Cursor::new(&good[..cut]),
                &ReadConfig::default().check().expect("c")
            )
            .is_err(),
            "cut {cut}"
        );
    }
    // A flipped byte inside a chunk: a CRC or decoding error, never a panic.
    let mut bad = good.clone();
    let mid = bad.len() / 3;
    bad[mid] ^= 0x55;
    assert!(read_mem(&bad, &ReadConfig::default()).is_err());
}

#[test]
fn lz4_chunks_give_an_unsupported_compression_error() {
    // Magic, Header record, then a Chunk record claiming lz4 compression.
    let mut f = b"\x89MCAP0\r\n".to_vec();
    let mut header = Vec::new();
    for s in ["", "hand-made"] {
        header.extend_from_slice(&(s.len() as u32).to_le_bytes());
        header.extend_from_slice(s.as_bytes());
    }
    f.push(0x01);
    f.extend_from_slice(&(header.len() as u64).to_le_bytes());
    f.extend_from_slice(&header);
    let payload = [1u8, 2, 3, 4];
    let mut chunk = Vec::new();
    chunk.extend_from_slice(&0u64.to_le_bytes()); // start time
    chunk.extend_from_slice(&0u64.to_le_bytes()); // end time
    chunk.extend_from_slice(&100u64.to_le_bytes()); // uncompressed size
    chunk.extend_from_slice(&0u32.to_le_bytes()); // crc
    chunk.extend_from_slice(&3u32.to_le_bytes());
    chunk.extend_from_slice(b"lz4");
    chunk.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    chunk.extend_from_slice(&payload);
    f.push(0x06);
    f.extend_from_slice(&(chunk.len() as u64).to_le_bytes());
    f.extend_from_slice(&chunk);
    let err = read_mem(&f, &ReadConfig::default()).unwrap_err();
    assert!(
        matches!(&err, LogError::UnsupportedCompression { compression } if compression == "lz4"),
        "{err}"
    );
}

#[test]
fn conformance_files_never_panic() {
    let Some(dir) = conformance::conformance_dir() else {
        crate::missing_environment("no MCAP conformance folder (see conformance::conformance_dir)");
        return;
    };
    let entries = std::fs::read_dir(&dir).expect("ls");
    let config = ReadConfig::default().check().expect("c");
    let mut files = 0;
    let mut lfs_pointers = 0;
    for entry in entries {
        let path = entry.expect("entry").path();
        if path.extension().is_none_or(|e| e != "mcap") {
            continue;
        }
        files += 1;
        let head = std::fs::read(&path).expect("read");
        if head.starts_with(b"version https://git-lfs") {
            lfs_pointers += 1;
        }
        let info = motordiag_log::inspect_file(&path, &config);
        let read = motordiag_log::read_currents_file(&path, &config);
        // None of them holds currents: reading must fail with a clear message.
        let err = read.expect_err("no currents in conformance files");
        assert!(!err.to_string().is_empty());
        if let Ok(info) = info {
            assert!(info.currents.is_none(), "{}", path.display());
        }
    }
    if lfs_pointers > 0 {
        eprintln!(
            "note: {lfs_pointers} of {files} conformance files are Git LFS pointers, not MCAP; \
             they only test the not-MCAP path (see generated_variants_never_panic)"
        );
    }
    assert!(files > 400, "only {files} files");
}

/// A home-made conformance matrix (the shared conformance files may be LFS pointers): every
/// combination of chunking, compression, summary, indexes and record kinds, written with the
/// mcap crate, goes through `inspect` and the reader.
#[test]
fn generated_variants_never_panic() {
    let config = ReadConfig::default().check().expect("c");
    let mut n = 0;
    for bits in 0u32..64 {
        let chunked = bits & 1 != 0;
        let zstd = bits & 2 != 0;
        let summary = bits & 4 != 0;
        let indexes = bits & 8 != 0;
        let extras = bits & 16 != 0;
        let currents = bits & 32 != 0;
        let opts = mcap::WriteOptions::new()
            .use_chunks(chunked)
            .compression(zstd.then_some(mcap::Compression::Zstd))
            .emit_summary_records(summary)
            .emit_summary_offsets(summary)
            .emit_statistics(summary)
            .emit_message_indexes(indexes)
            .emit_chunk_indexes(indexes)
            .emit_metadata_indexes(indexes)
            .emit_attachment_indexes(indexes);
        let mut w = opts.create(Cursor::new(Vec::new())).expect("writer");
        if extras {
            w.attach(&mcap::Attachment {
                log_time: 1,
                create_time: 2,
                name: "motor.toml".into(),
                media_type: "application/toml".into(),
                data: std::borrow::Cow::Borrowed(b"rs_ohm = 2.3"),
            })
            .expect("attach");
            w.write_metadata(&mcap::records::Metadata {
                name: "condition".into(),
                metadata: [("mu".to_string(), "0.01".to_string())].into(),
            })
            .expect("metadata");
            // A schemaless channel with binary messages.
            let ch = w
                .add_channel(0, "/raw", "application/octet-stream", &BTreeMap::new())
                .expect("channel");
            for i in 0..5u64 {
                let h = mcap::records::MessageHeader {
                    channel_id: ch,
                    sequence: i as u32,
                    log_time: i,
                    publish_time: i,
                };
                w.write_to_known_channel(&h, &[1, 2, 3]).expect("msg");
            }
        }
        if currents {
            let s = w
                .add_schema(CDR_SCHEMA.0, CDR_SCHEMA.1, CDR_SCHEMA.2.as_bytes())
                .expect("schema");
            let ch = w
                .add_channel(s, "/motor/currents", "cdr", &BTreeMap::new())
                .expect("channel");
            for (i, (t, data)) in uniform(20, 1000).into_iter().enumerate() {
                let h = mcap::records::MessageHeader {
                    channel_id: ch,
                    sequence: i as u32,
                    log_time: t,
                    publish_time: t,
                };
                w.write_to_known_channel(&h, &data).expect("msg");
            }
        }
        w.finish().expect("finish");
        let bytes = w.into_inner().into_inner();
        n += 1;
        let info = inspect(Cursor::new(&bytes), &config).expect("inspect a valid file");
        // Index records alone also make a summary section; summary records always do.
        assert!(info.has_summary || !summary, "variant {bits}");
        assert_eq!(
            info.attachments.len(),
            usize::from(extras),
            "variant {bits}"
        );
        assert_eq!(info.metadata.len(), usize::from(extras), "variant {bits}");
        let read = read_mem(&bytes, &ReadConfig::default());
        if currents {
            let back = read.expect("currents variant reads");
            assert_eq!(back.log.len(), 20);
            assert_eq!(back.log.ib[3], -3.0);
            assert_eq!(back.log.sample_rate_hz, 1e6);
        } else {
            assert!(
                matches!(read, Err(LogError::NoCurrentChannel { .. })),
                "variant {bits}"
            );
        }
    }
    assert_eq!(n, 64);
}

/// Regression (found by `fuzz/` in its first run): a Header record declaring a 4 GiB string
/// made the `mcap` crate's parser try to allocate it and abort the process.
#[test]
fn fuzz_oom_header_with_huge_string_length_is_a_clean_error() {
    let mut bytes = vec![
        137, 77, 67, 65, 80, 48, 13, 10, 1, 6, 0, 0, 0, 0, 0, 0, 0, 0,
    ];
    bytes.extend_from_slice(&[255; 34]);
    let err = read_mem(&bytes, &ReadConfig::default()).unwrap_err();
    assert!(err.to_string().contains("malformed header record"), "{err}");
}

/// Regression (found by `fuzz/` in its second run): a record inside an uncompressed chunk
/// that is longer than the chunk made the `mcap` sans-io reader panic (subtract overflow).
#[test]
fn fuzz_record_longer_than_its_chunk_is_a_clean_error() {
    let bytes: Vec<u8> = vec![
        137, 77, 67, 65, 80, 48, 13, 10, 0, 9, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 64, 0, 0, 0, 0, 0, 6,
        0, 0, 6, 0, 0, 0, 0, 0, 0, 137, 77, 67, 65, 48, 13, 10, 0, 0, 0, 0, 0, 0, 255, 4, 0, 0, 0,
        0, 0, 9, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 15, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
        0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 36, 0, 0, 0, 10,
        48, 0, 0,
    ];
    assert!(read_mem(&bytes, &ReadConfig::default()).is_err());
    let config = ReadConfig::default().check().expect("c");
    assert!(inspect(Cursor::new(&bytes), &config).is_err());
}
