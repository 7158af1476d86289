"""The equal-time study's tables: every run's points CSV, per scene the Markdown of its reference,
methods, crossings, spp and edges, the verdicts, the stages' seconds and the scaling table; and
write_summaries(), which writes them to docs/NAME/ and into the doc's generated blocks."""
from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping, Sequence
from typing import Any

from ..io import replace_block, write_csv, write_text
from ..results import Run
from .study import SCALING, SCENES, TARGETS, Layout, target_key

Result = dict[str, Any]  # analyse_scene()'s result for one scene
# The blocks of docs/EQUAL_TIME.md that write_summaries() writes, each under the study's prefix
# (Layout.block); every other table is in the study's summary.md, which the doc links.
DOC_BLOCKS = ("verdicts", SCALING)
VERDICT_TARGETS = TARGETS[1:]  # the doc's verdict table leaves 10% to summary.md, for its width


def fmt_s(seconds: float | None) -> str:
    """Seconds to 3 significant digits ("" for None)."""
    return "" if seconds is None else ("%.3g" % seconds)



def points_csv(runs: Sequence[Run], path: str, flip: bool, sparse: bool) -> None:
    """Every run's settings, seconds and errors; against a sparse reference with its edge-spp and the
    standard error of its relative RMSE too."""
    keys = ["id", "method", "row-estimator", "spp", "vpls", "columns", "rows", "clamp-distance",
            "bias-compensation", "seconds", "seconds_vpl_set", "seconds_gather_points", "time_rows", "time_clustering",
            "time_columns", "time_compensation", "relative_rmse", "under_10x_reference_noise", "relative_rmse_vs_full",
            "full_render", "frontier"] + (["hdr_flip"] if flip else []) + (["edge-spp", "relative_rmse_se"] if sparse else [])
    lines = [",".join(keys)]
    for r in sorted(runs, key=lambda r: (r.label(), r.seconds)):
        t = r.timings
        cells = [r.id, r.label(), r.estimator or "", r.spp, r.vpls, r.columns or "", r.rows or "",
                 r.params.get("clamp-distance", ""), r.params.get("bias-compensation", ""), "%.4f" % r.seconds,
                 "%.4f" % r.charged_vpls, "%.4f" % r.charged_gather, t["rows"], t["clustering"], t["columns"],
                 t.get("compensation", ""), "" if r.measured_error is None else "%.6f" % r.measured_error, int(r.at_floor),
                 "" if r.error_full is None else "%.6f" % r.error_full, r.full_id or "", int(r.frontier)]
        if flip:
            cells.append("%.6f" % r.hdr_flip)
        if sparse:
            cells += [r.edge_spp, "%.6f" % r.error_se]
        lines.append(",".join('"%s"' % c if "," in str(c) else str(c) for c in cells))
    write_text(path, "\n".join(lines) + "\n")



def passes_csv(curves: Sequence[Sequence[Run]], path: str) -> None:
    """Every progressive run's curve (measure.pass_points()), a row a pass: its seconds so far
    (charged), its error against the merged reference and settled (both before the noise floor), as
    its report has it, against `ref`, and the report's relative standard error after that pass (none
    after one)."""
    rows = []
    for curve in curves:
        for p in curve:
            stats = p.per_pass[p.pass_number - 1]
            se = stats["relative_standard_error"]
            rows.append({"id": curve[-1].id, "method": p.label(), "pass": p.pass_number, "seconds": "%.4f" % p.seconds,
                         "relative_rmse": "%.6f" % p.pass_error, "relative_rmse_settled": "%.6f" % p.measured_error,
                         "relative_rmse_vs_ref_half": "%.6f" % stats["error"]["relative_rmse"],
                         "relative_standard_error": "" if se is None else "%.6f" % se,
                         "under_10x_reference_noise": int(p.at_floor)})
    write_csv(path, ["id", "method", "pass", "seconds", "relative_rmse", "relative_rmse_settled",
                     "relative_rmse_vs_ref_half", "relative_standard_error", "under_10x_reference_noise"], rows)


