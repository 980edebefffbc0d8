//! `inspect` reports a footer whose summary offsets point nowhere and a wrong summary CRC
//! (hand-corrupted copies of a good file), and still describes the file.

use std::io::Cursor;

use motordiag_log::{inspect, Inspection, ReadConfig, WriterConfig};

/// Footer record (opcode 1 + length 8 + three fields 20) and the closing magic.
const TAIL: usize = 29 + 8;

fn good_file() -> Vec<u8> {
    let log = super::noisy_log(2000, 1e4, 7);
    super::write_mem(&log, &WriterConfig::default())
}

fn inspect_bytes(bytes: &[u8]) -> Inspection {
    let config = ReadConfig::default().check().expect("config");
    inspect(Cursor::new(bytes), &config).expect("inspect")
}

fn footer(bytes: &[u8]) -> (usize, u64, u64) {
    let at = bytes.len() - TAIL;
    assert_eq!(bytes[at], 0x02, "footer opcode");
    let u64_at = |i: usize| u64::from_le_bytes(bytes[i..i + 8].try_into().expect("8"));
    (at, u64_at(at + 9), u64_at(at + 17))
}

/// Rewrites the footer's summary start and summary offset start, with a CRC that is right
/// for the new footer over the summary at `crc_from`.
fn with_footer(bytes: &[u8], start: u64, offsets: u64, crc_from: usize) -> Vec<u8> {
    let mut b = bytes.to_vec();
    let (at, _, _) = footer(&b);
    b[at + 9..at + 17].copy_from_slice(&start.to_le_bytes());
    b[at + 17..at + 25].copy_from_slice(&offsets.to_le_bytes());
    let crc = crc32fast::hash(&b[crc_from..at + 25]);
    b[at + 25..at + 29].copy_from_slice(&crc.to_le_bytes());
    b
}

#[test]
fn our_file_has_a_consistent_footer_and_summary_crc() {
    let bytes = good_file();
    let (at, start, offsets) = footer(&bytes);
    assert!(start > 0 && start < offsets && (offsets as usize) < at);
    // The CRC helper reproduces the writer's CRC: the corruptions below change only what
    // they say.
    let same = with_footer(&bytes, start, offsets, start as usize);
    assert_eq!(same, bytes);
    assert!(inspect_bytes(&bytes).problems.is_empty());
}

#[test]
fn summary_offset_past_the_end_of_the_file_is_a_problem() {
    let bytes = good_file();
    let (_, start, offsets) = footer(&bytes);
    let len = bytes.len() as u64;
    let bad = with_footer(&bytes, len + 4096, offsets, start as usize);
    let info = inspect_bytes(&bad);
    assert_eq!(info.problems.len(), 1, "{:?}", info.problems);
    let p = &info.problems[0];
    assert!(
        p.contains(&format!("summary start ({})", len + 4096))
            && p.contains(&format!("past the end of the file ({len} bytes)")),
        "{p}"
    );
    // The samples are still read in order.
    assert_eq!(info.currents.expect("currents").sample_count, 2000);

    let bad = with_footer(&bytes, start, len + 1, start as usize);
    let info = inspect_bytes(&bad);
    assert_eq!(info.problems.len(), 1, "{:?}", info.problems);
    assert!(
        info.problems[0].contains("summary offset section start")
            && info.problems[0].contains("past the end"),
        "{:?}",
        info.problems
    );
}

#[test]
fn summary_offset_into_the_data_section_is_a_problem() {
    let bytes = good_file();
    let (_, start, offsets) = footer(&bytes);
    let bad = with_footer(&bytes, 8, offsets, start as usize);
    let info = inspect_bytes(&bad);
    assert_eq!(info.problems.len(), 1, "{:?}", info.problems);
    assert!(
        info.problems[0].contains(&format!(
            "summary start (8) does not point at the summary section, which starts at byte {start}"
        )),
        "{:?}",
        info.problems
    );
}

#[test]
fn wrong_summary_crc_is_a_problem() {
    let bytes = good_file();
    let (at, start, _) = footer(&bytes);
    // A flipped bit inside the summary (the first byte after its first record's opcode and
    // length, i.e. in its body), then one in the stored CRC itself.
    for flip in [start as usize + 9, at + 25] {
        let mut bad = bytes.clone();
        bad[flip] ^= 0x10;
        let config = ReadConfig::default().check().expect("config");
        let Ok(info) = inspect(Cursor::new(&bad), &config) else {
            // A flip that breaks the record's structure is an error of its own; the stored
            // CRC flip below always parses.
            assert_ne!(flip, at + 25);
            continue;
        };
        assert!(
            info.problems
                .iter()
                .any(|p| p.contains("summary section's CRC is wrong")),
            "flip at {flip}: {:?}",
            info.problems
        );
    }
}
