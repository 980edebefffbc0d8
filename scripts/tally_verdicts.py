#!/usr/bin/env python3
"""Diagnoses every log of a dataset and counts the verdicts per condition.

Usage: scripts/tally_verdicts.py MOTORDIAG MANIFEST.csv [--model MODEL] [--by COL,COL...]

Runs `MOTORDIAG diagnose --json` on the logs that MANIFEST.csv (written by `motordiag
dataset`) lists and prints, per condition (the label with its fault resistance, and the
columns given by --by, default supply_hz,sample_rate_hz), the logs flagged as faulty of all
logs, the fault windows of the decided windows, and the logs that could not be told.
"""
import argparse
import collections
import csv
import json
import os
import subprocess
import sys


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("motordiag")
    ap.add_argument("manifest")
    ap.add_argument("--model")
    ap.add_argument("--by", default="supply_hz,sample_rate_hz")
    args = ap.parse_args()
    base = os.path.dirname(args.manifest)
    with open(args.manifest, newline="") as f:
        rows = list(csv.DictReader(f))
    files = [os.path.join(base, r["path"]) for r in rows]
    verdicts = {}
    for i in range(0, len(files), 200):
        cmd = [args.motordiag, "diagnose", "--json"]
        if args.model:
            cmd += ["--model", args.model]
        out = subprocess.run(cmd + files[i : i + 200], capture_output=True, text=True)
        # 0 healthy, 3 some fault, 4 some cannot tell: all verdicts (README "Exit codes").
        if out.returncode not in (0, 3, 4):
            sys.exit(out.stderr)
        for v in json.loads(out.stdout):
            verdicts[v["path"]] = v
    by = [c for c in args.by.split(",") if c]
    tally = collections.defaultdict(lambda: collections.Counter())
    for r, path in zip(rows, files):
        v = verdicts[path]
        cond = r["label"]
        if r["label"] != "healthy":
            cond += f" at {r['fault_resistance_ohm']} ohm"
        t = tally[(cond, *(r[c] for c in by))]
        t["logs"] += 1
        t["flagged"] += v["verdict"] == "fault"
        t["cannot_tell"] += v["verdict"] == "cannot_tell"
        t["fault_windows"] += v["fault_windows"]
        t["decided"] += v["decided"]

    def number_first(x):
        try:
            return (0, float(x), "")
        except ValueError:
            return (1, 0.0, x)

    def order(key):
        return (key[0] != "healthy", key[0], *(number_first(x) for x in key[1:]))

    print("| condition | " + " | ".join(by) + " | logs flagged | fault windows | cannot tell |")
    print("|---" * (len(by) + 4) + "|")
    for key in sorted(tally, key=order):
        t = tally[key]
        print(
            f"| {key[0]} | " + " | ".join(key[1:])
            + f" | {t['flagged']}/{t['logs']} | {t['fault_windows']}/{t['decided']}"
            + f" | {t['cannot_tell']} |"
        )


if __name__ == "__main__":
    main()
