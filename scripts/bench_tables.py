#!/usr/bin/env python3
"""docs/BENCHMARKS.md's per-ISA tables from the JSONs scripts/bench_isas.sh writes.

    .venv/bin/python scripts/bench_tables.py docs/bench

Prints the full render against raw Embree (FOLDER/full-*.json) and MRCS at the paper's scale
(FOLDER/mrcs-*.json) as Markdown tables (mrcs.analysis.bench_tables).
"""
import glob
import json
import os
import sys

from mrcs import analysis


def main():
    folder = sys.argv[1]
    runs = {case: [json.load(open(f)) for f in sorted(glob.glob(os.path.join(folder, case + "-*.json")))]
            for case in ("full", "mrcs")}
    print("\n".join(analysis.bench_tables(runs["full"], runs["mrcs"])))


if __name__ == "__main__":
    main()
