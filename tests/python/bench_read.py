#!/usr/bin/env python3
"""Time the official Python MCAP reader on a current log (compare with benches/log.rs).

Usage: bench_read.py FILE.mcap   (e.g. target/bench-log-cdr.mcap written by the bench)

Reads every message on /motor/currents and decodes it with mcap-ros2-support, as a user
would; prints samples, seconds and samples per second.
"""
import sys
import time

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory


def main() -> int:
    path = sys.argv[1]
    factory = DecoderFactory()
    start = time.perf_counter()
    n = 0
    total = 0.0
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[factory])
        for _s, _c, _m, msg in reader.iter_decoded_messages(topics=["/motor/currents"]):
            total += msg.ia + msg.ib + msg.ic
            n += 1
    elapsed = time.perf_counter() - start
    print(f"python mcap reader: {n} samples in {elapsed:.3f} s = {n / elapsed / 1e6:.3f} M samples/s (checksum {total:.3f})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
