"""A study's results: the cells of a batch's results.csv (numbers, filters, groups), and its runs as
their JSON reports tell them (method, parameters, timings, the cache keys of the VPL set and
gather points they rendered from, and a progressive run's passes)."""
from __future__ import annotations

import copy
import json
import os
import re
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

from .io import read_json

Row = dict[str, str]


def as_number(text: str) -> float | None:
    """A cell's number, or None where it is not one."""
    try:
        return float(text)
    except ValueError:
        return None


def cell(row: Row, key: str) -> str:
    """A row's cell under key, stripped ("" for a short row's missing cell)."""
    return (row[key] or "").strip()  # a short row gives None


def matches(text: str, values: Iterable[str]) -> bool:
    """Whether a cell is one of values; numbers compare by value, so 100 matches 100.0."""
    number = as_number(text)
    return any(text == v or (number is not None and number == as_number(v)) for v in values)


def sort_key(values: Sequence[str]) -> list[tuple[int, float | None, str]]:
    """Orders group values numerically where they are numbers, text after."""
    return [(0, as_number(v), "") if as_number(v) is not None else (1, 0.0, v) for v in values]


def filter_rows(rows: Iterable[Row], filters: Mapping[str, Iterable[str]]) -> list[Row]:
    """The rows whose cell under each key is one of its values (filters: key -> values)."""
    return [r for r in rows if all(matches(cell(r, k), v) for k, v in filters.items())]


def with_cells(rows: Iterable[Row], keys: Iterable[str]) -> list[Row]:
    """The rows with a non-empty cell under every key."""
    return [r for r in rows if all(cell(r, k) for k in keys)]


def study_points(rows: Iterable[Row], x: str, y: str,
                 groups: Sequence[str] = ()) -> dict[tuple[str, ...], dict[float, list[float]]]:
    """{group values: {x: [y, ...] in file order}}; a ValueError names a non-numeric x or y cell."""
    points: dict[tuple[str, ...], dict[float, list[float]]] = {}
    for r in rows:
        xv, yv = as_number(cell(r, x)), as_number(cell(r, y))
        for key, value in ((x, xv), (y, yv)):
            if value is None:
                raise ValueError("column %r is not numeric: %r in the row with id %r" % (key, cell(r, key), r.get("id")))
        points.setdefault(tuple(cell(r, k) for k in groups), {}).setdefault(xv, []).append(yv)
    return points


def setting_id(run_id: str) -> str:
    """A run's id without its mrcs seed: the id of its setting."""
    return re.sub(r"-s\d+$", "", run_id)


def render_seconds(report: Mapping[str, Any]) -> float:
    """A render's own seconds, from its JSON report: rows + clustering + columns (no loading, BVH,
    VPLs or gather points)."""
    t = report["timings"]
    return t["rows"] + t["clustering"] + t["columns"]


# ---------------------------------------------------------------------------------------------
# A study's runs, from its results.json and the reports beside it

# The methods' labels in plots and tables; which methods render from VPLs and which flags are a
# method's own come from the registry (Registry).
LABELS = {"path": "path tracer", "full": "full VPL render", "mrcs": "MRCS", "random": "random VPLs",
          "lightcuts": "Lightcuts", "lightslice": "LightSlice"}
EDGE_SUFFIX = ", --edge-spp"  # a method's label with --edge-spp: drawn dash-dotted in the method's colour
# A progressive run's label (--passes K, docs/DESIGN.md section 17), after EDGE_SUFFIX where both apply:
# a curve of its own, a point after each pass, drawn dotted in the method's colour.
PASSES_SUFFIX = ", --passes"
BIAS_SUFFIX = " + bias comp."  # a VPL method's label with --bias-compensation, after DIFFUSE_SUFFIX
DIFFUSE_SUFFIX = ", diffuse VPLs"  # a VPL method's label with --vpl-emission diffuse (docs/DESIGN.md section 18)
# The report's cache keys (`cache_keys`): the VPL set's and the gather points'.
CACHE_KEYS = ("vpls", "gather_points")


class ReportError(ValueError):
    """A run's report that the analysis cannot read, naming its file."""


class Registry:
    """What the analysis needs of the methods' registry: which render from VPLs, and every method's own flags."""

    def __init__(self) -> None:
        from .. import registry

        methods = registry()
        self.vpl_methods = {m["name"] for m in methods if m["input"] == "vpls"}
        self.method_flags = {f["name"] for m in methods for f in m["flags"]}


def label_of(method: str) -> str:
    """A method's name in plots and tables: its registry name where it has no label of its own."""
    return LABELS.get(method, method)


