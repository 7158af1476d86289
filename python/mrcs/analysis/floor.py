"""The floor taken apart (docs/DESIGN.md section 17, issue 25): where the full render's error against
the converged path tracer comes from, per scene, from studies/floor_SCENE.json.

The error is e² = relative_rmse² (mrcs.compare, against a sparse reference: the mean of `ref` and
`ref-twin`). A setting is rendered at K independent `--seed`s (ids SETTING-sN): its single renders
and the means of every subset of them are compared, and e²(k) = b² + c/k is fitted by least squares
over the subsets' sizes k: c is one VPL set's variance, b² what is left once passes average it away.
A component's share is the drop in b² from the baseline (`full`) to the setting that removes it or
pushes it to its limit (LIMITS); the variance's share is the baseline's c; the reference's own noise
is e²(twin, ref) / 4 (the twin against ref is twice one reference's noise, their mean half); the
residual is what the shares leave of the baseline's single-render e². Standard errors: a delete-one
jackknife over the seeds (the same seed left out of baseline and variant, which share their seeds)
and a delete-a-group jackknife over the reference's sampled pixels (GROUPS groups), added in
quadrature. Shares overlap where components interact: they are not forced to be disjoint.

A reference R other than `ref` (`ref-L0`: the direct light alone, max-bounces 0) has its own
baseline `full` + R[3:] (`full-L0`) and its own variants (`edge32-L0`, ...), decomposed alike: a
check of the depth's match and of where the direct light's own error comes from.
"""
from __future__ import annotations

import itertools
import os
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from .io import Layers, mean_exr, read_exr
from .results import setting_id

GROUPS = 8  # pixel groups of the jackknife over the reference's sample
# Each component: its name, and the test that picks, from the settings that differ from the baseline
# in one way ({flag: value}), the one that removes it or pushes it to its limit (the largest value).
LIMITS: list[tuple[str, str]] = [
    ("edges (--edge-spp)", "edge-spp"),
    ("the gather point's place in its pixel (--spp)", "spp"),
    ("emitters' discretisation (--area-samples)", "area-samples"),
    ("clamping (--bias-compensation)", "bias-compensation"),
    ("hemicube resolution (--hemicube)", "hemicube"),
    ("suns (--sun-grid)", "sun-grid"),
    ("sky suns (--env-lights)", "env-lights"),
    ("sky grid (--env-grid)", "env-grid"),
]
# A results.json row's keys that are not a setting's flags.
IGNORED = {"seed", "id", "reference"}


def fit_bias_variance(sizes: Sequence[float], e2: Sequence[float]) -> tuple[float, float]:
    """(b², c) of the least-squares fit e² = b² + c/k over the points (k, e²)."""
    x = 1.0 / np.asarray(sizes, dtype=float)
    a = np.stack([np.ones_like(x), x], axis=1)
    (b2, c), *_ = np.linalg.lstsq(a, np.asarray(e2, dtype=float), rcond=None)
    return float(b2), float(c)


def subset_fit(images: Sequence[np.ndarray], e2: Callable[[np.ndarray], float]) -> dict[str, float]:
    """The fit over K images: e² of every non-empty subset's mean (e2: image -> squared error),
    fitted as b² + c/k; `single` is the mean e² of the images alone."""
    sizes, errors, single = [], [], []
    for k in range(1, len(images) + 1):
        for subset in itertools.combinations(range(len(images)), k):
            err = e2(np.mean([images[i] for i in subset], axis=0))
            sizes.append(k)
            errors.append(err)
            if k == 1:
                single.append(err)
    if len(images) == 1:
        return {"single": single[0], "b2": float("nan"), "c": float("nan")}
    b2, c = fit_bias_variance(sizes, errors)
    return {"single": float(np.mean(single)), "b2": b2, "c": c}


class Setting:
    """One setting of a floor study: its flags and its K seeds' images."""

    def __init__(self, name: str, rows: Sequence[Mapping[str, Any]], folder: str) -> None:
        self.name = name
        self.reference = rows[0]["reference"]
        self.flags = {k: v for k, v in rows[0].items() if k not in IGNORED and not _is_output(k)}
        self.seeds = [int(r["seed"]) for r in rows]
        self.images = [read_exr(os.path.join(folder, r["id"] + ".exr"))["RGB"] for r in rows]


def _is_output(key: str) -> bool:
    return key.startswith(("time_", "mean_", "pixels_", "relative_", "relmse", "max_abs", "vpls", "shadow_"))


