#!/usr/bin/env python3
"""LightSlice against MRCS, random and Lightcuts, from the results of studies/lightslice.json.

    .venv/bin/python scripts/lightslice_summary.py out/studies/lightslice/results.csv \
        > docs/studies/lightslice/summary.md

Groups the runs by their id without the mrcs seed (a run without one is its own group) and gives
the mean and std over the seeds of the relative RMSE against the full render, the mean shadow rays
and the median render seconds, as a Markdown table (mrcs.analysis.lightslice_summary).
"""
import sys

from mrcs import analysis


def main():
    print("\n".join(analysis.lightslice_summary(analysis.read_results(sys.argv[1])[1])))


if __name__ == "__main__":
    main()
