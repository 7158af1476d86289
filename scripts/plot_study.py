#!/usr/bin/env python3
"""Plots one column of an `mrcs batch` results.csv against another.

    scripts/plot_study.py out/study/results.csv --x rows --y relative_rmse \\
        --group method --filter scene=cornell_box.gltf --log -o out/study/rmse.png

Draws one line per distinct value of the --group column(s), or a single line without --group.
Rows sharing a group and an x value (runs that differ only in mrcs-seed, say) are drawn as
their mean with +- one sample standard deviation (ddof=1) as error bars, none for a single
row; the legend gives the number of rows a point. Rows with an empty x or y cell are skipped
and counted on stderr. Usage errors (unknown column, non-numeric x or y, nothing left to plot)
exit with status 2. Runs in the venv of scripts/setup.sh (mrcs.analysis does the work).
"""
import argparse
import csv
import sys

from mrcs import analysis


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
        columns, rows = analysis.read_results(a.results)
    except OSError as e:
        parser.error(str(e))
    for key in [a.x, a.y] + groups + list(filters):
        if key not in columns:
            parser.error("unknown column %r in %s; available columns: %s"
                         % (key, a.results, ", ".join(columns)))
    rows = analysis.filter_rows(rows, filters)
    kept = analysis.with_cells(rows, [a.x, a.y])
    if len(kept) < len(rows):
        print("plot_study.py: skipped %d of %d rows with an empty %s or %s cell"
              % (len(rows) - len(kept), len(rows), a.x, a.y), file=sys.stderr)
    if not kept:
        parser.error("nothing to plot: %d rows match the filters, none with both %s and %s"
                     % (len(rows), a.x, a.y))
    try:
        points = analysis.study_points(kept, a.x, a.y, groups)
    except ValueError as e:
        parser.error(str(e))

    fig, table = analysis.plot_study(points, a.x, a.y, groups, a.log or a.logx, a.log or a.logy, a.title)
    analysis.atomic_write(a.output, lambda f: fig.savefig(f, format="png", dpi=120), "wb")
    if a.csv_out:
        header = groups + [a.x, "mean", "std", "n"]
        analysis.atomic_write(a.csv_out, lambda f: csv.writer(f).writerows([header] + table), "w")
    print("wrote " + a.output, file=sys.stderr)


if __name__ == "__main__":
    main()
