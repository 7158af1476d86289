"""The metrics of the analysis: every relative RMSE is mrcs.compare's (the C++ one, docs/DESIGN.md
section 5); here only HDR-FLIP (flip-evaluator) beside it, and the errors of EXR files, cached
where a study's analysis measures many."""
from __future__ import annotations

import json
import os
from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np

from .io import Layers, mean_exr, read_exr, read_json, write_text


def hdr_flip(test: np.ndarray, reference: np.ndarray) -> float:
    """The mean HDR-FLIP error (flip-evaluator) of test against reference, H x W x 3 linear arrays."""
    return hdr_flip_map(test, reference)[1]


def hdr_flip_map(test: np.ndarray, reference: np.ndarray) -> tuple[np.ndarray, float]:
    """HDR-FLIP (flip-evaluator) of test against reference (H x W x 3 linear arrays, negative values
    clamped to 0): the per-pixel error map (H x W float32, 0 to 1) and its mean."""
    import flip_evaluator

    clean = [np.ascontiguousarray(np.maximum(x, 0.0), dtype=np.float32) for x in (reference, test)]
    error, mean, _ = flip_evaluator.evaluate(clean[0], clean[1], "HDR", applyMagma=False)
    return np.asarray(error, dtype=np.float32).reshape(test.shape[:2]), float(mean)


def errors(test_exr: str | os.PathLike, reference_exr: str | os.PathLike) -> dict[str, Any]:
    """mrcs.compare()'s keys for two EXRs (the reference's emission layer leaves out the pixels
    that see an emitter), and HDR-FLIP over the whole images beside them."""
    return layer_errors(read_exr(test_exr), read_exr(reference_exr))


def layer_errors(test: Layers, reference: Layers, flip: bool = True) -> dict[str, Any]:
    """errors() of two EXRs' read_exr() layers; HDR-FLIP only with flip. Against a sparse reference
    (a `sampled` layer) over its sampled pixels, with their standard errors (mrcs.compare)."""
    from .. import compare

    result = compare(test["RGB"], reference["RGB"], reference.get("emission"), sampled=reference.get("sampled"))
    if flip:
        result["hdr_flip"] = hdr_flip(test["RGB"], reference["RGB"])
    return result


def run_flips(rows: Iterable[Mapping[str, str]], folder: str | os.PathLike,
              known: Mapping[str, float] | None = None) -> dict[str, float]:
    """{id: HDR-FLIP against its reference run} of the study's runs that have a reference, from their
    EXRs in folder (the study's output); those in `known` ({id: FLIP}) are taken from there."""
    known = known or {}
    images: dict[str, np.ndarray] = {}

    def image(run_id):
        if run_id not in images:
            images[run_id] = read_exr(os.path.join(folder, run_id + ".exr"))["RGB"]
        return images[run_id]

    return {r["id"]: known[r["id"]] if r["id"] in known else hdr_flip(image(r["id"]), image(r["reference"]))
            for r in rows if r.get("reference")}


def cached_compares(cache_path: str, pairs: Iterable[tuple[str, str, tuple[str, ...]]],
                    flip: bool) -> tuple[dict[str, dict[str, Any]], int]:
    """relative RMSE and pixels compared (and with flip HDR-FLIP) of each (key, test EXR, reference
    EXRs) against the mean of its reference EXRs, by mrcs.compare, kept in cache_path and redone only
    when a file changed; returns ({key: entry}, compares run). Against a sparse reference the entry
    has the relative RMSE's standard error over the pixel sample too."""
    cache = read_json(cache_path) if os.path.exists(cache_path) else {}
    references = {}  # each reference read once
    done, out = 0, {}
    for key, test, reference in pairs:
        stamp = [os.path.basename(p) for p in reference] + [os.path.getmtime(p) for p in (test, *reference)]
        entry = cache.get(key)
        if not entry or entry["stamp"] != stamp or (flip and "hdr_flip" not in entry):
            if reference not in references:
                references[reference] = mean_exr(reference)
            result = layer_errors(read_exr(test), references[reference], flip)
            entry = {"stamp": stamp, "relative_rmse": result["relative_rmse"],
                     "pixels_compared": result["pixels_compared"]}
            if "relative_rmse_se" in result:  # a sparse reference
                entry["relative_rmse_se"] = result["relative_rmse_se"]
            if flip:
                entry["hdr_flip"] = result["hdr_flip"]
            cache[key] = entry
            done += 1
        out[key] = entry
    write_text(cache_path, json.dumps(cache, indent=1, sort_keys=True) + "\n")
    return out, done
