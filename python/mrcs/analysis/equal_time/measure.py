"""The equal-time analysis proper: each run's error against the merged reference and against the
full render of its VPLs, where the error lies (edges), the methods' frontiers, times to the targets
and crossings, the figures, and how the seconds grow with the image (scaling)."""
from __future__ import annotations

import itertools
import json
import math
import os
import time
from collections import Counter
from collections.abc import Collection, Sequence
from typing import Any

import numpy as np

from ... import compare
from ..curves import crossings, frontier, time_to
from ..io import mean_exr, read_exr, read_json, write_csv, write_text
from ..metrics import cached_compares
from ..plots import crop_figure, equal_time_figure, scaling_figure
from ..results import EDGE_SUFFIX, PASSES_SUFFIX, Registry, ReportError, Run, label_of
from .study import (METHODS, SCALING, SCALING_SCENE, SCENES, TARGETS, Layout, Stopwatch, load_study, record_stage,
                    target_key)
from .tables import Result, fmt_s, passes_csv, points_csv, progressive_rows, write_summaries


def compare_with_reference(runs: Sequence[Run], folder: str, reference: tuple[str, ...], flip: bool) -> int:
    """Each run's error against the merged reference (the batch measured it against one half);
    returns the compares run (the others were cached)."""
    entries, done = cached_compares(os.path.join(folder, "vs_reference.json"),
                                    [(r.id, r.exr, reference) for r in runs], flip)
    for r in runs:
        r.error, r.pixels = entries[r.id]["relative_rmse"], entries[r.id]["pixels_compared"]
        r.error_se = entries[r.id].get("relative_rmse_se")
        r.hdr_flip = entries[r.id].get("hdr_flip")
    return done


def compare_with_full(runs: Sequence[Run], folder: str) -> int:
    """Each MRCS and random run against the full render of its VPLs and gather points; returns the
    compares run."""
    fulls = {r.full_key(): r for r in runs if r.method == "full"}
    pairs = {r.id: fulls[r.full_key()] for r in runs if r.vpl_method and r.method != "full" and r.full_key() in fulls}
    entries, done = cached_compares(os.path.join(folder, "vs_full.json"),
                                    [(r.id, r.exr, (pairs[r.id].exr,)) for r in runs if r.id in pairs], False)
    for r in runs:
        if r.id in pairs:
            r.full_id, r.error_full = pairs[r.id].id, entries[r.id]["relative_rmse"]
    return done


def pass_points(run: Run, twin_error: float) -> list[Run]:
    """A progressive run's curve: a point after each of its passes (Run.after_pass()), the run itself
    the last. Its seconds after pass k are its charged seconds in proportion to its passes' own
    seconds up to k; its error compare_with_reference()'s after the last pass, and before it the
    report's per-pass error against `ref` less the noise of that half (twin_error:
    relative_rmse(twin, ref)), settled (below)."""
    if run.reference not in ("ref", "ref-twin"):
        raise ReportError("%s: a progressive run's passes are measured against one half of the reference; "
                          "its reference is %r, not ref" % (run.report_path, run.reference))
    if not all(p.get("error") for p in run.per_pass):
        raise ReportError("%s: a progressive run without its passes' errors; give it a reference" % run.report_path)
    total = sum(p["seconds"] for p in run.per_pass)
    up_to = itertools.accumulate(p["seconds"] for p in run.per_pass)
    points = []
    for k, (stats, seconds_so_far) in enumerate(zip(run.per_pass[:-1], up_to), start=1):
        # Against one half, whose noise n_half adds to the error e against the merged reference's
        # expectation: e_half² = e² + n_half², n_half² = twin²/2 (twin − ref holds two halves' noise).
        # The merged reference's noise, twin/2, adds twin²/4 instead: e_merged² = e_half² − twin²/4.
        e_half = stats["error"]["relative_rmse"]
        points.append(run.after_pass(k, run.seconds * seconds_so_far / total,
                                     math.sqrt(max(e_half ** 2 - twin_error ** 2 / 4, 0.0))))
    curve = points + [run]
    # A pass can bring, at a few pixels, the energy the passes before it missed (the per-pass estimate
    # is heavy-tailed): the error dips, then climbs back as later passes dilute it. The curve is read
    # settled: a point's error is the largest of its pass's and every later pass's (its own kept as
    # pass_error), so that a target counts as reached once the run stays under it.
    worst = 0.0
    for p in reversed(curve):
        p.pass_error = p.error
        worst = p.error = max(worst, p.error)
    return curve


