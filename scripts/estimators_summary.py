#!/usr/bin/env python3
"""Row estimators and the random baseline at equal cost, from the results of studies/estimators.json.

    scripts/estimators_summary.py out/studies/estimators/results.csv --out docs/studies/estimators

For every scene and method (point rows, block rows, random), groups the runs by --columns and
takes the mean and std over their MRCS seeds of the relative RMSE against the full render, the
median render seconds (rows + clustering + columns: the median is what a busy machine disturbs
least) and the mean shadow rays. Writes OUT/summary.md (the table, and the seconds and shadow rays
each method needs to reach 2% and 1%, interpolated log-log between consecutive column counts) and
OUT/error_vs_time_SCENE.png (error against seconds, a line per method, +- one std). Runs in the venv of scripts/setup.sh (mrcs.analysis does the work).
"""
import argparse
import os

from mrcs import analysis


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("results", metavar="RESULTS.csv")
    p.add_argument("--out", required=True, metavar="FOLDER")
    args = p.parse_args()
    lines, curves = analysis.estimators_summary(analysis.read_results(args.results)[1])
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "summary.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    for scene in sorted({s for s, _ in curves}):
        fig = analysis.plot_error_vs_time(curves, scene)
        fig.savefig(os.path.join(args.out, "error_vs_time_%s.png" % scene), dpi=110)
        analysis.pyplot().close(fig)


if __name__ == "__main__":
    main()
