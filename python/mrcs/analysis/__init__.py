"""The analysis of studies (docs/DESIGN.md section 16): what scripts/plot_study.py, scripts/table1.py,
scripts/estimators_summary.py and scripts/lightslice_summary.py make, as functions over an
`mrcs batch` results.csv, the table of scripts/mpi_table.py's measurements, scripts/bench_tables.py's
of `mrcs bench`'s and scripts/demo.sh's summary line. The equal-time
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
    """errors() of two EXRs' read_exr() layers; HDR-FLIP only with flip. Against a sparse reference
    (a `sampled` layer) over its sampled pixels, with their standard errors (mrcs.compare)."""
    from .. import compare

    result = compare(test["RGB"], reference["RGB"], reference.get("emission"), sampled=reference.get("sampled"))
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


def setting(row):
    """What sets a run's cost, as (sort key, text): more columns cost more, a smaller epsilon too."""
    if row["method"] == "lightcuts":
        epsilon = float(row["lightcuts-error"])
        return -epsilon, "ε %g" % epsilon
    if row["method"] == "lightslice":  # global clusters / per slice (default 2c)
        return int(row["columns"]), "%s / %s" % (row["columns"], cell(row, "slice-columns") or 2 * int(row["columns"]))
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


def run_flips(rows, folder, known=None):
    """{id: HDR-FLIP against its reference run} of the study's runs that have a reference, from their
    EXRs in folder (the study's output); those in `known` ({id: FLIP}) are taken from there."""
    known = known or {}
    images = {}

    def image(run_id):
        if run_id not in images:
            images[run_id] = read_exr(os.path.join(folder, run_id + ".exr"))["RGB"]
        return images[run_id]

    return {r["id"]: known[r["id"]] if r["id"] in known else hdr_flip(image(r["id"]), image(r["reference"]))
            for r in rows if r.get("reference")}


def estimators_summary(rows, targets=(0.02, 0.01), flips=None):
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


def error_at(points, cost):
    """The (mean, std) error at `cost`, interpolated log-log between the two (cost, mean, std) points
    around it; None outside their range."""
    points = sorted(points)
    for (c0, e0, s0), (c1, e1, s1) in zip(points, points[1:]):
        if c0 <= cost <= c1:
            f = math.log(cost / c0) / math.log(c1 / c0) if c1 > c0 else 0.0
            return tuple(math.exp(math.log(a) + f * math.log(b / a)) if a > 0 and b > 0 else a + f * (b - a)
                         for a, b in ((e0, e1), (s0, s1)))
    return None


def at_equal_cost(curves, scene, measured, interpolated, index):
    """Each point of curve `measured` beside curve `interpolated`'s error at the same cost
    (curves of estimators_summary(); index 1 = seconds, 2 = shadow rays): rows
    (setting order, cost, mean, std, other's (mean, std) or None)."""
    other = [(p[index], p[3], p[4]) for p in curves.get((scene, interpolated), [])]
    return [(p[0], p[index], p[3], p[4], error_at(other, p[index])) for p in sorted(curves.get((scene, measured), []))]


# The curves compared at equal cost in the LightSlice study, each way round: (measured, interpolated
# at its cost), so that every measured point inside the other curve's range is compared.
_COMPARED = [("point rows, r=300", "LightSlice point rows, S=256"),
             ("block rows, r=300 x K=4", "LightSlice block rows, S=256 x K=4"),
             ("LightSlice point rows, S=256", "LightSlice block rows, S=256 x K=4")]
LIGHTSLICE_PAIRS = _COMPARED + [(b, a) for a, b in _COMPARED]


def setting_id(run_id):
    """A run's id without its mrcs seed: the id of its setting."""
    return re.sub(r"-s\d+$", "", run_id)


def lightslice_summary(rows, timing_rows=None, targets=(0.05, 0.02), flips=None):
    """docs/studies/lightslice/summary.md's lines from studies/lightslice.json's results: the
    methods' table and costs to the targets (estimators_summary), then each LightSlice setting
    beside MRCS with the same rows (and block slices beside point slices) at the same shadow rays
    and at the same seconds, the difference in standard errors of the two means. With timing_rows
    (one run of each setting on a quiet machine, studies/lightslice_time.json) every run's
    seconds are its setting's there. flips (run_flips()) add HDR-FLIP to the first table. Returns
    (lines, curves)."""
    if timing_rows is not None:
        seconds = {setting_id(r["id"]): r["time_render"] for r in timing_rows}
        rows = [dict(r, time_render=seconds[setting_id(r["id"])]) if r["relative_rmse"] else r for r in rows]
    lines, curves = estimators_summary(rows, targets, flips)
    if timing_rows is not None:
        lines[:0] = ["Render seconds: one run of each setting (mrcs seed 1) on a quiet machine "
                     "(studies/lightslice_time.json); errors and shadow rays: over every seed.", ""]
    points = {(scene, method, p[0]): p for (scene, method), ps in curves.items() for p in ps}
    for index, cost in ((2, "shadow rays"), (1, "render seconds (median)")):
        lines += ["", "At equal %s: each setting of the first method beside the second's mean error interpolated "
                  "(log-log) at its cost; Δ = the difference of the means in standard errors." % cost,
                  "", "| scene | method | setting | %s | relative RMSE (mean ± std) | against | its RMSE there | Δ (SE) |" % cost,
                  "| --- | --- | ---: | ---: | ---: | --- | ---: | ---: |"]
        for scene in sorted({s for s, _ in curves}):
            for measured, interpolated in LIGHTSLICE_PAIRS:
                seeds = min((p[5] for (s, m, _), p in points.items() if s == scene and m == interpolated), default=1)
                for order, c, mean, std, there in at_equal_cost(curves, scene, measured, interpolated, index):
                    if there is None:
                        continue
                    _, _, _, _, _, runs, text = points[(scene, measured, order)]
                    se = math.sqrt(std ** 2 / runs + there[1] ** 2 / seeds)
                    lines.append("| %s | %s | %s | %.3g | %.2f%% ± %.2f | %s | %.2f%% | %+.1f |" % (
                        scene, measured, text, c, 100 * mean, 100 * std, interpolated, 100 * there[0],
                        (mean - there[0]) / se if se > 0 else 0.0))
    return lines, curves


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


