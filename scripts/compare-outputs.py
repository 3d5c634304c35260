#!/usr/bin/env python3
"""Compares two folders written by scripts/regression-outputs.sh: every summary.json without its timing keys
(*time_ms, *_us), and every CSV, byte for byte. Prints one line per difference and exits 1 if there is any."""
import json, pathlib, sys

TIMING = ("time_ms", "_us")

def strip(o):
    if isinstance(o, dict):
        return {k: strip(v) for k, v in o.items() if not k.endswith(TIMING)}
    if isinstance(o, list):
        return [strip(v) for v in o]
    return o

def main(a, b):
    a, b = pathlib.Path(a), pathlib.Path(b)
    bad = 0
    for fa in sorted(a.rglob("*")):
        rel = fa.relative_to(a)
        fb = b / rel
        if fa.suffix not in (".json", ".csv", ".txt") or fa.name == "study.json" and False:
            continue
        if not fb.exists():
            print(f"missing: {rel}"); bad += 1; continue
        if fa.name == "summary.json":
            if strip(json.loads(fa.read_text())) != strip(json.loads(fb.read_text())):
                print(f"differs: {rel}"); bad += 1
        elif fa.read_bytes() != fb.read_bytes():
            print(f"differs: {rel}"); bad += 1
    print(f"compare-outputs: {bad} difference(s)")
    return 1 if bad else 0

if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:3]))
