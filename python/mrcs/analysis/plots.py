"""The analysis' figures (matplotlib, Agg): a study's columns against each other (scripts/plot_study.py),
error against cost per method (the estimator studies), runs' images side by side with their
differences, and the equal-time study's error against time, crops and time against pixels."""
from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from .io import read_exr
from .results import BIAS_SUFFIX, DIFFUSE_SUFFIX, EDGE_SUFFIX, PASSES_SUFFIX, sort_key

if TYPE_CHECKING:
    from matplotlib.figure import Figure

# The equal-time study's colour for each method's label, and for its variants.
COLOURS = {"path tracer": "black", "full VPL render": "tab:green", "MRCS, point rows": "tab:blue", "Lightcuts": "tab:red",
           "MRCS, block rows": "tab:purple", "random VPLs": "tab:orange", "LightSlice, point rows": "tab:brown",
           "LightSlice, block rows": "tab:pink"}
VARIANT_COLOURS = {"full VPL render, unclamped": "olive", "full VPL render + bias comp.": "lime",
                   "MRCS, point rows + bias comp.": "deepskyblue", "MRCS, block rows + bias comp.": "orchid",
                   "random VPLs + bias comp.": "gold", "full VPL render, diffuse VPLs": "teal",
                   "full VPL render, diffuse VPLs + bias comp.": "turquoise"}


def pyplot() -> Any:
    """matplotlib.pyplot on the Agg backend (no display needed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_study(points: Mapping[tuple[str, ...], Mapping[float, Sequence[float]]], x: str, y: str,
               groups: Sequence[str] = (), logx: bool = False, logy: bool = False,
               title: str | None = None) -> tuple[Figure, list[list[Any]]]:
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


def plot_error_vs_time(curves: Mapping[tuple[str, str], list[tuple]], scene: str,
                       targets: Sequence[float] = (0.02, 0.01), rays: bool = False) -> Figure:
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


def report_error_figure(points: Mapping[str, Sequence[tuple[float, float, float]]], title: str, path_png: str) -> None:
    """The study report's plot of a scene (mrcs.analysis.report): relative RMSE against render
    seconds, log-log, a series per method of (seconds, error, its standard error or 0); written to path_png."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 4.2))
    for label, series in points.items():
        series = sorted(series)
        ax.errorbar([p[0] for p in series], [100 * p[1] for p in series], yerr=[100 * p[2] for p in series],
                    marker="o", ms=3.5, lw=1.2, capsize=2, color=colour(label), label=label)
    from matplotlib.ticker import FormatStrFormatter

    ax.set_xscale("log")
    ax.set_yscale("log")
    for axis in (ax.xaxis, ax.yaxis):  # plain numbers: a scene's errors span less than a decade or two
        axis.set_major_formatter(FormatStrFormatter("%g"))
        axis.set_minor_formatter(FormatStrFormatter("%g"))
    ax.tick_params(which="minor", labelsize=7)
    ax.set_xlabel("render seconds (rows + clustering + columns)")
    ax.set_ylabel("relative RMSE (%)")
    ax.set_title(title, fontsize=9)
    ax.grid(True, which="both", lw=0.3, alpha=0.5)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path_png, dpi=100)
    plt.close(fig)


def side_by_side(rows: Sequence[Sequence[tuple[str, str]]], folder: str | os.PathLike,
                 reference: str | Sequence[str] | None = None, spread: float = 0.5) -> Figure:
    """Runs' images side by side: rows = [[(run id, title), ...], ...], each run's PNG from `folder`
    (a study's output). With `reference` (a run id, or one per row) every image has beneath it its
    difference from its row's reference's EXR, sum over RGB of (test - reference) / the reference's
    mean, in blue (too dark) to red (too bright) over +-spread: a picture of where the error lies,
    not a metric."""
    plt = pyplot()
    columns = max(len(r) for r in rows)
    references = [reference] * len(rows) if reference is None or isinstance(reference, str) else reference
    lines = [(kind, r, ref) for r, ref in zip(rows, references) for kind in (("image", "difference") if ref else ("image",))]
    height, width = plt.imread(os.path.join(folder, rows[0][0][0] + ".png")).shape[:2]
    fig, axes = plt.subplots(len(lines), columns, squeeze=False, layout="constrained",
                             figsize=(3.2 * columns + 1.0, len(lines) * (3.2 * height / width + 0.4)))
    for ax in axes.flat:
        ax.axis("off")
    for line, (kind, panels, reference_id) in zip(axes, lines):
        if kind == "difference":
            ref = read_exr(os.path.join(folder, reference_id + ".exr"))["RGB"]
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