# ---------------------------------------------------------------------------------------------
# Where the error lies: edges


def edge_analysis(runs: Sequence[Run], folder: str, reference: tuple[str, ...]) -> dict[str, Any]:
    """For each full render and the path tracer's slowest run: the share of its squared error on the
    pixels at an edge of the reference (a 4-neighbour more than 30% brighter or darker, or next to a
    pixel left out as emission), and its relative RMSE without them (mrcs.compare over those pixels)."""
    cache_path = os.path.join(folder, "edges.json")
    cache = read_json(cache_path) if os.path.exists(cache_path) else {}
    layers = mean_exr(reference)
    ref, emission = layers["RGB"], layers["emission"]
    compared = emission.sum(axis=2) == 0
    lum = ref.sum(axis=2, dtype=np.float64)
    edge = np.zeros_like(compared)
    for axis in (0, 1):
        for shift in (1, -1):
            neighbour = np.roll(lum, shift, axis=axis)
            left_out = np.roll(~compared, shift, axis=axis)
            valid = np.ones_like(compared)
            if axis == 0:
                valid[0 if shift == 1 else -1, :] = False
            else:
                valid[:, 0 if shift == 1 else -1] = False
            edge |= valid & ((np.abs(neighbour - lum) > 0.3 * np.maximum(lum, 1e-9)) | left_out)
    edge &= compared
    inner = compared & ~edge
    # A set's squared error is its relative RMSE squared times the reference's energy there.
    energy = (ref.astype(np.float64) ** 2).sum(axis=2)
    paths = sorted((r for r in runs if r.method == "path" and r.id not in ("ref", "ref-twin")), key=lambda r: r.spp)
    chosen = [r for r in runs if r.method == "full"] + paths[-1:]
    out = {"edge_pixels": int(edge.sum()), "pixels_compared": int(compared.sum()), "runs": {}}
    for r in chosen:
        stamp = [os.path.getmtime(p) for p in (r.exr, *reference)]
        entry = cache.get(r.id)
        if not entry or entry["stamp"] != stamp:
            test = read_exr(r.exr)["RGB"]
            whole, at_edges, without_edges = (compare(test, ref, emission, pixels=p)["relative_rmse"]
                                              for p in (compared, edge, inner))
            entry = {"stamp": stamp, "relative_rmse": whole,
                     "edge_share": at_edges ** 2 * energy[edge].sum() / (whole ** 2 * energy[compared].sum()),
                     "relative_rmse_without_edges": without_edges}
            cache[r.id] = entry
        out["runs"][r.id] = dict({k: v for k, v in entry.items() if k != "stamp"}, label=r.label(),
                                 settings=r.settings())
    write_text(cache_path, json.dumps(cache, indent=1, sort_keys=True) + "\n")
    return out



def target_times(front: Sequence[Any], extrapolate: bool) -> dict[str, Any]:
    """Where a frontier first reaches each of TARGETS: under target_key(target) its seconds (None
    where never), + "_how" and "_settings" (the run there); with extrapolate (the path tracer, whose
    error falls as 1/sqrt(seconds): it is unbiased) + "_extrapolated" where its runs stop short."""
    out = {}
    for target in TARGETS:
        t, r, how = time_to(front, target)
        key = target_key(target)
        out[key] = t
        out[key + "_how"] = "not reached" if t is None else ("at the fastest run" if how == "<=" else "")
        out[key + "_settings"] = r.settings() if r else ""
        if t is None and extrapolate and front:
            out[key + "_extrapolated"] = front[-1].seconds * (front[-1].error / target) ** 2
    return out


