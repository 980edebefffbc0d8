#!/usr/bin/env python3
"""Decode a motordiag current log with the official MCAP readers and print it as JSON.

Usage: read_currents.py FILE.mcap [--topic /motor/currents] [--summary]

Uses `mcap` (Foxglove's reader) and `mcap-ros2-support` (its ROS 2 CDR decoder, which needs
no ROS installation) for cdr messages, and the standard json module for json messages.
Prints {"ia": [...], "ib": [...], "ic": [...], "log_time_ns": [...], "metadata": {name:
{key: value}}, "schema_name": ..., "schema_fields": [[type, name], ...]} on stdout, with
"va", "vb", "vc" too when the messages carry the phase voltages; floats are printed by repr,
the shortest form that round-trips.
With --summary, prints only the sample count (for timing the reader).
"""
import argparse
import json
import sys

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("path")
    parser.add_argument("--topic", default="/motor/currents")
    parser.add_argument("--summary", action="store_true")
    args = parser.parse_args()

    ros2 = DecoderFactory()
    decoders = {}
    ia, ib, ic, times = [], [], [], []
    volts = {"va": [], "vb": [], "vc": []}
    schema_name, schema_fields = None, []
    metadata = {}
    with open(args.path, "rb") as f:
        reader = make_reader(f)
        for schema, channel, message in reader.iter_messages(topics=[args.topic]):
            decode = decoders.get(channel.id)
            if decode is None:
                if channel.message_encoding == "json":
                    decode = json.loads
                else:
                    decode = ros2.decoder_for(channel.message_encoding, schema)
                    if decode is None:
                        print(f"cannot decode {channel.message_encoding}", file=sys.stderr)
                        return 1
                decoders[channel.id] = decode
                schema_name = schema.name
                if schema.encoding == "ros2msg":
                    lines = schema.data.decode().splitlines()
                    fields = [ln.split("#")[0].split() for ln in lines]
                    schema_fields = [f[:2] for f in fields if f]
            msg = decode(message.data)
            if not isinstance(msg, dict):
                msg = {k: getattr(msg, k) for k in ("ia", "ib", "ic", "va", "vb", "vc")
                       if hasattr(msg, k)}
            a, b, c = msg["ia"], msg["ib"], msg["ic"]
            for k, v in volts.items():
                if k in msg:
                    v.append(msg[k])
            ia.append(a)
            ib.append(b)
            ic.append(c)
            times.append(message.log_time)
        for record in reader.iter_metadata():
            metadata[record.name] = dict(record.metadata)
    if not times:
        print(f"no messages on {args.topic}", file=sys.stderr)
        return 1
    if args.summary:
        print(len(times))
        return 0
    out = {"ia": ia, "ib": ib, "ic": ic, "log_time_ns": times, "metadata": metadata,
           "schema_name": schema_name, "schema_fields": schema_fields}
    for k, v in volts.items():
        if v:
            out[k] = v
    json.dump(out, sys.stdout)
    return 0


if __name__ == "__main__":
    sys.exit(main())
