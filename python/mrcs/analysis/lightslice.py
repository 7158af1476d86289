"""LightSlice against MRCS, random and Lightcuts (studies/lightslice.json, scripts/lightslice_summary.py):
the estimators' summary, then each LightSlice setting beside MRCS at equal shadow rays and seconds."""
from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence

from .curves import at_equal_cost
from .estimators import Curves, estimators_summary
from .results import setting_id

Row = Mapping[str, str]
# The curves compared at equal cost in the LightSlice study, each way round: (measured, interpolated
# at its cost), so that every measured point inside the other curve's range is compared.
_COMPARED = [("point rows, r=300", "LightSlice point rows, S=256"),
             ("block rows, r=300 x K=4", "LightSlice block rows, S=256 x K=4"),
             ("LightSlice point rows, S=256", "LightSlice block rows, S=256 x K=4")]
LIGHTSLICE_PAIRS = _COMPARED + [(b, a) for a, b in _COMPARED]


def lightslice_summary(rows: Iterable[Row], timing_rows: Iterable[Row] | None = None,
                       targets: Sequence[float] = (0.05, 0.02),
                       flips: Mapping[str, float] | None = None) -> tuple[list[str], Curves]:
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