def plot_error_vs_time(curves, scene, targets=(0.02, 0.01), rays=False):
    """Error against render seconds (or shadow rays) in one scene of estimators_summary(), a line per method."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for (s, method), points in sorted(curves.items()):
        if s != scene:
            continue
        points.sort()
        ax.errorbar([p[2 if rays else 1] for p in points], [100 * p[3] for p in points],
                    yerr=[100 * p[4] for p in points], marker="o", capsize=3, label=method)
    for target in targets:
        ax.axhline(100 * target, color="grey", lw=0.5, ls="--")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("shadow rays" if rays else "render seconds (rows + clustering + columns; Lightcuts: trees + cuts)")
    ax.set_ylabel("relative RMSE against the full render (%)")
    ax.set_title("%s: error against %s, mean ± std over seeds" % (scene, "shadow rays" if rays else "time"))
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def side_by_side(rows, folder, reference=None, spread=0.5):
    """Runs' images side by side: rows = [[(run id, title), ...], ...], each run's PNG from `folder`
    (a study's output). With `reference` (a run id) every image has beneath it its difference from
    the reference's EXR, sum over RGB of (test - reference) / the reference's mean, in blue (too
    dark) to red (too bright) over +-spread: a picture of where the error lies, not a metric."""
    plt = pyplot()
    columns = max(len(r) for r in rows)
    ref = read_exr(os.path.join(folder, reference + ".exr"))["RGB"] if reference else None
    lines = [(kind, r) for r in rows for kind in (("image", "difference") if reference else ("image",))]
    height, width = plt.imread(os.path.join(folder, rows[0][0][0] + ".png")).shape[:2]
    fig, axes = plt.subplots(len(lines), columns, squeeze=False, layout="constrained",
                             figsize=(3.2 * columns + 1.0, len(lines) * (3.2 * height / width + 0.4)))
    for ax in axes.flat:
        ax.axis("off")
    for line, (kind, panels) in zip(axes, lines):
        for ax, (run, title) in zip(line, panels):
            if kind == "image":
                ax.imshow(plt.imread(os.path.join(folder, run + ".png")), interpolation="nearest")
                ax.set_title(title, fontsize=7)
            else:
                test = read_exr(os.path.join(folder, run + ".exr"))["RGB"]
                difference = (test - ref).sum(axis=-1) / ref.sum(axis=-1).mean()
                shown = ax.imshow(difference, cmap="RdBu_r", vmin=-spread, vmax=spread, interpolation="nearest")
    if reference:
        fig.colorbar(shown, ax=axes, shrink=0.6, label="(test - reference) / mean of reference, summed over RGB")
    return fig


def bench_tables(full_runs, mrcs_runs):
    """docs/BENCHMARKS.md's per-ISA tables as Markdown lines, from `mrcs bench --json` outputs:
    the full render against raw Embree (full_runs), then MRCS at the paper's scale (mrcs_runs)."""
    lines = ["| CPU | ISA (config) | native width | packets | full render Mrays/s | raw Embree Mrays/s | full / raw |",
             "| --- | --- | ---: | --- | ---: | ---: | ---: |"]
    for r in full_runs:
        e = r["embree"]
        lines.append("| %s | %s | %d | %d-wide (%s) | %.2f | %.2f | %.1f%% |" % (
            r["cpu"], e["config"] or "best", e["native_width"], e["packet_width"], r["raw_embree"]["call"],
            r["full_render"]["mrays_per_s"], r["raw_embree"]["mrays_per_s"], 100 * r["fraction_of_raw"]))
    if mrcs_runs:
        lines += ["", "| CPU | ISA (config) | packets | rows s | clustering s | columns s | MRCS s | "
                  "full render s (extrapolated) | speed-up | error on sampled tiles |",
                  "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
        for r in mrcs_runs:
            m, e = r["mrcs"], r["embree"]
            lines.append("| %s | %s | %d | %.2f | %.2f | %.2f | %.2f | %.0f | %.1fx | %.2f%% |" % (
                r["cpu"], e["config"] or "best", e["packet_width"], m["rows_seconds"], m["clustering_seconds"],
                m["columns_seconds"], m["seconds"], r["full_render"]["extrapolated_seconds"], r["speedup"],
                100 * r["error_on_sampled_tiles"]["relative_rmse"]))
    return lines


def render_seconds(report):
    """A render's own seconds, from its JSON report: rows + clustering + columns (no loading, BVH,
    VPLs or gather points)."""
    t = report["timings"]
    return t["rows"] + t["clustering"] + t["columns"]


def demo_summary(full_report, mrcs_report):
    """scripts/demo.sh's last line: the full render's and MRCS's seconds, and the speed-up."""
    full, mrcs = render_seconds(full_report), render_seconds(mrcs_report)
    t = mrcs_report["timings"]
    return "render seconds: full %.2f, MRCS %.2f (rows %.2f, clustering %.2f, columns %.2f): %.1fx faster" % (
        full, mrcs, t["rows"], t["clustering"], t["columns"], full / mrcs)
