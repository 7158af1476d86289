#!/usr/bin/env python3
"""LightSlice against MRCS, random and Lightcuts, from the results of studies/lightslice.json.

    .venv/bin/python scripts/lightslice_summary.py out/studies/lightslice/results.csv \
        --timings out/studies/lightslice_time/results.csv --out docs/studies/lightslice \
        --images out/studies/lightslice --hdr-flip

For every scene and method (LightSlice and MRCS with point and block rows, random, Lightcuts),
groups the runs by their cost setting and takes the mean and std over their seeds of the relative
RMSE against the full render, the median render seconds and the mean shadow rays; then compares
each LightSlice setting with MRCS of the same rows (and block slices with point slices) at equal
shadow rays and at equal seconds (mrcs.analysis.lightslice_summary). The seconds are those of
--timings, the results of studies/lightslice_time.json (one seed of each setting, run on a quiet
machine), where given; else each run's own. Writes OUT/summary.md,
OUT/error_vs_rays_SCENE.png, OUT/error_vs_time_SCENE.png and, with --images FOLDER (the study's
output, where the runs' PNGs and EXRs are), OUT/office_side_by_side.png. --hdr-flip adds each
group's HDR-FLIP against the full render (from the runs' EXRs in --images) to the table and keeps
every run's in OUT/flips.csv; --flips FILE takes the runs it lists from there (with --hdr-flip,
it computes only the others: a run rendered again needs its line removed).
"""
import csv
import argparse
import os

from mrcs import analysis

# The office's done-when (issue 16): LightSlice beside MRCS 300/900 at about the same shadow rays,
# mrcs seed 1 and each one's worst of the seeds, with where their error lies.
OFFICE_PANELS = [[("office-mrcs-point-c900", "MRCS point rows, r 300, c 900"),
                  ("office-lightslice-point-c450", "LightSlice point rows, c 450 / c_s 900")],
                 [("office-mrcs-block-c900", "MRCS block rows, r 300 × K 4, c 900"),
                  ("office-lightslice-block-c450", "LightSlice block rows, c 450 / c_s 900")]]


def office_figure(rows, folder):
    """The office's images: per row estimator, MRCS and LightSlice at seed 1 and at their worst seed."""
    error = {r["id"]: float(r["relative_rmse"]) for r in rows if r["relative_rmse"]}
    lines = []
    for pair in OFFICE_PANELS:
        line = []
        for which in ("s1", "worst"):
            for setting_id, title in pair:
                seeds = [i for i in error if analysis.setting_id(i) == setting_id and i != setting_id]
                run = setting_id + "-s1" if which == "s1" else max(seeds, key=error.get)
                line.append((run, "%s\n%s: %.2f%%" % (title, "seed 1" if which == "s1" else
                                                         "worst of %d seeds (%s)" % (len(seeds), run.rsplit("-", 1)[1]),
                                                         100 * error[run])))
        lines.append(line)
    return analysis.side_by_side(lines, folder, reference="office-full")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("results", metavar="RESULTS.csv")
    p.add_argument("--out", required=True, metavar="FOLDER")
    p.add_argument("--timings", metavar="RESULTS.csv", help="the seconds of each setting, from studies/lightslice_time.json")
    p.add_argument("--hdr-flip", action="store_true", help="HDR-FLIP of every run against its reference, from --images")
    p.add_argument("--flips", metavar="FLIPS.csv", help="the runs' HDR-FLIP as an earlier --hdr-flip kept them")
    p.add_argument("--images", metavar="FOLDER", help="the study's output folder, for the office's images side by side")
    args = p.parse_args()
    rows = analysis.read_results(args.results)[1]
    timings = analysis.read_results(args.timings)[1] if args.timings else None
    if args.hdr_flip and not args.images:
        p.error("--hdr-flip reads the runs' EXRs: give --images")
    os.makedirs(args.out, exist_ok=True)
    flips = {r["id"]: float(r["hdr_flip"]) for r in analysis.read_results(args.flips)[1]} if args.flips else None
    if args.hdr_flip:
        flips = analysis.run_flips(rows, args.images, flips)
        with open(os.path.join(args.out, "flips.csv"), "w", newline="") as f:
            csv.writer(f).writerows([("id", "hdr_flip")] + [(k, repr(v)) for k, v in flips.items()])
    lines, curves = analysis.lightslice_summary(rows, timings, flips=flips)
    with open(os.path.join(args.out, "summary.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    plt = analysis.pyplot()
    for scene in sorted({s for s, _ in curves}):
        for rays, name in ((True, "error_vs_rays_%s.png"), (False, "error_vs_time_%s.png")):
            fig = analysis.plot_error_vs_time(curves, scene, (0.05, 0.02), rays=rays)
            fig.savefig(os.path.join(args.out, name % scene), dpi=110)
            plt.close(fig)
    if args.images:
        fig = office_figure(rows, args.images)
        fig.savefig(os.path.join(args.out, "office_side_by_side.png"), dpi=130)
        plt.close(fig)


if __name__ == "__main__":
    main()
