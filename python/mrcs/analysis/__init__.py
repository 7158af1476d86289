"""The analysis of studies (docs/DESIGN.md section 16): what scripts/plot_study.py, scripts/table1.py,
scripts/estimators_summary.py and scripts/lightslice_summary.py make, as functions over an
`mrcs batch` results.csv, and the table of scripts/mpi_table.py's measurements. The equal-time
analysis (scripts/equal_time.py) is mrcs.analysis.equal_time, over this module's EXRs and metrics."""
import csv
import math
import os
import re
import statistics
import tempfile
from collections import defaultdict

import numpy as np


def read_exr(path):
    """An EXR's layers through OpenEXR's Python package: {"RGB": H x W x 3, "emission": ..., ...}
    as float32 arrays (one-channel layers H x W)."""
    import OpenEXR

    with OpenEXR.File(os.fspath(path), separate_channels=False) as f:
        return {name: np.asarray(channel.pixels, dtype=np.float32) for name, channel in f.channels().items()}


def hdr_flip(test, reference):
    """The mean HDR-FLIP error (flip-evaluator) of test against reference, H x W x 3 linear arrays."""
    import flip_evaluator

    clean = [np.ascontiguousarray(np.maximum(x, 0.0), dtype=np.float32) for x in (reference, test)]
    return float(flip_evaluator.evaluate(clean[0], clean[1], "HDR", applyMagma=False)[1])


def errors(test_exr, reference_exr):
    """mrcs.compare()'s keys for two EXRs (the reference's emission layer leaves out the pixels
    that see an emitter), and HDR-FLIP over the whole images beside them."""
    return layer_errors(read_exr(test_exr), read_exr(reference_exr))


def layer_errors(test, reference, flip=True):
    """errors() of two EXRs' read_exr() layers; HDR-FLIP only with flip."""
    from .. import compare

    result = compare(test["RGB"], reference["RGB"], reference.get("emission"))
    if flip:
        result["hdr_flip"] = hdr_flip(test["RGB"], reference["RGB"])
    return result


def read_results(path):
    """The columns and rows (dicts) of a results.csv."""
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        return reader.fieldnames or [], list(reader)


def as_number(text):
    try:
        return float(text)
    except ValueError:
        return None


def cell(row, key):
    return (row[key] or "").strip()  # a short row gives None


def matches(text, values):
    """Whether a cell is one of values; numbers compare by value, so 100 matches 100.0."""
    number = as_number(text)
    return any(text == v or (number is not None and number == as_number(v)) for v in values)


def sort_key(values):
    """Orders group values numerically where they are numbers, text after."""
    return [(0, as_number(v), "") if as_number(v) is not None else (1, 0.0, v) for v in values]


def atomic_write(path, write, mode):
    """Calls write(file) on a temporary file next to path, then renames it to path."""
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=".tmp-", suffix=os.path.basename(path))
    try:
        with os.fdopen(fd, mode, newline=None if "b" in mode else "") as f:
            write(f)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def filter_rows(rows, filters):
    """The rows whose cell under each key is one of its values (filters: key -> values)."""
    return [r for r in rows if all(matches(cell(r, k), v) for k, v in filters.items())]


def with_cells(rows, keys):
    """The rows with a non-empty cell under every key."""
    return [r for r in rows if all(cell(r, k) for k in keys)]


def study_points(rows, x, y, groups=()):
    """{group values: {x: [y, ...] in file order}}; a ValueError names a non-numeric x or y cell."""
    points = {}
    for r in rows:
        xv, yv = as_number(cell(r, x)), as_number(cell(r, y))
        for key, value in ((x, xv), (y, yv)):
            if value is None:
                raise ValueError("column %r is not numeric: %r in the row with id %r" % (key, cell(r, key), r.get("id")))
        points.setdefault(tuple(cell(r, k) for k in groups), {}).setdefault(xv, []).append(yv)
    return points


def pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_study(points, x, y, groups=(), logx=False, logy=False, title=None):
    """One line per group of study_points(): the mean of each x's values with +- one sample standard
    deviation (ddof=1; none for a single value). Returns the figure and the plotted points as rows
    [group values..., x, mean, std ("" for one value), n]."""
    fig, ax = pyplot().subplots(figsize=(7, 4.5))
    table = []
    for group in sorted(points, key=sort_key):
        xs = sorted(points[group])
        ys = [np.array(points[group][v]) for v in xs]
        means = [float(v.mean()) for v in ys]
        stds = [float(v.std(ddof=1)) if len(v) > 1 else np.nan for v in ys]
        counts = sorted({len(v) for v in ys})
        label = ", ".join(v or "(empty)" for v in group) or y
        if len(counts) > 1:
            label += " (n = %d-%d)" % (counts[0], counts[-1])
        elif counts[0] > 1:
            label += " (n = %d)" % counts[0]
        ax.errorbar(xs, means, yerr=None if counts == [1] else stds, marker="o", markersize=4, capsize=3, label=label)
        table += [list(group) + [xv, m, "" if np.isnan(s) else s, len(v)] for xv, m, s, v in zip(xs, means, stds, ys)]
    if logx:
        ax.set_xscale("log")
    if logy:
        ax.set_yscale("log")
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    if title:
        ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    if groups or any(len(v) > 1 for g in points.values() for v in g.values()):
        ax.legend(title=", ".join(groups) or None, fontsize="small")
    fig.tight_layout()
    return fig, table


# The report's Table 1: (total VPLs, sampled VPLs or None for "render all", phase 1, simplified, ms).
TABLE1_REPORT = [
    (331, None, None, False, 0.29), (331, 50, 15, False, 0.24), (331, 50, 45, False, 0.22),
    (331, 50, 45, True, 0.21), (331, 150, 35, False, 0.32), (331, 150, 135, False, 0.28),
    (331, 150, 135, True, 0.28), (1327, None, None, False, 1.17), (1327, 50, 15, False, 5.84),
    (1327, 50, 45, False, 4.82), (1327, 50, 45, True, 2.67), (1327, 150, 35, False, 5.32),
    (1327, 150, 135, False, 3.68), (1327, 150, 135, True, 2.17), (1327, 600, 140, False, 3.93),
    (1327, 600, 540, False, 1.46), (1327, 600, 540, True, 1.50),
]
TABLE1_PAPER = [(1327, c, p) for c, p in [(50, 15), (50, 45), (150, 35), (150, 135), (600, 140), (600, 540)]]


def table1(rows):
    """The report's Table 1 beside ours as Markdown lines, from the rows of studies/table1.json's
    results (scripts/table1.py says what each column is)."""
    runs = {r["id"]: r for r in rows}

    def line(run_id, total, columns, phase1, method, report_ms):
        seeds = [r for i, r in runs.items() if i == run_id or re.fullmatch(re.escape(run_id) + r"-s\d+", i)]
        seconds = statistics.median(float(r["time_render"]) for r in seeds)
        full_seconds = statistics.median(float(r["time_render"]) for i, r in runs.items()
                                         if re.fullmatch(r"%d-full-s\d+" % total, i))
        cells = [str(total), seeds[0]["vpls"], "all" if columns is None else str(columns),
                 "" if phase1 is None else str(phase1), method, report_ms, "%.3f" % seconds]
        if columns is None:
            cells += ["1", ""]
        else:
            errors = [100 * float(r["relative_rmse"]) for r in seeds]
            spread = " ± %.2f" % statistics.stdev(errors) if len(errors) > 1 else ""
            cells += ["%.1f" % (full_seconds / seconds), "%.2f%%%s (%d seeds)" % (statistics.mean(errors), spread, len(errors))]
        return "| " + " | ".join(cells) + " |"

    lines = ["| total VPLs (report) | our VPLs | columns | phase 1 | phase-1 method | report (ms) "
             "| our seconds | speed-up | relative RMSE |",
             "| ---: | ---: | ---: | ---: | --- | ---: | ---: | ---: | ---: |"]
    for total, columns, phase1, simplified, ms in TABLE1_REPORT:
        if columns is None:
            lines.append(line("%d-full" % total, total, None, None, "render all", "%.2f" % ms))
        else:
            suffix = "-simplified" if simplified else ""
            lines.append(line("%d-c%d-p%d%s" % (total, columns, phase1, suffix), total, columns, phase1,
                              "uniform (simplified)" if simplified else "farthest", "%.2f" % ms))
    for total, columns, phase1 in TABLE1_PAPER:
        lines.append(line("%d-c%d-p%d-paper" % (total, columns, phase1), total, columns, phase1, "sampling (paper)", ""))
    return lines


