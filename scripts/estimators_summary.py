#!/usr/bin/python3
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
OUT/error_vs_time_SCENE.png (error against seconds, a line per method, +- one std).
"""
import argparse
import csv
import math
import os
import statistics
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

def method_label(row):
    if row["method"] == "lightcuts":
        return "Lightcuts (max cut %s)" % row["max-cut"]
    if row["method"] == "random":
        return "random (flux-proportional, no rows)"
    if row["row-estimator"] == "block":
        return "block rows, r=%s x K=%s" % (row["rows"], row["block-samples"])
    return "point rows, r=%s" % row["rows"]


def setting(row):
    """What sets a run's cost, as (sort key, text): more columns cost more, a smaller epsilon too."""
    if row["method"] == "lightcuts":
        epsilon = float(row["lightcuts-error"])
        return -epsilon, "ε %g" % epsilon
    return int(row["columns"]), row["columns"]


def cost_to(points, target, form):
    """The cost at which the mean error first falls to target, interpolated log-log between
    consecutive (cost, error) points in the order of their settings, as text: "<= cost" where the
    cheapest setting is already below it, "" where it never falls to it."""
    if points and points[0][1] <= target:
        return "≤ " + form % points[0][0]
    for (t0, e0), (t1, e1) in zip(points, points[1:]):
        if e0 > target >= e1:
            f = math.log(e0 / target) / math.log(e0 / e1)
            return form % math.exp(math.log(t0) + f * math.log(t1 / t0))
    return ""


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("results", metavar="RESULTS.csv")
    p.add_argument("--out", required=True, metavar="FOLDER")
    p.add_argument("--targets", default="0.02,0.01", metavar="E[,E...]",
                   help="relative RMSEs whose cost to reach the summary gives (default 0.02,0.01)")
    args = p.parse_args()
    targets = [float(t) for t in args.targets.split(",")]
    groups = defaultdict(list)
    for row in csv.DictReader(open(args.results)):
        if row["relative_rmse"]:
            groups[(row["id"].split("-")[0], method_label(row), setting(row))].append(row)
    os.makedirs(args.out, exist_ok=True)
    lines = ["| scene | method | columns | runs | relative RMSE (mean ± std) | render seconds (median) | shadow rays |",
             "| --- | --- | ---: | ---: | ---: | ---: | ---: |"]
    curves = defaultdict(list)
    for (scene, method, (order, text)), rows in sorted(groups.items()):
        errors = [float(r["relative_rmse"]) for r in rows]
        seconds = statistics.median(float(r["time_render"]) for r in rows)
        rays = statistics.mean(float(r["shadow_rays"]) for r in rows)
        std = statistics.stdev(errors) if len(errors) > 1 else 0.0
        curves[(scene, method)].append((order, seconds, rays, statistics.mean(errors), std))
        lines.append("| %s | %s | %s | %d | %.2f%% ± %.2f | %.3f | %.3g |" % (
            scene, method, text, len(rows), 100 * statistics.mean(errors), 100 * std, seconds, rays))
    percent = ["%g%%" % (100 * t) for t in targets]
    lines += ["", "| scene | method | " + " | ".join("seconds to " + t for t in percent) + " | " +
              " | ".join("shadow rays to " + t for t in percent) + " |",
              "| --- | --- | " + " | ".join(["---:"] * 2 * len(targets)) + " |"]
    for (scene, method), points in sorted(curves.items()):
        points.sort()
        best = "not reached (best %.2f%%)" % (100 * min(p[3] for p in points))
        cells = []
        for index, form in ((1, "%.2f"), (2, "%.3g")):
            for target in targets:
                cells.append(cost_to([(p[index], p[3]) for p in points], target, form) or best)
        lines.append("| %s | %s | %s |" % (scene, method, " | ".join(cells)))
    with open(os.path.join(args.out, "summary.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    for scene in sorted({s for s, _ in curves}):
        fig, ax = plt.subplots(figsize=(7, 4.5))
        for (s, method), points in sorted(curves.items()):
            if s != scene:
                continue
            points.sort()
            ax.errorbar([p[1] for p in points], [100 * p[3] for p in points],
                        yerr=[100 * p[4] for p in points], marker="o", capsize=3, label=method)
        for target in targets:
            ax.axhline(100 * target, color="grey", lw=0.5, ls="--")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("render seconds (rows + clustering + columns; Lightcuts: trees + cuts)")
        ax.set_ylabel("relative RMSE against the full render (%)")
        ax.set_title("%s: error against time, mean ± std over seeds" % scene)
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(os.path.join(args.out, "error_vs_time_%s.png" % scene), dpi=110)
        plt.close(fig)


if __name__ == "__main__":
    main()
