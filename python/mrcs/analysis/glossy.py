"""The roughness study of issue 26 (studies/glossy.json; scripts/glossy_study.py is its command line):
how the VPL methods hold up on glossy surfaces as they get sharper. The glossy Cornell box
(scenes/roughness/glossy_cornell_rR.gltf: the floor, the gold block and the copper sphere all at
roughness R) with glTF materials, one bounce (`levels 1` against `max-bounces 1`), at R = 0.05, 0.1,
0.25, 0.5 and 1; every run id ends in -rR:

  ref, ref-twin   a sparse converged path reference in two halves (--pixels, seeds 11 and 12): the
                  reference is their mean, its noise relative_rmse(twin, ref) / 2 over the sampled pixels
  path            the path tracer over the whole image (a picture of the converged light)
  full, full-diffuse, full-bc, full-diffuse-bc
                  the full VPL render, its VPLs emitting their BRDF (--vpl-emission brdf) or
                  diffusely, with and without bias compensation: each against the merged reference
                  (mrcs.compare through cached_compares, on its sampled pixels, with its standard
                  error): how far the VPL approximation is from the converged light
  mrcs-point, mrcs-block, random, lightcuts, lightslice-point, lightslice-block
                  each method on the VPLs and gather points of `full`, against it (the batch's
                  relative RMSE: the study's `reference` is full-rR): the method's own error
  mrcs-point-diffuse, mrcs-block-diffuse, lightcuts-diffuse, lightslice-block-diffuse
                  the same on the diffuse VPLs of `full-diffuse`, against it

Seconds are the equal-time study's (charge_seconds: a VPL method is charged its VPL set and gather
points). Writes docs/glossy/ (Layout): summary.csv (every run), summary.md (the tables against
roughness), error_vs_roughness.png and pictures.png (PICTURE_ROUGHNESS's images of PICTURES, each with
its difference from the path tracer's image beneath it)."""
from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any

from .equal_time.measure import compare_with_reference
from .equal_time.study import charge_seconds
from .equal_time.tables import fmt_s, pct
from .io import write_csv, write_text
from .plots import pyplot, roughness_figure, side_by_side
from .results import Registry, ReportError, Run, load_runs

REFERENCE, TWIN, PATH, FULL = "ref", "ref-twin", "path", "full"
# The runs against the merged reference (table (a)) and against the full render (table (b)), in order.
AGAINST_REFERENCE = (PATH, FULL, "full-diffuse", "full-bc", "full-diffuse-bc")
# Each method against the full render of its VPLs: those of `full` (BRDF VPLs), and some on the diffuse
# VPLs of `full-diffuse` (Hašan 2007's choice), kind -> the full render's kind.
AGAINST_FULL = {**{k: FULL for k in ("mrcs-point", "mrcs-block", "random", "lightcuts", "lightslice-point",
                                     "lightslice-block")},
                **{k + "-diffuse": "full-diffuse" for k in ("mrcs-point", "mrcs-block", "lightcuts", "lightslice-block")}}
KINDS = (REFERENCE, TWIN) + AGAINST_REFERENCE + tuple(AGAINST_FULL)
# pictures.png: a row per roughness, these runs across.
PICTURE_ROUGHNESS = (0.05, 0.25, 1.0)
PICTURES = (PATH, FULL, "full-diffuse", "mrcs-block", "mrcs-point", "lightcuts")
CSV_KEYS = ["roughness", "id", "method", "vpl-emission", "bias-compensation", "row-estimator", "against",
            "relative_rmse", "relative_rmse_se", "seconds", "shadow_rays"]

Result = dict[str, Any]  # one roughness (measure()): its runs by kind, what each is against, the reference's noise


class Layout:
    """The study file and the docs folder under a root laid out as the repository."""

    def __init__(self, root: str) -> None:
        self.root = root
        self.study = os.path.join(root, "studies", "glossy.json")
        self.docs = os.path.join(root, "docs", "glossy")
        self.figures = [os.path.join(self.docs, name) for name in ("error_vs_roughness.png", "pictures.png")]


def run_id(kind: str, roughness: float) -> str:
    """The study's id of a run: its kind and the roughness, as make_scenes.py names the scene."""
    return "%s-r%g" % (kind, roughness)