def analyse_scene(layout: Layout, scene: str, methods: Registry, flip: bool) -> Result | None:
    """One scene's analysis: the compares, the noise floor, each method's frontier and times to the
    targets, spp against spp, crossings, the figures, the points CSV and the edges; None before
    its batch has run to the end."""
    runs, folder = load_study(layout, scene, methods)
    if not runs:
        print("%s: no results yet (run the batch first)" % scene)
        return None
    by_id = {r.id: r for r in runs}
    ref_run, twin = by_id.get("ref"), by_id.get("ref-twin")
    swept = [r for r in runs if r.id not in ("ref", "ref-twin")]
    if ref_run is None or twin is None or twin.error is None or not swept:
        print("%s: only the references so far (run the batch to the end)" % scene)
        return None
    sparse = "pixels" in ref_run.params
    flip = flip and not sparse  # HDR-FLIP is an image metric: it needs the whole reference
    watch = Stopwatch()
    reference = (ref_run.exr, twin.exr)  # the converged reference: the mean of its halves
    compared = compare_with_reference(swept, folder, reference, flip) + compare_with_full(runs, folder)
    wall, cpu = watch.seconds()
    if compared:  # a rerun over cached compares keeps the stage time of the run that made them
        record_stage(layout, scene, "compares", wall, cpu)
    # The merged reference's noise from the difference of its halves: (ref - twin) / 2.
    noise = twin.error / 2
    floor = 10 * noise
    ref = {"id": "ref", "spp": 2 * ref_run.spp, "half_spp": ref_run.spp, "width": ref_run.report["width"],
           "height": ref_run.report["height"], "seconds": ref_run.timings["total"],
           "twin_seconds": twin.timings["total"], "noise": noise, "floor": floor, "pixels_compared": twin.pixels,
           "compares_run": compared, "sparse": sparse, "pixels_sampled": ref_run.params.get("pixels")}
    # Each progressive run is a curve of its own: a point after each pass (the run itself the last).
    curves = [pass_points(r, twin.error) for r in swept if r.progressive]
    points = [r for r in swept if not r.progressive] + [p for c in curves for p in c]
    # An error under ten times the reference's noise cannot be told apart from that noise: such a point
    # counts as reaching the floor, no lower (its measured error is kept as measured_error).
    below = {}
    for r in points:
        r.measured_error = r.error
        r.at_floor = r.error is not None and r.error < floor
        if r.at_floor:
            below[r.label()] = below.get(r.label(), 0) + 1
            r.error = floor
    ref["runs_at_floor"] = below
    ref["smallest_error_plotted"] = min(r.error for r in points if r.error is not None)
    by_label = {}
    for r in points:
        by_label.setdefault(r.label(), []).append(r)
    runs_by_label = Counter(r.label() for r in swept)
    # Each method beside its --edge-spp and progressive runs.
    ordered = [m + edge + passes for m in METHODS for edge in ("", EDGE_SUFFIX) for passes in ("", PASSES_SUFFIX)]
    labels = [l for l in ordered if l in by_label] + sorted(l for l in by_label if l not in ordered)
    fronts = {l: frontier(by_label[l]) for l in labels}
    for f in fronts.values():
        for r in f:
            r.frontier = True

    # Per method: best error, the time to each target.
    methods = []
    for label in labels:
        f = fronts[label]
        entry = {"scene": scene, "method": label, "runs": runs_by_label[label],
                 "best_error": f[-1].error if f else None, "best_error_se": f[-1].error_se if f else None,
                 "best_seconds": f[-1].seconds if f else None,
                 "best_settings": f[-1].settings() if f else "",
                 "fastest_seconds": f[0].seconds if f else None, "fastest_error": f[0].error if f else None}
        entry.update(target_times(f, extrapolate=label == "path tracer"))
        companion = [r.error_full for r in f if r.error_full is not None]
        entry["best_error_vs_full"] = min(companion) if companion else None
        if flip:
            entry["best_hdr_flip"] = f[-1].hdr_flip if f else None
        methods.append(entry)

    # spp 1 against 4 for the VPL methods: each method's frontier per spp.
    spp_rows = []
    for label in labels:
        if by_label[label][0].method == "path" or len({r.spp for r in by_label[label]}) < 2:
            continue
        for spp in sorted({r.spp for r in by_label[label]}):
            f = frontier([r for r in by_label[label] if r.spp == spp])
            row = {"scene": scene, "method": label, "spp": spp, "best_error": f[-1].error if f else None,
                   "best_settings": f[-1].settings() if f else ""}
            for target in TARGETS:
                row[target_key(target)] = time_to(f, target)[0]
            spp_rows.append(row)

    # Crossings: where one method's frontier overtakes another's.
    cross = []
    for i, a in enumerate(labels):
        for b in labels[i + 1:]:
            for t, e, lower in crossings(fronts[a], fronts[b]):
                winner, loser = (a, b) if lower == "a" else (b, a)
                cross.append({"scene": scene, "faster_after": winner, "slower_after": loser, "seconds": t,
                              "error": e})
    cross.sort(key=lambda c: c["seconds"])

    # The crops: each method's frontier run nearest (log) a time every method covers.
    main_labels = [l for l in labels if fronts[l]]
    lo = max(math.log(fronts[l][0].seconds) for l in main_labels)
    hi = min(math.log(fronts[l][-1].seconds) for l in main_labels)
    if lo > hi:  # no common time: the middle of the path tracer's range
        p = fronts.get("path tracer") or fronts[main_labels[0]]
        lo, hi = math.log(p[0].seconds), math.log(p[-1].seconds)
    crop_time = math.exp((lo + hi) / 2)
    picks = [(l, min(fronts[l], key=lambda r: abs(math.log(r.seconds) - math.log(crop_time)))) for l in main_labels
             if l in METHODS]

    os.makedirs(layout.docs, exist_ok=True)
    equal_time_figure(SCENES[scene]["title"], labels, fronts, by_label, ref, TARGETS,
                      os.path.join(layout.docs, "%s_error_vs_time.png" % scene))
    # The path tracer's run of the most samples: the crops' first panel where the reference is sparse,
    # and on the scene's page.
    slowest = max(by_label["path tracer"], key=lambda r: (r.spp, r.edge_spp))
    if sparse:
        first = ("path tracer (the reference is sparse)", "%s, %s s" % (slowest.settings(), fmt_s(slowest.seconds)), slowest)
    else:
        first = ("converged reference", "its first half: %s spp path" % f"{ref_run.spp:,}", ref_run)
    crop_figure(SCENES[scene]["crop"], picks, first, os.path.join(layout.docs, "%s_crops.png" % scene))
    points_csv(swept, os.path.join(layout.docs, "%s_points.csv" % scene), flip, sparse)
    if curves:
        passes_csv(curves, os.path.join(layout.docs, "%s_passes.csv" % scene))

    # Which pixels are edges needs the whole reference.
    edges = None if sparse else edge_analysis(runs, folder, reference)

    # The scene's page (scripts/equal_time.py report) shows the crops' runs, the path tracer's slowest
    # and the progressive run of the lowest error: every method at about equal time, and the closest each gets.
    closest = min(curves, key=lambda c: c[-1].error)[-1:] if curves else []
    shown = list(dict.fromkeys([r.id for _, r in picks] + [slowest.id] + [r.id for r in closest]))
    page = {"runs": shown, "why": "each method's run nearest %s s (the crops'), the path tracer's slowest%s" %
            (fmt_s(crop_time), " and the progressive run of the lowest error" if closest else "")}

    timing = {"references": sum(r.timings["total"] for r in runs if r.id in ("ref", "ref-twin"))}
    for r in swept:
        group = "sweep: " + label_of(r.method)
        timing[group] = timing.get(group, 0.0) + r.timings["total"]
    return {"scene": scene, "made": made_on(ref_run), "reference": ref, "methods": methods, "spp": spp_rows,
            "crossings": cross, "progressive": progressive_rows(curves), "edges": edges,
            "crop_time": crop_time, "page": page,
            "crops": [{"method": l, "run": r.id, "seconds": r.seconds, "error": r.error} for l, r in picks],
            "render_seconds_by_group": timing}


