"""Error against cost: where a curve reaches a target, its error at a given cost, where two curves
cross, all log-log between measured points. A study's curves are (cost, error) points
(estimators_summary()'s) or runs with .seconds and .error (the equal-time frontiers)."""
from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np


def cost_to(points: Sequence[tuple[float, float]], target: float, form: str) -> str:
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


def error_at(points: Iterable[tuple[float, float, float]], cost: float) -> tuple[float, float] | None:
    """The (mean, std) error at `cost`, interpolated log-log between the two (cost, mean, std) points
    around it; None outside their range."""
    points = sorted(points)
    for (c0, e0, s0), (c1, e1, s1) in zip(points, points[1:]):
        if c0 <= cost <= c1:
            f = math.log(cost / c0) / math.log(c1 / c0) if c1 > c0 else 0.0
            return tuple(math.exp(math.log(a) + f * math.log(b / a)) if a > 0 and b > 0 else a + f * (b - a)
                         for a, b in ((e0, e1), (s0, s1)))
    return None


def at_equal_cost(curves: Mapping[tuple[str, str], list[tuple]], scene: str, measured: str, interpolated: str,
                  index: int) -> list[tuple[Any, float, float, float, tuple[float, float] | None]]:
    """Each point of curve `measured` beside curve `interpolated`'s error at the same cost
    (curves of estimators_summary(); index 1 = seconds, 2 = shadow rays): rows
    (setting order, cost, mean, std, other's (mean, std) or None)."""
    other = [(p[index], p[3], p[4]) for p in curves.get((scene, interpolated), [])]
    return [(p[0], p[index], p[3], p[4], error_at(other, p[index])) for p in sorted(curves.get((scene, measured), []))]


# A frontier: the runs (with .seconds and .error) by time, each better than every faster one.


def frontier(runs: Iterable[Any]) -> list[Any]:
    """Runs with an error, by time, each better than every faster one."""
    best, out = math.inf, []
    for r in sorted((r for r in runs if r.error is not None), key=lambda r: (r.seconds, r.error)):
        if r.error < best:
            best = r.error
            out.append(r)
    return out


def time_to(front: Sequence[Any], target: float) -> tuple[float | None, Any, str | None]:
    """(seconds, run, how) where the frontier first reaches target, log-log between its points:
    how = "" interpolated, "<=" already at the fastest point, None never."""
    if not front:
        return None, None, None
    if front[0].error <= target:
        return front[0].seconds, front[0], "<="
    for a, b in zip(front, front[1:]):
        if b.error <= target:
            f = (math.log(target) - math.log(a.error)) / (math.log(b.error) - math.log(a.error))
            return math.exp(math.log(a.seconds) + f * (math.log(b.seconds) - math.log(a.seconds))), b, ""
    return None, None, None


def _log_curve(front: Sequence[Any]) -> tuple[list[float], list[float]]:
    return [math.log(r.seconds) for r in front], [math.log(r.error) for r in front]


def crossings(front_a: Sequence[Any], front_b: Sequence[Any]) -> list[tuple[float, float, str]]:
    """Where the two frontiers cross, log-log linear between points, over the times both cover:
    [(seconds, error, which is lower after)]."""
    if len(front_a) < 1 or len(front_b) < 1:
        return []
    ta, ea = _log_curve(front_a)
    tb, eb = _log_curve(front_b)
    lo, hi = max(ta[0], tb[0]), min(ta[-1], tb[-1])
    if lo >= hi:
        return []
    ts = sorted({lo, hi, *[t for t in ta + tb if lo < t < hi]})
    d = [np.interp(t, ta, ea) - np.interp(t, tb, eb) for t in ts]
    out = []
    for i in range(len(ts) - 1):
        if d[i] == 0.0 or d[i] * d[i + 1] < 0.0:
            f = 0.0 if d[i] == 0.0 else d[i] / (d[i] - d[i + 1])
            t = ts[i] + f * (ts[i + 1] - ts[i])
            out.append((math.exp(t), math.exp(np.interp(t, ta, ea)), "a" if d[i + 1] < 0 else "b"))
    return out