def progressive_rows(curves: Sequence[Sequence[Run]]) -> list[dict[str, Any]]:
    """What markdown() says of each progressive run: its passes, their charged seconds, its error after
    the first and the last (the floor's where at it) and its last relative standard error."""
    out = []
    for curve in curves:
        first, run = curve[0], curve[-1]
        cumulative = [p.seconds for p in curve]
        seconds = [b - a for a, b in zip([0.0] + cumulative, cumulative)]
        out.append({"run": run.id, "method": run.label(), "passes": run.passes, "seconds_per_pass_min": min(seconds),
                    "seconds_per_pass_max": max(seconds), "first_error": first.pass_error,
                    "first_at_floor": first.at_floor, "last_error": run.error, "last_at_floor": run.at_floor,
                    "relative_standard_error": run.per_pass[-1]["relative_standard_error"]})
    return out


def pct(x: float | None, digits: int = 2) -> str:
    """A fraction as a percentage ("" for None)."""
    return "" if x is None else ("%.*f%%" % (digits, 100 * x))


def markdown(result: Result, stages: Mapping[str, Any]) -> str:
    """One scene's Markdown: its reference and noise floor, the methods' table, the path tracer's
    crossings, the progressive runs, spp against spp, where the error lies (edges), the crops and
    the seconds."""
    s, ref = result["scene"], result["reference"]
    made = result["made"]
    out = ["Its batch ran on %s on %s (Embree kernels: %s)." % (made["date"], made["cpu"], made["embree"])]
    below = ref["runs_at_floor"]
    if ref["sparse"]:
        out.append("Every method renders the whole %dx%d image; the reference is sparse (docs/DESIGN.md section 15): "
                   "%s pixels, one in each cell of a near-square grid, and each error is measured on them, with "
                   "its standard error over that sample (±)." % (ref["width"], ref["height"],
                                                                  f"{ref['pixels_sampled']:,}"))
    out.append("Reference: the mean of two `--method path --max-bounces 1%s --spp %s` halves (seeds 11 and 12), "
               "%s spp, %dx%d, %s s and %s s; its noise, relative RMSE(twin, ref)/2 over %s pixels: **%s**. "
               "Errors under ten times it (**%s**) cannot be told apart from that noise: %s, so the smallest "
               "error plotted is %s and the noise 1/%.1f of it." %
               (" --pixels %d --pixel-seed 5" % ref["pixels_sampled"] if ref["sparse"] else "",
                f"{ref['half_spp']:,}", f"{ref['spp']:,}", ref["width"], ref["height"], "%.0f" % ref["seconds"],
                "%.0f" % ref["twin_seconds"], f"{ref['pixels_compared']:,}", pct(ref["noise"], 3), pct(ref["floor"]),
                "no run measured under it" if not below else "the runs under it (" +
                ", ".join("%d of %s" % (n, label) for label, n in below.items()) +
                ") count as reaching it and are drawn on it (▼)", pct(ref["smallest_error_plotted"]),
                ref["smallest_error_plotted"] / ref["noise"]))
    out.append("")
    flip = any("best_hdr_flip" in m for m in result["methods"])  # analyse(hdr_flip=True)
    times = " | ".join("time to %s" % pct(t, 0) for t in TARGETS)
    out.append("| method | runs | best error (settings, seconds) | %s | best error vs full render |" % times +
               (" HDR-FLIP of the best error's run |" if flip else ""))
    out.append("| --- | ---: | --- |%s ---: |" % (" ---: |" * len(TARGETS)) + (" ---: |" if flip else ""))
    for m in result["methods"]:
        cells = []
        for target in TARGETS:
            key = target_key(target)
            if target < ref["floor"]:
                cells.append("under 10× the reference's noise")
            elif m[key] is None:
                extra = m.get(key + "_extrapolated")
                cells.append("not reached" + (" (≈ %s s at 1/√t)" % fmt_s(extra) if extra else ""))
            else:
                cells.append("%s%s s (%s)" % ("≤ " if m[key + "_how"] else "", fmt_s(m[key]), m[key + "_settings"]))
        se = " ± %.2f" % (100 * m["best_error_se"]) if m.get("best_error_se") is not None else ""
        out.append("| %s | %d | %s%s%s (%s, %s s) | %s | %s |" %
                   (m["method"], m["runs"], "≤ " if m["best_error"] <= ref["floor"] else "", pct(m["best_error"]), se,
                    m["best_settings"], fmt_s(m["best_seconds"]), " | ".join(cells), pct(m["best_error_vs_full"])) +
                   (" %s |" % ("" if m["best_hdr_flip"] is None else "%.4f" % m["best_hdr_flip"]) if flip else ""))
    out.append("")
    shown = [c for c in result["crossings"] if "path tracer" in (c["faster_after"], c["slower_after"])]
    if shown:
        out.append("Where the path tracer's curve and another's cross (log-log between the frontiers' points; "
                   "every crossing of every pair is in crossings.csv):")
        out.append("")
        out.append("| seconds | error | from there on faster | overtaken |")
        out.append("| ---: | ---: | --- | --- |")
        for c in shown:
            out.append("| %s | %s | %s | %s |" % (fmt_s(c["seconds"]), pct(c["error"]), c["faster_after"],
                                                 c["slower_after"]))
    else:
        out.append("The path tracer's curve crosses no other (crossings.csv has every pair's).")
    out.append("")
    if result["progressive"]:
        runs = ["%s `%s`, %d passes of %s to %s s, %s%s after the first and %s%s after the last (its relative "
                "standard error %s)" % (p["method"], p["run"], p["passes"], fmt_s(p["seconds_per_pass_min"]),
                                        fmt_s(p["seconds_per_pass_max"]), "≤ " if p["first_at_floor"] else "",
                                        pct(p["first_error"]), "≤ " if p["last_at_floor"] else "", pct(p["last_error"]),
                                        pct(p["relative_standard_error"])) for p in result["progressive"]]
        out.append("Progressive runs (`--passes K`: K independent VPL sets averaged, a point after each pass, "
                   "dotted; each pass's error before the last is the report's against one half of the reference "
                   "less that half's noise; every pass in %s_passes.csv): %s." % (s, "; ".join(runs)))
        out.append("")
    if result["spp"]:
        out.append("Gather points a pixel: the pixel centre (spp 1) against 4 and 16 jittered ones (each method's "
                   "frontier over its runs of one spp; spp 16 on fewer VPL sets than 1 and 4):")
        out.append("")
        out.append("| method | spp | best error (settings) | %s |" % times)
        out.append("| --- | ---: | --- |%s" % (" ---: |" * len(TARGETS)))
    for r in result["spp"]:
        cells = ["under 10× the noise" if t < ref["floor"] else fmt_s(r[target_key(t)]) or "not reached"
                 for t in TARGETS]
        out.append("| %s | %d | %s%s (%s) | %s |" % (r["method"], r["spp"], "≤ " if r["best_error"] <= ref["floor"] else "",
                                                   pct(r["best_error"]), r["best_settings"], " | ".join(cells)))
    if result["spp"]:
        out.append("")
    edges = result.get("edges")
    if edges:
        out.append("Where the error lies: %s of the %s pixels compared are at an edge of the reference (a "
                   "4-neighbour more than 30%% brighter or darker, or next to a pixel left out):" %
                   (f"{edges['edge_pixels']:,}", f"{edges['pixels_compared']:,}"))
        out.append("")
        out.append("| run | settings | relative RMSE (as measured, no floor) | share of the squared error at edges | without the edge pixels |")
        out.append("| --- | --- | ---: | ---: | ---: |")
        for run_id, e in edges["runs"].items():
            out.append("| `%s` | %s | %s | %.0f%% | %s |" % (run_id, e["settings"], pct(e["relative_rmse"]),
                                                           100 * e["edge_share"], pct(e["relative_rmse_without_edges"])))
        out.append("")
    out.append("Crops at about %s s (each method's frontier run nearest it): %s." %
               (fmt_s(result["crop_time"]), "; ".join("%s `%s` %s s, %s%s" % (
                   c["method"], c["run"], fmt_s(c["seconds"]), "≤ " if c["error"] <= ref["floor"] else "",
                   pct(c["error"], 1)) for c in result["crops"])))
    out.append("")
    st = stages.get(s, {})
    parts = ["%s %.0f s wall (%.0f s CPU, load average %.1f at its end)" % (k, v["wall"], v["cpu"], v["load_average"])
             for k, v in sorted(st.items())]
    groups = ", ".join("%s %.0f s" % (k, v) for k, v in result["render_seconds_by_group"].items())
    out.append("Time: %s. Inside the batch (the runs' `total` seconds): %s." % ("; ".join(parts) or "?", groups))
    return "\n".join(out)