def made_on(ref_run: Run) -> dict[str, Any]:
    """Where and when a scene's batch ran: the day its reference was written, the CPU and Embree
    kernels its report names. A scene kept from an earlier analysis (kept_results()) shows it."""
    embree = ref_run.report.get("embree", {})
    kernels = embree.get("config") or "%s-wide, as Embree chose" % embree.get("native_width", "?")
    return {"date": time.strftime("%Y-%m-%d", time.gmtime(os.path.getmtime(ref_run.report_path))),
            "cpu": ref_run.report.get("cpu", "unknown"), "embree": kernels}


def kept_results(layout: Layout, fresh: Collection[str]) -> tuple[list[Result], dict[str, Any]]:
    """The results and stage seconds, in the committed summary.json, of the scenes not analysed now
    (none of their outputs on this machine): a study too long for one sitting is run scene by
    scene, each scene's batch whole on one machine. Results of an analysis older than made_on()
    are not kept: their runs are not the study's present ones."""
    path = os.path.join(layout.docs, "summary.json")
    if not os.path.exists(path):
        return [], {}
    summary = read_json(path)
    kept = [r for r in summary["scenes"] if r["scene"] not in fresh and "made" in r]
    for r in kept:
        made = r["made"]
        print("%s: kept from summary.json (its batch ran on %s, %s; its outputs are not here)"
              % (r["scene"], made["date"], made["cpu"]))
    names = {r["scene"] for r in kept}
    return kept, {s: v for s, v in summary.get("stages", {}).items() if s in names}