def kind_and_roughness(run: str) -> tuple[str, float]:
    """run_id()'s inverse."""
    kind, roughness = run.rsplit("-r", 1)
    return kind, float(roughness)


def measure(runs: Sequence[Run], folder: str, study: str) -> tuple[list[Result], int]:
    """The runs by roughness (those with both halves of their reference), each run's error against
    what it is measured against (its result's `against`), and the compares run (the others were cached)."""
    by_roughness: dict[float, dict[str, Run]] = {}
    for r in runs:
        kind, roughness = kind_and_roughness(r.id)
        by_roughness.setdefault(roughness, {})[kind] = r
    results, compares = [], 0
    for roughness, kinds in sorted(by_roughness.items()):
        ref, twin = kinds.get(REFERENCE), kinds.get(TWIN)
        if ref is None or twin is None:
            continue
        against = {REFERENCE: "", TWIN: ref.id}  # the twin's error is the batch's: one half against the other
        measured = [k for k in AGAINST_REFERENCE if k in kinds]
        compares += compare_with_reference([kinds[k] for k in measured], folder, (ref.exr, twin.exr), False)
        against.update({k: "mean of %s and %s" % (ref.id, twin.id) for k in measured})
        for kind, full in AGAINST_FULL.items():
            if kind in kinds:
                r = kinds[kind]
                if r.reference != run_id(full, roughness):  # its error would not be the method's own
                    raise ReportError("%s: run %s is measured against %s, not %s" %
                                      (study, r.id, r.reference, run_id(full, roughness)))
                against[kind] = r.reference
        results.append({"roughness": roughness, "runs": kinds, "against": against, "noise": twin.error / 2,
                        "pixels_sampled": ref.params.get("pixels"), "pixel_seed": ref.params.get("pixel-seed"),
                        "half_spp": ref.spp, "seeds": (ref.params["seed"], twin.params["seed"]),
                        "width": ref.report["width"], "height": ref.report["height"]})
    return results, compares


def csv_rows(results: Sequence[Result]) -> list[dict[str, Any]]:
    """summary.csv's rows: every run of every roughness, in KINDS' order."""
    rows = []
    for res in results:
        for kind in KINDS:
            r = res["runs"].get(kind)
            if r is None:
                continue
            rows.append({"roughness": res["roughness"], "id": r.id, "method": r.label(),
                         "vpl-emission": r.params.get("vpl-emission", "") if r.vpl_method else "",
                         "bias-compensation": r.params.get("bias-compensation", ""),
                         "row-estimator": r.estimator or "", "against": res["against"][kind],
                         "relative_rmse": r.error, "relative_rmse_se": r.error_se, "seconds": r.seconds,
                         "shadow_rays": r.report["shadow_rays"]["total"]})
    return rows


def labels(results: Sequence[Result], kinds: Sequence[str]) -> dict[str, str]:
    """{kind: its runs' label} of the kinds some roughness has, in kinds' order."""
    return {k: next(res["runs"][k].label() for res in results if k in res["runs"]) for k in kinds
            if any(k in res["runs"] for res in results)}


def error_cell(r: Run | None) -> str:
    """A run's error as a table shows it, ± its standard error where the reference is sparse."""
    if r is None or r.error is None:
        return ""
    return pct(r.error) + ("" if r.error_se is None else " ± %.2f" % (100 * r.error_se))


def table(results: Sequence[Result], kinds: Sequence[str], cell, first: tuple[str, Any] | None = None) -> list[str]:
    """A Markdown table, a row per roughness, a column per kind (cell(run or None) its text), after
    `first` = (header, cell(result)) where given."""
    names = labels(results, kinds)
    shown = [k for k in kinds if k in names]
    head = ["roughness"] + ([first[0]] if first else []) + [names[k] for k in shown]
    out = ["| " + " | ".join(head) + " |", "| ---: |" + " ---: |" * (len(head) - 1)]
    for res in results:
        cells = ["%g" % res["roughness"]] + ([first[1](res)] if first else [])
        out.append("| " + " | ".join(cells + [cell(res["runs"].get(k)) for k in shown]) + " |")
    return out