class Reference:
    """A sparse reference pair (`R`, `R-twin`): their mean, its sampled pixels and the pixel groups."""

    def __init__(self, name: str, folder: str) -> None:
        paths = [os.path.join(folder, name + ".exr"), os.path.join(folder, name + "-twin.exr")]
        self.name = name
        self.mean: Layers = mean_exr(paths)
        self.one, self.twin = (read_exr(p) for p in paths)
        sampled = self.mean["sampled"]
        sampled = sampled if sampled.ndim == 2 else sampled[..., 0]
        self.sampled = sampled != 0
        where = np.flatnonzero(self.sampled)
        self.group_of = np.full(self.sampled.size, -1)
        self.group_of[where] = np.arange(where.size) % GROUPS  # raster order dealt round-robin

    def mask(self, left_out: int | None) -> np.ndarray:
        """The sampled pixels, without group left_out (None: all)."""
        if left_out is None:
            return self.sampled
        return self.sampled & (self.group_of.reshape(self.sampled.shape) != left_out)

    def e2(self, image: np.ndarray, left_out: int | None = None, against: Layers | None = None) -> float:
        """relative_rmse² of image against the reference (or `against`) over its sampled pixels
        (without a group), by mrcs.compare; pixels that see an emitter left out."""
        from .. import compare

        ref = self.mean if against is None else against
        return compare(image, ref["RGB"], ref.get("emission"), sampled=self.mask(left_out))["relative_rmse"] ** 2

    def noise(self, left_out: int | None = None) -> float:
        """The mean reference's own share of e²: e²(twin against ref) / 4."""
        return self.e2(self.twin["RGB"], left_out, self.one) / 4.0


def jackknife_se(replicates: Sequence[float]) -> float:
    """The delete-one jackknife's standard error of an estimate from its n leave-one-out replicates."""
    r = np.asarray(replicates, dtype=float)
    n = r.size
    return float(np.sqrt((n - 1) / n * np.sum((r - r.mean()) ** 2))) if n > 1 else float("nan")


def estimate(stat: Callable[[Sequence[int], int | None], float], seeds: int) -> tuple[float, float]:
    """(value, standard error) of stat(kept seed indices, left-out pixel group): jackknife over the
    seeds and over the pixel groups, in quadrature (over the pixels alone below 3 seeds, where a
    fit without one seed has a single image)."""
    everything = list(range(seeds))
    value = stat(everything, None)
    over_seeds = [stat([i for i in everything if i != s], None) for s in everything] if seeds > 2 else []
    over_pixels = [stat(everything, g) for g in range(GROUPS)]
    se_seeds = jackknife_se(over_seeds) if over_seeds else 0.0
    se = np.sqrt(se_seeds ** 2 + jackknife_se(over_pixels) ** 2)
    return value, float(se)


def _differs(setting: Setting, baseline: Setting) -> dict[str, Any]:
    keys = set(setting.flags) | set(baseline.flags)
    return {k: setting.flags.get(k) for k in keys if setting.flags.get(k) != baseline.flags.get(k)}


def _magnitude(value: Any) -> float:
    return float(np.max(value)) if isinstance(value, (list, tuple)) else float(value)


def limit_of(key: str, variants: Sequence[tuple[Setting, dict[str, Any]]]) -> Setting | None:
    """The variant that removes component `key` or pushes it furthest: differing from the baseline in
    key alone, with its largest value (bias-compensation: on at the baseline's clamp distance)."""
    alone = [(s, d) for s, d in variants if list(d) == [key]]
    if not alone:
        return None
    return max(alone, key=lambda sd: _magnitude(sd[1][key]))[0]


def floor_table(rows: Sequence[Mapping[str, Any]], folder: str) -> dict[str, Any]:
    """The floor of one scene's study: its results.json rows and the folder of their EXRs. Returns
    {"references": {R: {"noise", "noise_se", "baseline", "settings": [...], "components": [...],
    "total", "variance", "bias", "residual", ... with *_se}}}."""
    by_setting: dict[str, list[Mapping[str, Any]]] = {}
    path_runs = set()
    for r in rows:
        if r["method"] == "path":
            path_runs.add(r["id"])
            continue
        by_setting.setdefault(setting_id(r["id"]), []).append(r)
    out: dict[str, Any] = {"references": {}}
    for name in sorted(p for p in path_runs if p + "-twin" in path_runs):
        settings = {s: Setting(s, rs, folder) for s, rs in by_setting.items() if rs[0]["reference"] == name}
        baseline_name = "full" + name[len("ref"):]
        if baseline_name not in settings:
            continue
        out["references"][name] = _decompose(Reference(name, folder), settings, baseline_name)
    return out