def path_time(path: Mapping[str, Any] | None, key: str) -> tuple[float | None, bool]:
    """The path tracer's seconds to a target (key t_Npct of its methods entry, or None without one):
    (seconds, True where extrapolated at 1/sqrt(t) past its sweep) or (None, False)."""
    if path and path.get(key) is not None:
        return path[key], False
    if path and path.get(key + "_extrapolated"):
        return path[key + "_extrapolated"], True
    return None, False


def verdict(result: Result) -> str:
    """What follows from the numbers, target by target: which method gets there first, and the path
    tracer's time beside it (extrapolated at 1/sqrt(t) where its sweep stops short); "at the fastest
    run" marks a time that is only an upper bound."""
    m = {e["method"]: e for e in result["methods"]}
    path = m.get("path tracer")
    vpl = [e for e in result["methods"] if not e["method"].startswith("path tracer")]  # and its --edge-spp run
    words = []
    floor = result["reference"]["floor"]
    for target in TARGETS:
        key = target_key(target)
        if target < floor:
            words.append("%d%%: not decided, under 10× the reference's noise (%s)" % (round(100 * target), pct(floor)))
            continue
        reached = sorted((e for e in vpl if e[key] is not None), key=lambda e: e[key])
        p_value, extrapolated = path_time(path, key)
        p_text = ("not within its sweep" if p_value is None else
                  "not within its sweep (≈ %s s at 1/√t)" % fmt_s(p_value) if extrapolated else "in %s s" % fmt_s(p_value))
        if not reached:
            best = min(vpl, key=lambda e: e["best_error"] or math.inf)
            words.append("%d%%: no VPL method (best %s, %s); the path tracer %s" %
                         (round(100 * target), pct(best["best_error"]), best["method"], p_text))
            continue
        first = reached[0]
        upper = " or less (its fastest run)" if first[key + "_how"] else ""
        ratio = ""
        if p_value is not None:
            ratio = (" — %.1f× sooner" % (p_value / first[key]) if first[key] < p_value else
                     " — the path tracer %.1f× sooner" % (first[key] / p_value))
        words.append("%d%%: %s in %s s%s, the path tracer %s%s" %
                     (round(100 * target), first["method"], fmt_s(first[key]), upper, p_text, ratio))
    return "; ".join(words) + "."