# ---------------------------------------------------------------------------------------------
# The equal-time study's figures (mrcs.analysis.equal_time)


def colour(label: str) -> str:
    """A method label's colour; its --edge-spp and progressive variants' are the method's own (a
    progressive run's with bias compensation too: its dotted curve tells it apart), and so is its
    diffuse-VPL variant's where that has none of its own."""
    def strip(text: str, suffix: str) -> str:
        return text[:-len(suffix)] if text.endswith(suffix) else text

    base = strip(strip(label, PASSES_SUFFIX), EDGE_SUFFIX)  # in the reverse of the order label() appends them
    if label.endswith(PASSES_SUFFIX):
        base = strip(base, BIAS_SUFFIX)
    plain = strip(base, DIFFUSE_SUFFIX)
    return COLOURS.get(base) or VARIANT_COLOURS.get(base) or COLOURS.get(plain, "grey")


def frontier_style(label: str) -> tuple[str, float]:
    """(matplotlib format, marker size) of a label's frontier: a progressive run's dotted with small
    squares, an --edge-spp run's dash-dotted, the sweep's solid."""
    if label.endswith(PASSES_SUFFIX):
        return ":s", 2.5
    return ("-.o" if label.endswith(EDGE_SUFFIX) else "-o"), 3.5


def equal_time_figure(title: str, labels: Sequence[str], fronts: Mapping[str, Sequence[Any]],
                      by_label: Mapping[str, Sequence[Any]], ref: Mapping[str, Any], targets: Sequence[float],
                      path_png: str) -> None:
    """One scene's error against seconds (equal_time.analyse_scene()): every run (a progressive run's
    every pass), each method's frontier (frontier_style()), MRCS's and random's error against the full
    render dashed, the targets and the reference's noise floor; written to path_png."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(10.0, 5.2))
    # The dashed errors against the full render below a third of the smallest error against the reference
    # (down to 0 where MRCS keeps every VPL that lights anything) are drawn on the axis' floor.
    axis_floor = min(r.error for l in labels for r in by_label[l] if r.error) / 3

    def at_floor(r: Any) -> bool:
        # A progressive run's pass as it measured (its frontier is settled: measure.pass_points()).
        return r.pass_error < ref["floor"] if hasattr(r, "pass_error") else r.at_floor

    for label in labels:
        c = colour(label)
        for under, marker in ((False, "o"), (True, "v")):
            runs = [r for r in by_label[label] if r.error is not None and at_floor(r) == under]
            ax.scatter([r.seconds for r in runs], [100 * max(getattr(r, "pass_error", r.error), ref["floor"])
                                                   for r in runs],
                       s=9 if marker == "o" else 16, marker=marker, color=c, alpha=0.3, lw=0)
        f = fronts[label]
        style, size = frontier_style(label)
        ax.plot([r.seconds for r in f], [100 * r.error for r in f], style, ms=size, lw=1.6, color=c, label=label)
        companion = [r for r in f if r.error_full is not None]
        if companion:
            ax.plot([r.seconds for r in companion], [100 * max(r.error_full, axis_floor) for r in companion], "--", lw=1.1,
                    color=c, label=label + " vs full VPL render")
    for target in targets:
        ax.axhline(100 * target, color="0.6", lw=0.7, ls=":")
    ax.axhline(100 * ref["floor"], color="red", lw=0.8, ls=":",
               label="10 x the reference's noise (runs below: drawn on it, v)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_ylim(bottom=100 * axis_floor * 0.8)
    ax.set_xlabel("render seconds (VPL methods: VPLs + gather points + rows + clustering + columns)")
    ax.set_ylabel("relative RMSE (%)")
    ax.set_title("%s: %dx%d, one bounce;%sreference %s spp path tracer%s" %
                 (title, ref["width"], ref["height"], "\n" if ref["sparse"] else " ", f"{ref['spp']:,}",
                  " on %s sampled pixels" % f"{ref['pixels_sampled']:,}" if ref["sparse"] else ""), fontsize=9)
    ax.grid(True, which="both", lw=0.3, alpha=0.5)
    ax.legend(fontsize=6.5, loc="upper left", bbox_to_anchor=(1.01, 1.0))  # beside the curves, not on them
    fig.tight_layout()
    fig.savefig(path_png, dpi=110)
    plt.close(fig)


def crop_figure(crop: tuple[float, float, float, float], picks: Sequence[tuple[str, Any]],
                first: tuple[str, str, Any], path_png: str) -> None:
    """Each method's image nearest the chosen time, cropped (crop = (x0, y0, width, height) as
    fractions of the image) beside the first panel's: the converged reference, or where it is
    sparse the path tracer's slowest run (first = (title, text, run)); written to path_png."""
    plt = pyplot()
    import matplotlib.image as mpimg
    x0, y0, w, h = crop
    panels = [(first[0], first[1], first[2].png)]
    for label, r in picks:
        panels.append((label, "%.2g s, %s%.1f%%\n%s" % (r.seconds, "≤ " if r.at_floor else "", 100 * r.error,
                                                         r.settings()), r.png))
    images = []
    for _, _, png in panels:
        im = mpimg.imread(png)
        H, W = im.shape[:2]
        images.append(im[int(y0 * H):int((y0 + h) * H), int(x0 * W):int((x0 + w) * W)])
    aspect = images[0].shape[0] / images[0].shape[1]
    fig, axes = plt.subplots(1, len(panels), figsize=(2.5 * len(panels), 2.5 * aspect + 0.8))
    for ax, (title, sub, _), im in zip(np.atleast_1d(axes), panels, images):
        ax.imshow(im, interpolation="nearest")
        ax.set_title(title, fontsize=7)
        ax.set_xlabel(sub, fontsize=6)
        ax.set_xticks([])
        ax.set_yticks([])
    fig.tight_layout()
    fig.savefig(path_png, dpi=100)
    plt.close(fig)