# The methods at equal cost (studies/estimators.json, studies/lightcuts.json).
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


def run_flips(rows, folder):
    """{id: HDR-FLIP against its reference run} of the study's runs that have a reference, from their
    EXRs in folder (the study's output)."""
    images = {}

    def image(run_id):
        if run_id not in images:
            images[run_id] = read_exr(os.path.join(folder, run_id + ".exr"))["RGB"]
        return images[run_id]

    return {r["id"]: hdr_flip(image(r["id"]), image(r["reference"])) for r in rows if r.get("reference")}


def estimators_summary(rows, targets=(0.02, 0.01), flips=None):
    """The Markdown lines of scripts/estimators_summary.py's summary.md, and the curves
    {(scene, method): [(setting order, median seconds, mean shadow rays, mean error, std), ...]}.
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
        curves[(scene, method)].append((order, seconds, rays, statistics.mean(errors), std))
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


def lightslice_parameters(row):
    """A run's own settings as short text, for the LightSlice summary."""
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


def lightslice_summary(rows):
    """The Markdown lines of docs/studies/lightslice/summary.md: the runs grouped by their id without
    the MRCS seed (a run without one is its own group), in study order, with the mean and std over
    the seeds of the relative RMSE against the full render, the mean shadow rays and the median
    render seconds."""
    groups = {}
    for row in rows:
        if row["method"] == "full":
            continue
        key = row["id"].rsplit("-s", 1)[0] if row["mrcs-seed"] else row["id"]
        groups.setdefault(key, []).append(row)
    lines = ["| scene | method | rows | parameters | runs | relative RMSE (mean ± std) | shadow rays (mean) | "
             "render seconds (median) |",
             "| --- | --- | --- | --- | ---: | ---: | ---: | ---: |"]
    for key, runs in groups.items():
        first = runs[0]
        errors = [100.0 * float(r["relative_rmse"]) for r in runs]
        spread = statistics.stdev(errors) if len(errors) > 1 else 0.0
        lines.append("| %s | %s | %s | %s | %d | %.2f%% ± %.2f | %.3g | %.1f |" % (
            key.split("-")[0], first["method"], rows_label(first), lightslice_parameters(first), len(runs),
            statistics.mean(errors), spread, statistics.mean(float(r["shadow_rays"]) for r in runs),
            statistics.median(float(r["time_render"]) for r in runs)))
    return lines


def mpi_table(render_rows, batch_rows):
    """docs/cluster/mpi_table.md from the renders and batches scripts/mpi_table.py measured (its .json)."""
    lines = ["| render | 1 rank × 2 threads | 2 ranks × 1 thread | of which communicating | sent | bytes per pixel | EXR identical |",
             "| --- | ---: | ---: | ---: | ---: | ---: | :---: |"]
    for r in render_rows:
        one, two = r["1x2"], r["2x1"]
        lines.append(f"| {r['case']} | {one['total']:.2f} s | {two['total']:.2f} s | {two['communication_seconds']:.3f} s | "
                     f"{two['bytes_sent'] / 1e6:.2f} MB | {r['bytes_per_pixel']:.1f} | {'yes' if r['identical'] else 'NO'} |")
    lines += ["", "| study (wall seconds) | one process × 2 threads | `--distribute render`, 2 ranks × 1 | `--distribute runs`, 2 ranks × 1 |",
              "| --- | ---: | ---: | ---: |"]
    for b in batch_rows:
        lines.append(f"| {b['study']} | {b['one process']:.1f} | {b['render']:.1f} | {b['runs']:.1f} |")
    return "\n".join(lines) + "\n"


def plot_error_vs_time(curves, scene, targets=(0.02, 0.01)):
    """Error against render seconds in one scene of estimators_summary(), a line per method."""
    plt = pyplot()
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
    return fig
