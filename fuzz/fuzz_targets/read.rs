//! Arbitrary bytes into the current reader and the inspector: they must return Ok or an
//! error, never panic, hang or allocate without bound.
#![no_main]

use std::io::Cursor;

use libfuzzer_sys::fuzz_target;
use motordiag_log::{inspect, read_currents, ReadConfig};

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
        let _ = read_currents(Cursor::new(data), &config);
        let _ = inspect(Cursor::new(data), &config);
    }
});
