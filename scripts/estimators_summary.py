#!/usr/bin/env python3
"""The methods at equal cost, from the results of studies/estimators.json or studies/lightcuts.json.

    scripts/estimators_summary.py out/studies/estimators/results.csv --out docs/studies/estimators
    scripts/estimators_summary.py out/studies/lightcuts/results.csv --out docs/studies/lightcuts \
        --targets 0.05,0.02,0.01

For every scene and method (point rows, block rows, random, Lightcuts), groups the runs by their
cost setting (--columns; Lightcuts: --lightcuts-error) and takes the mean and std over their seeds
of the relative RMSE against the full render, the median render seconds (rows + clustering +
columns; Lightcuts: its trees and cuts. The median is what a busy machine disturbs least) and the
mean shadow rays. Writes OUT/summary.md (the table, and the seconds and shadow rays each method
needs to reach each target error, interpolated log-log between consecutive settings) and
OUT/error_vs_time_SCENE.png (error against seconds, a line per method, +- one std). With --hdr-flip
the table has each group's HDR-FLIP against the full render (mean ± std) as a last column, read
from the runs' EXRs beside RESULTS.csv. Runs in the venv of scripts/setup.sh (mrcs.analysis does the work).
"""
import argparse
import os

from mrcs import analysis


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("results", metavar="RESULTS.csv")
    p.add_argument("--out", required=True, metavar="FOLDER")
    p.add_argument("--targets", default="0.02,0.01", metavar="E[,E...]",
                   help="relative RMSEs whose cost to reach the summary gives (default 0.02,0.01)")
    p.add_argument("--hdr-flip", action="store_true", help="add the runs' HDR-FLIP (from their EXRs) as a column")
    args = p.parse_args()
    targets = [float(t) for t in args.targets.split(",")]
    rows = analysis.read_results(args.results)[1]
    flips = analysis.run_flips(rows, os.path.dirname(os.path.abspath(args.results))) if args.hdr_flip else None
    lines, curves = analysis.estimators_summary(rows, targets, flips)
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "summary.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    for scene in sorted({s for s, _ in curves}):
        fig = analysis.plot_error_vs_time(curves, scene, targets)
        fig.savefig(os.path.join(args.out, "error_vs_time_%s.png" % scene), dpi=110)
        analysis.pyplot().close(fig)


if __name__ == "__main__":
    main()
