//! Arbitrary bytes into the current reader and the inspector: they must return Ok or an
//! error, never panic, hang or allocate without bound.
#![no_main]

use std::io::Cursor;

use libfuzzer_sys::fuzz_target;
use motordiag_log::{inspect, read_currents, read_currents_seekable, stream_currents, ReadConfig};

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
        // The streaming pass hands out the same samples and reaches the same verdict (these
        // inputs are far too small for the one documented difference: a default-topic
        // channel declared after 65 536 samples of another).
        let mut times = Vec::new();
        let mut ia = Vec::new();
        let stream = stream_currents(Cursor::new(data), &config, |b| {
            times.extend_from_slice(b.time_ns);
            ia.extend_from_slice(b.ia);
            Ok(())
        });
        match (&streamed, &stream) {
            (Ok(a), Ok(b)) => {
                assert!(a.time_ns == times, "streamed times differ");
                assert!(a.log.ia.iter().map(|x| x.to_bits()).eq(ia.iter().map(|x| x.to_bits())));
                assert!(a.log.sample_rate_hz.to_bits() == b.sample_rate_hz.to_bits());
                assert!(a.warnings == b.warnings && a.topic == b.topic);
            }
            (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string()),
            (a, b) => panic!("read {:?} but stream {:?}", a.as_ref().err(), b.as_ref().err()),
        }
        let _ = inspect(Cursor::new(data), &config);
    }
});