def _decompose(ref: Reference, settings: Mapping[str, Setting], baseline_name: str) -> dict[str, Any]:
    base = settings[baseline_name]
    k = len(base.images)
    for s in settings.values():
        if s.seeds != base.seeds:
            raise ValueError("setting %s has seeds %s, the baseline %s" % (s.name, s.seeds, base.seeds))
    cache: dict[tuple, dict[str, float]] = {}

    def fit(setting: Setting, kept: Sequence[int], group: int | None) -> dict[str, float]:
        key = (setting.name, tuple(kept), group)
        if key not in cache:
            cache[key] = subset_fit([setting.images[i] for i in kept], lambda im: ref.e2(im, group))
        return cache[key]

    noise = lambda kept, g: ref.noise(g)  # noqa: E731
    result: dict[str, Any] = {"baseline": baseline_name, "seeds": k}
    result["noise"], result["noise_se"] = estimate(noise, k)
    for key, stat in (("total", lambda kept, g: fit(base, kept, g)["single"]),
                      ("variance", lambda kept, g: fit(base, kept, g)["c"]),
                      ("bias", lambda kept, g: fit(base, kept, g)["b2"] - ref.noise(g))):
        result[key], result[key + "_se"] = estimate(stat, k)
    result["settings"] = []
    variants = []
    for s in settings.values():
        differs = _differs(s, base)
        if s is not base:
            variants.append((s, differs))
        entry = {"setting": s.name, "differs": differs}
        for key in ("single", "b2", "c"):
            entry[key], entry[key + "_se"] = estimate(lambda kept, g, s=s, key=key: fit(s, kept, g)[key], k)
        result["settings"].append(entry)
    result["components"] = []
    explained = [lambda kept, g: fit(base, kept, g)["c"], noise]
    for label, key in LIMITS:
        limit = limit_of(key, variants)
        if limit is None:
            continue
        share = lambda kept, g, limit=limit: fit(base, kept, g)["b2"] - fit(limit, kept, g)["b2"]  # noqa: E731
        value, se = estimate(share, k)
        result["components"].append({"component": label, "setting": limit.name, "share": value, "share_se": se})
        explained.append(share)
    residual = lambda kept, g: fit(base, kept, g)["single"] - sum(f(kept, g) for f in explained)  # noqa: E731
    result["residual"], result["residual_se"] = estimate(residual, k)
    return result


def floor_markdown(scene: str, table: Mapping[str, Any]) -> list[str]:
    """The Markdown of one scene's floor: the shares of the main reference's e², then every setting's fit."""
    lines = []
    for name, r in table["references"].items():
        total = r["total"]
        pct = lambda v: "%.1f%%" % (100.0 * v / total) if total else "-"  # noqa: E731
        lines += ["### %s, against %s (+ twin), %d seeds" % (scene, name, r["seeds"]), "",
                  "e² of one full render (relative RMSE²): %.3g ± %.2g (relative RMSE %.2f%%)"
                  % (total, r["total_se"], 100.0 * np.sqrt(max(total, 0.0))), "",
                  "| part of e² | setting | share of e² | ± SE | % of e² |", "|---|---|---:|---:|---:|"]
        parts = [("VPL set's variance (c, K = 1)", r["baseline"], r["variance"], r["variance_se"]),
                 ("reference's noise (twin / 4)", name + "-twin", r["noise"], r["noise_se"])]
        parts += [(c["component"], c["setting"], c["share"], c["share_se"]) for c in r["components"]]
        parts += [("residual (unexplained)", "", r["residual"], r["residual_se"])]
        for label, setting, value, se in parts:
            lines.append("| %s | %s | %.3g | %.2g | %s |" % (label, setting, value, se, pct(value)))
        lines += ["", "Left once passes average the variance away (b² less the reference's noise): "
                  "%.3g ± %.2g (relative RMSE %.2f%%)." % (r["bias"], r["bias_se"], 100.0 * np.sqrt(max(r["bias"], 0))),
                  "", "| setting | differs | e²(1 seed) | b² | c |", "|---|---|---:|---:|---:|"]
        for s in r["settings"]:
            differs = ", ".join("%s %s" % kv for kv in sorted(s["differs"].items())) or "baseline"
            lines.append("| %s | %s | %.3g ± %.2g | %.3g ± %.2g | %.3g ± %.2g |"
                         % (s["setting"], differs, s["single"], s["single_se"], s["b2"], s["b2_se"], s["c"], s["c_se"]))
        lines.append("")
    return lines


def floor_rows(scene: str, table: Mapping[str, Any]) -> list[dict[str, Any]]:
    """The table as CSV rows: scene, reference, part, setting, value, se."""
    rows = []
    for name, r in table["references"].items():
        for part in ("total", "variance", "noise", "bias", "residual"):
            rows.append({"scene": scene, "reference": name, "part": part, "setting": r["baseline"],
                         "value": r[part], "se": r[part + "_se"]})
        for c in r["components"]:
            rows.append({"scene": scene, "reference": name, "part": c["component"], "setting": c["setting"],
                         "value": c["share"], "se": c["share_se"]})
    return rows
