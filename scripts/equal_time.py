#!/usr/bin/env python3
"""Equal time: how close to the converged image each method gets in a given time (issues 10 and 17).

    scripts/equal_time.py batch [SCENE ...]     run studies/STUDY_SCENE.json (mrcs batch), timed
    scripts/equal_time.py analyse [SCENE ...]   the extra compares, the plots, the tables, the doc
                                                (a scene whose outputs are not here keeps its row of
                                                the committed summary.json: run a study scene by scene)
    scripts/equal_time.py report [SCENE ...]    each scene's page (mrcs report) in docs/STUDY/report/SCENE/
    scripts/equal_time.py all [SCENE ...]       all three (what scripts/equal_time.sh runs)

--study large (the default): studies/equal_time_large_SCENE.json, every method over the whole image
at 512 to 640 pixels wide against a sparse reference, and `scaling` (the Cornell box at 256 and 1024
pixels square, beside its study's 512), into docs/equal_time_large/. --study thumbnails: the first
study, studies/equal_time_SCENE.json, on thumbnails against whole references, into docs/equal_time/.
--study glossy: studies/equal_time_glossy_SCENE.json as the large study, on the glossy scenes with their
glTF materials, into docs/equal_time_glossy/. SCENE is one of cornell_box holed_wall office atrium
sunroom (and scaling) for the large study, glossy_cornell_box spheres glossy_office for the glossy one
(default: every scene the study has a file for).
Options: --mrcs PATH (default build/mrcs), --force (passed to mrcs batch: render everything again),
--hdr-flip (every run's HDR-FLIP beside its relative RMSE, against whole references only: a column of
the points CSVs and tables). --root FOLDER reads studies/ and writes docs/ and
out/STUDY/stages.json under FOLDER instead of the repository. Runs in the venv of scripts/setup.sh:
mrcs.analysis.equal_time does the work, and its docstring says what is measured and written. A VPL
run's report without cache_keys (made by an older build) is an error naming it: render it again.
The pages (mrcs.analysis.report, what `mrcs report` runs) hold the images of each method's run at
about equal time (the crops' runs), the path tracer's slowest run and the progressive run of the
lowest error beside the scene's reference run, with the scene's plots (analyse writes the choice in
summary.json); their errors are the batch's, against the study's `ref` (one half of the merged
reference the analysis uses).
"""
import argparse
import os

from mrcs.analysis import ReportError, equal_time, read_json, report

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("command", choices=["batch", "analyse", "report", "all"])
    p.add_argument("scenes", nargs="*", metavar="SCENE")
    p.add_argument("--study", choices=list(equal_time.STUDIES), default="large",
                   help="large: whole images at 512+ pixels wide against sparse references (default); "
                        "glossy: the same on the glossy scenes (glTF materials); thumbnails: the first study")
    p.add_argument("--mrcs", default=os.path.join(ROOT, "build", "mrcs"))
    p.add_argument("--force", action="store_true", help="mrcs batch --force: render everything again")
    p.add_argument("--hdr-flip", action="store_true", help="measure every run's HDR-FLIP too, as an extra column")
    p.add_argument("--root", default=ROOT, help="the folder holding studies/, docs/ and out/ (default: the repository)")
    args = p.parse_args()
    layout = equal_time.Layout(args.root, args.study)
    # The scenes this study has a file for.
    known = [s for s in list(equal_time.SCENES) + [equal_time.SCALING] if os.path.exists(layout.study(s))]
    scenes = args.scenes or known
    for s in scenes:
        if s not in known:
            p.error("unknown scene %s (one of %s)" % (s, " ".join(known)))
    if args.command in ("batch", "all"):
        for s in scenes:
            equal_time.run_batch(layout, s, args.mrcs, args.force)
    if args.command in ("analyse", "all"):
        try:
            equal_time.analyse(layout, scenes, args.hdr_flip)
        except ReportError as e:
            p.exit(1, "equal_time.py: error: %s\n" % e)
        print("wrote %s (plots, crops, CSV, summary.md)%s" %
              (layout.docs, ", and %s" % layout.doc if os.path.exists(layout.doc) else ""))
    if args.command in ("report", "all"):
        summary = os.path.join(layout.docs, "summary.json")
        pages = {r["scene"]: r["page"] for r in read_json(summary)["scenes"]} if os.path.exists(summary) else {}
        for s in scenes:
            if not os.path.exists(os.path.join(layout.output(s), "results.json")):
                continue
            if s not in pages:
                p.exit(1, "equal_time.py: error: %s has no analysis in %s: analyse it first\n" % (s, summary))
            plots = [os.path.join(layout.docs, "%s_%s.png" % (s, kind)) for kind in ("error_vs_time", "crops")]
            print(report(layout.study(s), os.path.join(layout.docs, "report", s),
                         plots=[f for f in plots if os.path.exists(f)], shown=(pages[s]["runs"], pages[s]["why"])))


if __name__ == "__main__":
    main()
