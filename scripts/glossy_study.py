#!/usr/bin/env python3
"""The roughness study (issue 26): the VPL methods on the glossy Cornell box as its surfaces sharpen.

    scripts/glossy_study.py batch     run studies/glossy.json (mrcs batch; resumes where it stopped)
    scripts/glossy_study.py analyse   the compares, docs/glossy/summary.csv, summary.md and the figures
    scripts/glossy_study.py report    the study's page (mrcs report) in docs/glossy/report/
    scripts/glossy_study.py all       all three

Options: --mrcs PATH (default build/mrcs), --force (passed to mrcs batch: render everything again),
--root FOLDER reads studies/ and writes docs/ under FOLDER instead of the repository. Runs in the venv
of scripts/setup.sh: mrcs.analysis.glossy does the work, and its docstring says what is measured and
written. The page holds the images of 6 runs per roughness (each method's lowest error first) beside
each roughness's reference, with the two figures; its errors are the batch's (the full renders against
one half of the reference, not the merged one the analysis uses).
"""
import argparse
import os

from mrcs.analysis import ReportError, glossy, report
from mrcs.analysis.equal_time import mrcs_batch

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("command", choices=["batch", "analyse", "report", "all"])
    p.add_argument("--mrcs", default=os.path.join(ROOT, "build", "mrcs"))
    p.add_argument("--force", action="store_true", help="mrcs batch --force: render everything again")
    p.add_argument("--root", default=ROOT, help="the folder holding studies/ and docs/ (default: the repository)")
    args = p.parse_args()
    layout = glossy.Layout(args.root)
    if args.command in ("batch", "all"):
        mrcs_batch(layout.study, args.mrcs, args.force)
    if args.command in ("analyse", "all"):
        try:
            if glossy.analyse(layout):
                print("wrote %s (summary.csv, summary.md, the figures)" % layout.docs)
        except ReportError as e:
            p.exit(1, "glossy_study.py: error: %s\n" % e)
    if args.command in ("report", "all"):
        print(report(layout.study, os.path.join(layout.docs, "report"), max_runs=6,
                     plots=[f for f in layout.figures if os.path.exists(f)]))


if __name__ == "__main__":
    main()
