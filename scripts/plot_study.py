#!/usr/bin/python3
"""Plots one column of an `mrcs batch` results.csv against another.

    scripts/plot_study.py out/study/results.csv --x rows --y relative_rmse \\
        --group method --filter scene=cornell_box.gltf --log -o out/study/rmse.png

Draws one line per distinct value of the --group column(s), or a single line without --group.
Rows sharing a group and an x value (runs that differ only in mrcs-seed, say) are drawn as
their mean with +- one sample standard deviation (ddof=1) as error bars, none for a single
row; the legend gives the number of rows a point. Rows with an empty x or y cell are skipped
and counted on stderr. Usage errors (unknown column, non-numeric x or y, nothing left to plot)
exit with status 2.
"""
import argparse
import csv
import os
import sys
import tempfile

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def parse_args():
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("results", metavar="RESULTS.csv", help="results.csv written by mrcs batch")
    p.add_argument("--x", required=True, metavar="KEY", help="column for the x axis (numeric)")
    p.add_argument("--y", required=True, metavar="KEY", help="column for the y axis (numeric)")
    p.add_argument("--group", action="append", default=[], metavar="KEY[,KEY...]",
                   help="one line per distinct value of this column; repeat or separate keys "
                        "with commas to group by their combination")
    p.add_argument("--filter", action="append", default=[], metavar="KEY=VALUE",
                   help="keep only rows whose KEY cell is VALUE (numbers compare by value, so "
                        "rows=100 matches 100.0); repeatable: a row must match every key, and "
                        "any of the values given for the same key")
    p.add_argument("--log", action="store_true", help="log scale on both axes")
    p.add_argument("--logx", action="store_true", help="log scale on the x axis")
    p.add_argument("--logy", action="store_true", help="log scale on the y axis")
    p.add_argument("--title", metavar="TEXT", help="plot title (default: none)")
    p.add_argument("--csv-out", metavar="FILE",
                   help="also write the plotted points as CSV: the group keys, the x key, "
                        "mean, std (empty for a single row) and n")
    p.add_argument("-o", "--output", required=True, metavar="PNG", help="PNG file to write")
    return p, p.parse_args()


def as_number(text):
    try:
        return float(text)
    except ValueError:
        return None


def matches(cell, values):
    number = as_number(cell)
    return any(cell == v or (number is not None and number == as_number(v)) for v in values)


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


def cell(row, key):
    return (row[key] or "").strip()  # a short row gives None


def main():
    parser, a = parse_args()
    groups = [k for g in a.group for k in g.split(",") if k]
    filters = {}
    for f in a.filter:
        key, sep, value = f.partition("=")
        if not sep:
            parser.error("--filter %r is not KEY=VALUE" % f)
        filters.setdefault(key, []).append(value)

    try:
        with open(a.results, newline="") as f:
            reader = csv.DictReader(f)
            columns = reader.fieldnames or []
            rows = list(reader)
    except OSError as e:
        parser.error(str(e))
    for key in [a.x, a.y] + groups + list(filters):
        if key not in columns:
            parser.error("unknown column %r in %s; available columns: %s"
                         % (key, a.results, ", ".join(columns)))

    rows = [r for r in rows if all(matches(cell(r, k), v) for k, v in filters.items())]
    kept = [r for r in rows if cell(r, a.x) and cell(r, a.y)]
    if len(kept) < len(rows):
        print("plot_study.py: skipped %d of %d rows with an empty %s or %s cell"
              % (len(rows) - len(kept), len(rows), a.x, a.y), file=sys.stderr)
    if not kept:
        parser.error("nothing to plot: %d rows match the filters, none with both %s and %s"
                     % (len(rows), a.x, a.y))

    points = {}  # group values -> x -> the y values, in file order
    for r in kept:
        x, y = as_number(cell(r, a.x)), as_number(cell(r, a.y))
        for key, value in ((a.x, x), (a.y, y)):
            if value is None:
                parser.error("column %r is not numeric: %r in the row with id %r"
                             % (key, cell(r, key), r.get("id")))
        points.setdefault(tuple(cell(r, k) for k in groups), {}).setdefault(x, []).append(y)

    fig, ax = plt.subplots(figsize=(7, 4.5))
    table = []
    for group in sorted(points, key=sort_key):
        xs = sorted(points[group])
        ys = [np.array(points[group][x]) for x in xs]
        means = [float(v.mean()) for v in ys]
        stds = [float(v.std(ddof=1)) if len(v) > 1 else np.nan for v in ys]
        counts = sorted({len(v) for v in ys})
        label = ", ".join(v or "(empty)" for v in group) or a.y
        if len(counts) > 1:
            label += " (n = %d-%d)" % (counts[0], counts[-1])
        elif counts[0] > 1:
            label += " (n = %d)" % counts[0]
        ax.errorbar(xs, means, yerr=None if counts == [1] else stds, marker="o", markersize=4,
                    capsize=3, label=label)
        table += [list(group) + [x, m, "" if np.isnan(s) else s, len(v)]
                  for x, m, s, v in zip(xs, means, stds, ys)]

    if a.log or a.logx:
        ax.set_xscale("log")
    if a.log or a.logy:
        ax.set_yscale("log")
    ax.set_xlabel(a.x)
    ax.set_ylabel(a.y)
    if a.title:
        ax.set_title(a.title)
    ax.grid(True, which="both", alpha=0.3)
    if groups or any(len(v) > 1 for g in points.values() for v in g.values()):
        ax.legend(title=", ".join(groups) or None, fontsize="small")
    fig.tight_layout()
    atomic_write(a.output, lambda f: fig.savefig(f, format="png", dpi=120), "wb")
    if a.csv_out:
        header = groups + [a.x, "mean", "std", "n"]
        atomic_write(a.csv_out, lambda f: csv.writer(f).writerows([header] + table), "w")
    print("wrote " + a.output, file=sys.stderr)


if __name__ == "__main__":
    main()
