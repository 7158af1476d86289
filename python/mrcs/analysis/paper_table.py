"""The report's Table 1 beside ours (studies/table1.json, scripts/table1.py)."""
from __future__ import annotations

import re
import statistics
from collections.abc import Iterable, Mapping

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


def table1(rows: Iterable[Mapping[str, str]]) -> list[str]:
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
