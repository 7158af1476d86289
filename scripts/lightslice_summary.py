#!/usr/bin/python3
"""LightSlice against MRCS, random and Lightcuts, from the results of studies/lightslice.json.

    scripts/lightslice_summary.py out/studies/lightslice/results.csv > docs/studies/lightslice/summary.md

Groups the runs by their id without the mrcs seed (a run without one is its own group) and gives
the mean and std over the seeds of the relative RMSE against the full render, the mean shadow rays
and the median render seconds, as a Markdown table.
"""
import csv
import statistics
import sys
from collections import OrderedDict


def parameters(row):
    method = row["method"]
    if method == "lightslice":
        return "S %s, k %s, c %s, c_s %s" % (row["slices"], row["slice-neighbours"], row["columns"], row["slice-columns"])
    if method == "mrcs":
        return "r %s, c %s" % (row["rows"], row["columns"])
    if method == "random":
        return "c %s" % row["columns"]
    return "ε %s" % row["lightcuts-error"]


def rows_label(row):
    if row["method"] not in ("lightslice", "mrcs"):
        return "-"
    return "block (K=%s)" % row["block-samples"] if row["row-estimator"] == "block" else "point"


def main():
    groups = OrderedDict()
    for row in csv.DictReader(open(sys.argv[1])):
        if row["method"] == "full":
            continue
        key = row["id"].rsplit("-s", 1)[0] if row["mrcs-seed"] else row["id"]
        groups.setdefault(key, []).append(row)
    print("| scene | method | rows | parameters | runs | relative RMSE (mean ± std) | shadow rays (mean) | render seconds (median) |")
    print("| --- | --- | --- | --- | ---: | ---: | ---: | ---: |")
    for key, runs in groups.items():
        first = runs[0]
        errors = [100.0 * float(r["relative_rmse"]) for r in runs]
        spread = statistics.stdev(errors) if len(errors) > 1 else 0.0
        print("| %s | %s | %s | %s | %d | %.2f%% ± %.2f | %.3g | %.1f |" % (
            key.split("-")[0], first["method"], rows_label(first), parameters(first), len(runs),
            statistics.mean(errors), spread, statistics.mean(float(r["shadow_rays"]) for r in runs),
            statistics.median(float(r["time_render"]) for r in runs)))


if __name__ == "__main__":
    main()