def scaling(layout: Layout, methods: Registry) -> list[dict[str, Any]] | None:
    """Each scaling run's render seconds at its sizes (from the scaling study, 256 and 1024 pixels square,
    and the same run of the Cornell box's study, 512) and k of seconds ~ pixels^k fitted log-log;
    writes scaling.csv and scaling.png, returns the rows (None before both studies have run)."""
    small_large, _ = load_study(layout, SCALING, methods)
    middle, _ = load_study(layout, SCALING_SCENE, methods)
    if not small_large or not middle:
        return None
    by_id = {r.id: r for r in middle}
    rows = {}
    for r in small_large:
        base = r.id.rsplit("-w", 1)[0]
        if base not in by_id:
            continue
        row = rows.setdefault(base, {"run": base, "method": r.label(), "settings": by_id[base].settings(),
                                      "seconds": {by_id[base].report["width"] * by_id[base].report["height"]:
                                                  by_id[base].seconds}})
        row["seconds"][r.report["width"] * r.report["height"]] = r.seconds
    out = []
    for row in rows.values():
        pixels = sorted(row["seconds"])
        x, y = np.log(pixels), np.log([row["seconds"][p] for p in pixels])
        row["exponent"] = float(np.polyfit(x, y, 1)[0])
        row["pixels"] = pixels
        out.append(row)
    out.sort(key=lambda r: METHODS.index(r["method"]) if r["method"] in METHODS else len(METHODS))
    write_csv(os.path.join(layout.docs, "scaling.csv"), ["run", "method", "settings", "pixels", "seconds", "exponent"],
              [dict(r, pixels=" ".join(map(str, r["pixels"])),
                    seconds=" ".join("%.4g" % r["seconds"][p] for p in r["pixels"])) for r in out])
    scaling_figure(out, os.path.join(layout.docs, "scaling.png"))
    return out


def analyse(layout: Layout, scenes: Collection[str] = SCENES, hdr_flip: bool = False) -> list[Result]:
    """The extra compares, the plots, the tables and the doc of the scenes' studies (those with results),
    the tables with the kept_results() of the others; returns analyse_scene()'s results."""
    methods = Registry()
    os.makedirs(layout.docs, exist_ok=True)
    watch = Stopwatch()
    results = [r for r in (analyse_scene(layout, s, methods, hdr_flip) for s in SCENES if s in scenes) if r]
    wall, cpu = watch.seconds()
    if any(r["reference"]["compares_run"] for r in results):
        record_stage(layout, "all", "analysis", wall, cpu)  # the compares, plots and edges; not the summaries' writing
    kept, kept_stages = kept_results(layout, {r["scene"] for r in results})
    everything = sorted(results + kept, key=lambda r: list(SCENES).index(r["scene"]))
    write_summaries(layout, everything, dict(kept_stages, **layout.read_stages()), scaling(layout, methods))
    return results