def verdict_table(results: Sequence[Result]) -> str:
    """One row a scene: the reference's noise and floor, and for each of VERDICT_TARGETS the method
    there first (any method, the path tracer's --edge-spp run and progressive runs too) beside the
    path tracer's time."""
    out = ["| scene | size | reference noise (10×: the floor) | %s |" %
           " | ".join("%s: %s" % (pct(t, 0), what) for t in VERDICT_TARGETS for what in ("first there", "path tracer")),
           "| --- | --- | ---: |%s" % (" --- | ---: |" * len(VERDICT_TARGETS))]
    for r in results:
        ref, cells = r["reference"], []
        m = {e["method"]: e for e in r["methods"]}
        for target in VERDICT_TARGETS:
            key = target_key(target)
            if target < ref["floor"]:
                cells += ["undecided: under the floor", ""]
                continue
            reached = sorted((e for e in r["methods"] if e[key] is not None), key=lambda e: e[key])
            first = ("**%s**, %s%s s" % (reached[0]["method"], "≤ " if reached[0][key + "_how"] else "",
                                         fmt_s(reached[0][key])) if reached else "none in the sweep")
            p, extrapolated = path_time(m.get("path tracer"), key)
            cells += [first, "" if p is None else ("≈ %s s (1/√t)" if extrapolated else "%s s") % fmt_s(p)]
        out.append("| %s | %dx%d | %s (%s) | %s |" % (SCENES[r["scene"]]["title"], ref["width"], ref["height"],
                                                      pct(ref["noise"], 3), pct(ref["floor"]), " | ".join(cells)))
    return "\n".join(out)