def markdown(results: Sequence[Result]) -> str:
    """summary.md: the full render against the converged path tracer, each method against the full
    render, and the seconds, a row per roughness."""
    first = results[0]
    settings = ["%s (%s)" % (r.label(), r.settings())
                for r in (first["runs"].get(k) for k in KINDS[2:]) if r is not None]
    out = ["# The roughness study (studies/glossy.json)", "",
           "The glossy Cornell box at %dx%d, one bounce, glTF materials: the floor, the gold block and the copper "
           "sphere all at the row's roughness. The reference is the mean of two sparse `--method path --pixels %s "
           "--pixel-seed %s --spp %s` halves (seeds %d and %d); errors against it are on its sampled pixels, ± "
           "their standard error over that sample. Its noise is relative RMSE(twin, ref)/2." %
           (first["width"], first["height"], first["pixels_sampled"], first["pixel_seed"], f"{first['half_spp']:,}",
            *first["seeds"]), "",
           "The runs at roughness %g: %s." % (first["roughness"], "; ".join(settings)), "",
           "(a) The full VPL render's distance from the converged path tracer (relative RMSE against the "
           "merged reference):", ""]
    out += table(results, AGAINST_REFERENCE, error_cell, ("reference noise", lambda res: pct(res["noise"], 3)))
    out += ["", "(b) Each method's own error: relative RMSE against the full render of the same VPLs and gather "
            "points (the full render with BRDF VPLs, or with diffuse VPLs for the methods so labelled):", ""]
    out += table(results, tuple(AGAINST_FULL), error_cell)
    out += ["", "Seconds (VPL methods: their VPL set, gather points, rows, clustering, columns and compensation; "
            "the path tracer its paths):", ""]
    out += table(results, KINDS[2:], lambda r: "" if r is None else fmt_s(r.seconds),
                 ("reference, each half", lambda res: fmt_s(res["runs"][REFERENCE].seconds)))
    return "\n".join(out) + "\n"


def figures(results: Sequence[Result], folder: str, layout: Layout) -> None:
    """error_vs_roughness.png and, where the batch has PICTURE_ROUGHNESS's runs, pictures.png."""
    def series(kinds: Sequence[str]) -> dict[str, list[tuple[float, float, float]]]:
        return {label: [(res["roughness"], res["runs"][k].error, res["runs"][k].error_se or 0.0) for res in results
                        if k in res["runs"] and res["runs"][k].error is not None]
                for k, label in labels(results, kinds).items()}

    roughness_figure([("(a) the full VPL render against the converged path tracer", series(AGAINST_REFERENCE),
                       [(res["roughness"], res["noise"]) for res in results]),
                      ("(b) each method against the full render of its VPLs", series(tuple(AGAINST_FULL)), [])],
                     layout.figures[0])
    rows, paths = [], []
    for res in results:
        if res["roughness"] in PICTURE_ROUGHNESS and all(k in res["runs"] for k in PICTURES):
            paths.append(res["runs"][PATH].id)
            rows.append([(res["runs"][k].id, "roughness %g: %s\n%s against %s" % (
                res["roughness"], res["runs"][k].label(), error_cell(res["runs"][k]),
                "the full render" if k in AGAINST_FULL else "the reference")) for k in PICTURES])
    if rows:
        fig = side_by_side(rows, folder, reference=paths)  # the differences from the row's converged light
        fig.savefig(layout.figures[1], dpi=110)
        pyplot().close(fig)


def analyse(layout: Layout) -> dict[str, Any] | None:
    """The study's compares, tables and figures into layout.docs; returns {"roughness": measure()'s
    results, "compares_run": n}, None before the batch has written results."""
    runs, folder = load_runs(layout.study, Registry())
    if not runs:
        print("%s: no results yet (run the batch first)" % layout.study)
        return None
    charge_seconds(runs)
    results, compares = measure(runs, folder, layout.study)
    if not results:
        print("%s: no roughness has both halves of its reference yet" % layout.study)
        return None
    os.makedirs(layout.docs, exist_ok=True)
    write_csv(os.path.join(layout.docs, "summary.csv"), CSV_KEYS, csv_rows(results))
    write_text(os.path.join(layout.docs, "summary.md"), markdown(results))
    figures(results, folder, layout)
    return {"roughness": results, "compares_run": compares}