def scaling_figure(rows: Sequence[Mapping[str, Any]], path_png: str) -> None:
    """equal_time.scaling()'s rows: each run's render seconds against pixels, log-log, with its k;
    written to path_png."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    for r in rows:
        ax.plot(r["pixels"], [r["seconds"][p] for p in r["pixels"]], "-o", ms=3.5, color=colour(r["method"]),
                label="%s (%s): k = %.2f" % (r["method"], r["settings"], r["exponent"]))
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("pixels (the Cornell box at 256, 512 and 1024 square)")
    ax.set_ylabel("render seconds")
    ax.set_title("How the time grows with the image: seconds ~ pixels^k", fontsize=9)
    ax.grid(True, which="both", lw=0.3, alpha=0.5)
    ax.legend(fontsize=6.5)
    fig.tight_layout()
    fig.savefig(path_png, dpi=110)
    plt.close(fig)


# ---------------------------------------------------------------------------------------------
# The roughness study's figure (mrcs.analysis.glossy)


def roughness_figure(panels: Sequence[tuple[str, Mapping[str, Sequence[tuple[float, float, float]]],
                                        Sequence[tuple[float, float]]]], path_png: str) -> None:
    """Errors against roughness, log-log, side by side: a panel per (title, {label: [(roughness, error,
    its standard error or 0), ...]}, the reference's noise [(roughness, noise), ...], dotted, or []);
    a method's colour is the equal-time study's. Each series is drawn a little to the side of the
    roughness (by a factor within ±6%), so that error bars of near-equal errors do not hide each other;
    written to path_png."""
    plt = pyplot()
    fig, axes = plt.subplots(1, len(panels), figsize=(6.0 * len(panels), 4.6), squeeze=False)
    for ax, (title, series, noise) in zip(axes[0], panels):
        for i, (label, points) in enumerate(series.items()):
            points = sorted(p for p in points if p[1] > 0)  # an exact 0 has no place on a log axis
            side = 1.06 ** ((2 * i - (len(series) - 1)) / max(len(series) - 1, 1))
            # A method on diffuse VPLs in its own colour, dashed with squares.
            diffuse = DIFFUSE_SUFFIX in label and label.split(DIFFUSE_SUFFIX)[0] in COLOURS
            ax.errorbar([p[0] * side for p in points], [100 * p[1] for p in points], yerr=[100 * p[2] for p in points],
                        marker="s" if diffuse else "o", ls="--" if diffuse else "-", ms=3.5, lw=1.2, capsize=2,
                        color=colour(label), label=label)
        if noise:
            ax.plot([n[0] for n in noise], [100 * n[1] for n in noise], ":", color="red", lw=1.0,
                    label="the reference's noise")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("roughness of every glossy surface")
        ax.set_ylabel("relative RMSE (%)")
        ax.set_title(title, fontsize=9)
        ax.grid(True, which="both", lw=0.3, alpha=0.5)
        ax.legend(fontsize=6.5)
    fig.tight_layout()
    fig.savefig(path_png, dpi=110)
    plt.close(fig)