class Run:
    """One run of a study: its results.json row and its report, and what the analysis measures of it."""

    def __init__(self, row: Mapping[str, Any], report: Mapping[str, Any], folder: str, methods: Registry,
                 report_path: str) -> None:
        self.id = row["id"]
        self.report = report
        self.params = report["parameters"]
        self.method = report["method"]
        self.vpl_method = self.method in methods.vpl_methods
        self.method_flags = methods.method_flags
        self.timings = report["timings"]
        self.reused = report.get("reused", [])
        self.vpls = report["vpls"]
        self.cache_keys = report.get("cache_keys")
        if self.vpl_method and not (isinstance(self.cache_keys, dict) and
                                    all(isinstance(self.cache_keys.get(k), str) for k in CACHE_KEYS)):
            raise ReportError("%s: made before cache_keys; rerun with this build" % report_path)
        # A progressive run (its report's passes, two or more): its image is the mean of `passes`
        # renders; pass_number is the passes a point of its curve stands for (after_pass()).
        self.per_pass = (report.get("passes") or {}).get("per_pass") or []
        self.passes = max(len(self.per_pass), 1)
        self.progressive = self.passes > 1
        self.pass_number = self.passes
        self.reference = row.get("reference")
        self.report_path = report_path
        if self.progressive and report["passes"].get("resumed_from"):
            # Its timings are the resumed passes' alone; the earlier passes' seconds are not kept.
            raise ReportError("%s: resumed from %s, whose passes' seconds it has not; render it anew" %
                              (report_path, report["passes"]["resumed_from"]))
        self.spp = self.params.get("spp", 1)
        self.columns = self.params.get("columns")
        self.rows = self.params.get("rows")
        self.estimator = self.params.get("row-estimator")
        self.edge_spp = self.params.get("edge-spp", 0)
        self.reference = row.get("reference") or None  # the id of the run the batch measured it against
        self.error = row.get("relative_rmse")
        self.error_se = row.get("relative_rmse_se")  # over the pixel sample of a sparse reference
        self.pixels = row.get("pixels_compared")
        self.exr = os.path.join(folder, self.id + ".exr")
        self.png = os.path.join(folder, self.id + ".png")
        self.error_full = None  # against the full render of the same VPLs (MRCS and random)
        self.full_id = None
        self.seconds = None
        self.charged_vpls = self.charged_gather = 0.0  # the seconds of its VPL set and gather points
        self.frontier = False
        self.measured_error = None  # against the reference, before the noise floor
        self.at_floor = False
        self.hdr_flip = None  # against the reference, where measured

    def cache_key(self, what: str) -> str:
        """The report's key of the set it rendered from (what: one of CACHE_KEYS): two runs share
        the set exactly where their keys are equal."""
        return self.cache_keys[what]

    def after_pass(self, k: int, seconds: float, error: float) -> Run:
        """A progressive run as it stood after its pass k (1-based, before its last: the run itself is
        that point): a copy with the seconds and error the analysis gives it, and no image, standard
        error or error against the full render of its own."""
        point = copy.copy(self)
        point.id = "%s@pass%d" % (self.id, k)
        point.pass_number = k
        point.seconds, point.error = seconds, error
        point.error_se = point.error_full = point.full_id = point.hdr_flip = point.exr = point.png = None
        return point

    def full_key(self) -> str:
        """Its flags without the method's own: those of the full render of its VPLs and gather points."""
        return json.dumps({k: v for k, v in sorted(self.params.items()) if k not in self.method_flags and k != "method"})

    def label(self) -> str:
        """The method as plots and tables name it, with its row estimator and variants."""
        base = label_of(self.method)
        if self.method in ("mrcs", "lightslice"):
            base += ", %s rows" % self.estimator
        if self.vpl_method and self.params.get("vpl-emission") == "diffuse":
            base += DIFFUSE_SUFFIX
        if self.params.get("bias-compensation"):
            base += BIAS_SUFFIX
        if self.vpl_method and self.params.get("clamp-distance") == 0:
            base += ", unclamped"
        if self.edge_spp:
            base += EDGE_SUFFIX
        if self.progressive:
            base += PASSES_SUFFIX
        return base

    def settings(self) -> str:
        """The settings that tell the runs of one method apart, as short text."""
        edge = ", edge-spp %d" % self.edge_spp if self.edge_spp else ""
        if self.method == "path":
            return "%d spp%s" % (self.spp, edge)
        parts = ["%s VPLs" % f"{self.vpls:,}", "spp %d%s" % (self.spp, edge)]
        if "lightcuts-error" in self.params:
            parts.append("ε %g" % self.params["lightcuts-error"])
        if self.columns is not None:
            parts.append("%d columns" % self.columns)
        if self.progressive:
            parts.append("%d of %d passes" % (self.pass_number, self.passes))
        return ", ".join(parts)


def study_output(study: str) -> str:
    """The output folder of a study file (its `output`, relative to the file)."""
    output = read_json(study)["output"]
    return os.path.normpath(os.path.join(os.path.dirname(study), output))


def load_runs(study: str, methods: Registry) -> tuple[list[Run] | None, str | None]:
    """The runs of a study file that have a report, in results.json's order, and its output folder:
    (None, None) without the study, (None, folder) before its batch has written results.json.
    A VPL method's report without cache keys is a ReportError naming it."""
    if not os.path.exists(study):
        return None, None
    folder = study_output(study)
    results = os.path.join(folder, "results.json")
    if not os.path.exists(results):
        return None, folder
    runs = []
    for row in read_json(results):
        report_path = os.path.join(folder, row["id"] + ".json")
        if os.path.exists(report_path):
            runs.append(Run(row, read_json(report_path), folder, methods, report_path))
    return runs, folder
