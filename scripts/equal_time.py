#!/usr/bin/env python3
"""Equal time: how close to the converged image each method gets in a given time (issue 10).

    scripts/equal_time.py batch [SCENE ...]     run studies/equal_time_SCENE.json (mrcs batch), timed
    scripts/equal_time.py analyse [SCENE ...]   the extra compares, the plots, the tables, the doc
    scripts/equal_time.py all [SCENE ...]       both (what scripts/equal_time.sh runs)

SCENE is one of cornell_box holed_wall office atrium sunroom (default: all of them). Options:
--mrcs PATH (default build/mrcs), --force (passed to mrcs batch: render everything again),
--hdr-flip (every run's HDR-FLIP beside its relative RMSE: a column of the points CSVs and tables).
--root FOLDER reads studies/ and writes docs/ and out/equal_time/stages.json under FOLDER instead of
the repository. Runs in the venv of scripts/setup.sh: mrcs.analysis.equal_time does the work, and its
docstring says what is measured and written.
"""
import argparse
import os

from mrcs.analysis import equal_time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("command", choices=["batch", "analyse", "all"])
    p.add_argument("scenes", nargs="*", metavar="SCENE")
    p.add_argument("--mrcs", default=os.path.join(ROOT, "build", "mrcs"))
    p.add_argument("--force", action="store_true", help="mrcs batch --force: render everything again")
    p.add_argument("--hdr-flip", action="store_true", help="measure every run's HDR-FLIP too, as an extra column")
    p.add_argument("--root", default=ROOT, help="the folder holding studies/, docs/ and out/ (default: the repository)")
    args = p.parse_args()
    scenes = args.scenes or list(equal_time.SCENES)
    for s in scenes:
        if s not in equal_time.SCENES:
            p.error("unknown scene %s (one of %s)" % (s, " ".join(equal_time.SCENES)))
    layout = equal_time.Layout(args.root)
    if args.command in ("batch", "all"):
        for s in scenes:
            equal_time.run_batch(layout, s, args.mrcs, args.force)
    if args.command in ("analyse", "all"):
        equal_time.analyse(layout, scenes, args.hdr_flip)
        print("wrote %s (plots, crops, CSV, summary.md)%s" %
              (layout.docs, ", and %s" % layout.doc if os.path.exists(layout.doc) else ""))


if __name__ == "__main__":
    main()