def write_summaries(layout: Layout, results: Sequence[Result], stages: Mapping[str, Any],
                    scaling_rows: Sequence[Mapping[str, Any]] | None = None) -> None:
    """summary.csv, crossings.csv, spp.csv, summary.json and summary.md of analyse_scene()'s results,
    and the doc's blocks (DOC_BLOCKS, where the doc has them): the verdicts, and scaling()'s table
    where its rows are given."""
    rows = [m for r in results for m in r["methods"]]
    keys = (["scene", "method", "runs", "best_error", "best_seconds", "best_settings", "fastest_seconds",
             "fastest_error"] +
            [target_key(t) + suffix for t in TARGETS for suffix in ("", "_how", "_settings", "_extrapolated")] +
            ["best_error_vs_full"])
    if any("best_hdr_flip" in m for m in rows):
        keys.append("best_hdr_flip")
    docs = layout.docs
    write_csv(os.path.join(docs, "summary.csv"), keys, rows)
    write_csv(os.path.join(docs, "crossings.csv"), ["scene", "seconds", "error", "faster_after", "slower_after"],
              [c for r in results for c in r["crossings"]])
    write_csv(os.path.join(docs, "spp.csv"), ["scene", "method", "spp", "best_error", "best_settings"] +
              [target_key(t) for t in TARGETS], [s for r in results for s in r["spp"]])
    for r in results:
        r["verdict"] = verdict(r)
    write_text(os.path.join(docs, "summary.json"), json.dumps({"scenes": results, "stages": stages}, indent=1) + "\n")
    md = []
    for r in results:
        md.append("## %s\n\n%s\n\n%s\n" % (SCENES[r["scene"]]["title"], markdown(r, stages), "Verdict from the "
                                          "numbers: " + r["verdict"]))
    md.append(stage_table(stages))
    write_text(os.path.join(docs, "summary.md"), "\n".join(md))
    if os.path.exists(layout.doc):  # the doc links summary.md for the rest
        with open(layout.doc) as f:
            doc = f.read()
        doc = replace_block(doc, layout.block("verdicts"), verdict_table(results))
        if scaling_rows:
            doc = replace_block(doc, layout.block(SCALING), scaling_markdown(scaling_rows))
        write_text(layout.doc, doc)


def stage_table(stages: Mapping[str, Any]) -> str:
    """The stages' wall and CPU seconds (Layout.read_stages()) as a Markdown table, with their total."""
    out = ["| scene | stage | wall seconds | CPU seconds | cores busy | load average at its end |",
           "| --- | --- | ---: | ---: | ---: | ---: |"]
    total_wall = total_cpu = 0.0
    for scene in list(SCENES) + [SCALING]:
        for stage, v in sorted(stages.get(scene, {}).items()):
            out.append("| %s | %s | %.0f | %.0f | %.2f | %.1f |" % (scene, stage if stage == "batch" else
                                                                   stage + " (in the analysis)", v["wall"], v["cpu"],
                                                                   v["cpu"] / v["wall"] if v["wall"] else 0.0,
                                                                   v["load_average"]))
            if stage == "batch":
                total_wall += v["wall"]
                total_cpu += v["cpu"]
    for stage, v in sorted(stages.get("all", {}).items()):
        out.append("| all | %s | %.0f | %.0f | %.2f | %.1f |" % (stage, v["wall"], v["cpu"],
                                                                v["cpu"] / v["wall"] if v["wall"] else 0.0,
                                                                v["load_average"]))
        total_wall += v["wall"]
        total_cpu += v["cpu"]
    out.append("| **total** | | **%.0f** | **%.0f** | | |" % (total_wall, total_cpu))
    return "\n".join(out)


def scaling_markdown(rows: Sequence[Mapping[str, Any]]) -> str:
    """scaling()'s rows as a Markdown table: seconds at each size and k."""
    sizes = sorted({p for r in rows for p in r["pixels"]})
    out = ["| method | settings | %s | k (seconds ~ pixels^k) |" % " | ".join("%d² s" % round(math.sqrt(p)) for p in sizes),
           "| --- | --- |%s ---: |" % (" ---: |" * len(sizes))]
    for r in rows:
        out.append("| %s | %s | %s | %.2f |" % (r["method"], r["settings"], " | ".join(
            fmt_s(r["seconds"].get(p)) for p in sizes), r["exponent"]))
    return "\n".join(out)
