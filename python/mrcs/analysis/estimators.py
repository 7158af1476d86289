"""The methods at equal cost (studies/estimators.json, studies/lightcuts.json, scripts/estimators_summary.py):
each method's error over its seeds at each cost setting, and the cost at which it reaches a target."""
from __future__ import annotations

import statistics
from collections import defaultdict
from collections.abc import Iterable, Mapping, Sequence

from .curves import cost_to
from .results import cell

Row = Mapping[str, str]
# A curve's point: (setting order, median seconds, mean shadow rays, mean error, std, runs, setting text).
Curves = dict[tuple[str, str], list[tuple]]


def method_label(row: Row) -> str:
    """A results row's method as the summaries name it, with its row estimator and cost settings."""
    if row["method"] == "lightslice":
        rows = "block rows, S=%s x K=%s" % (row["slices"], row["block-samples"]) if row["row-estimator"] == "block" \
            else "point rows, S=%s" % row["slices"]
        return "LightSlice " + rows
    if row["method"] == "lightcuts":
        return "Lightcuts (max cut %s)" % row["max-cut"]
    if row["method"] == "random":
        return "random (flux-proportional, no rows)"
    if row["row-estimator"] == "block":
        return "block rows, r=%s x K=%s" % (row["rows"], row["block-samples"])
    return "point rows, r=%s" % row["rows"]


def setting(row: Row) -> tuple[float, str]:
    """What sets a run's cost, as (sort key, text): more columns cost more, a smaller epsilon too."""
    if row["method"] == "lightcuts":
        epsilon = float(row["lightcuts-error"])
        return -epsilon, "ε %g" % epsilon
    if row["method"] == "lightslice":  # global clusters / per slice (default 2c)
        return int(row["columns"]), "%s / %s" % (row["columns"], cell(row, "slice-columns") or 2 * int(row["columns"]))
    return int(row["columns"]), row["columns"]


def estimators_summary(rows: Iterable[Row], targets: Sequence[float] = (0.02, 0.01),
                       flips: Mapping[str, float] | None = None) -> tuple[list[str], Curves]:
    """The Markdown lines of scripts/estimators_summary.py's summary.md, and the curves
    {(scene, method): [(setting order, median seconds, mean shadow rays, mean error, std, runs,
    setting text), ...]}.
    With flips (run_flips()) the first table has their mean ± std as a last column."""
    groups = defaultdict(list)
    for row in rows:
        if row["relative_rmse"]:
            groups[(row["id"].split("-")[0], method_label(row), setting(row))].append(row)
    lines = ["| scene | method | columns | runs | relative RMSE (mean ± std) | render seconds (median) | shadow rays |" +
             (" HDR-FLIP (mean ± std) |" if flips else ""),
             "| --- | --- | ---: | ---: | ---: | ---: | ---: |" + (" ---: |" if flips else "")]
    curves = defaultdict(list)
    for (scene, method, (order, text)), runs in sorted(groups.items()):
        errors = [float(r["relative_rmse"]) for r in runs]
        seconds = statistics.median(float(r["time_render"]) for r in runs)
        rays = statistics.mean(float(r["shadow_rays"]) for r in runs)
        std = statistics.stdev(errors) if len(errors) > 1 else 0.0
        curves[(scene, method)].append((order, seconds, rays, statistics.mean(errors), std, len(runs), text))
        line = "| %s | %s | %s | %d | %.2f%% ± %.2f | %.3f | %.3g |" % (
            scene, method, text, len(runs), 100 * statistics.mean(errors), 100 * std, seconds, rays)
        if flips:
            flip = [flips[r["id"]] for r in runs]
            line += " %.4f ± %.4f |" % (statistics.mean(flip), statistics.stdev(flip) if len(flip) > 1 else 0.0)
        lines.append(line)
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
    return lines, curves
