//! Arbitrary bytes into the current reader and the inspector: they must return Ok or an
//! error, never panic, hang or allocate without bound.
#![no_main]

use std::io::Cursor;

use libfuzzer_sys::fuzz_target;
use motordiag_log::{inspect, read_currents, read_currents_seekable, ReadConfig};

fuzz_target!(|data: &[u8]| {
    let strict = ReadConfig {
        max_record_bytes: 1 << 20,
        ..Default::default()
    };
    let lenient = ReadConfig {
        allow_gaps: true,
        topic: Some("/motor/currents".into()),
        ..strict.clone()
    };
    for config in [strict, lenient] {
        let config = config.check().expect("valid config");
        let streamed = read_currents(Cursor::new(data), &config);
        // The summary-sized read must agree with the plain one, whatever the summary says.
        let sized = read_currents_seekable(Cursor::new(data), &config);
        match (&streamed, &sized) {
            (Ok(a), Ok(b)) => assert!(a == b, "sized read differs"),
            (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string()),
            _ => panic!("one read failed, the other did not"),
        }
        let _ = inspect(Cursor::new(data), &config);
    }
});
