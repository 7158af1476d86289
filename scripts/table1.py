#!/usr/bin/env python3
"""The report's Table 1 beside ours, as a Markdown table, from the results of studies/table1.json.

    scripts/table1.py out/studies/table1/results.csv > docs/studies/table1/table1.md

For each of the report's 17 rows: its settings and time (ms, GPU shading, CPU clustering), our
VPL count, our render seconds (rows + clustering + columns, the shading work the report timed),
the speed-up of MRCS over the full render of the same VPLs and MRCS's relative RMSE against that
full render over the pixels that see no emitter. Each row is several runs (ID-s1, ID-s2, ...: MRCS
seeds, or repeats of the full render): its time is their median, which a busy machine disturbs
least, its error their mean +- std. Our extra rows with the paper's phase 1
(`sampling`) follow the report's. Runs in the venv of scripts/setup.sh (mrcs.analysis does the work).
"""
import sys

from mrcs import analysis


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    print("\n".join(analysis.table1(analysis.read_results(sys.argv[1])[1])))


if __name__ == "__main__":
    main()
