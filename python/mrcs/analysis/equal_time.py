"""The equal-time analysis of docs/EQUAL_TIME.md (scripts/equal_time.py is its command line): how close
to the converged image each method gets in a given time.

Two studies (STUDIES, Layout(root, study)): "thumbnails", the first, described below, and "large",
studies/equal_time_large_SCENE.json into docs/equal_time_large/ and the doc's `large:` blocks: the
same runs and analysis over whole images of 512 to 640 pixels wide against a sparse reference
(`--pixels`: each error on its sampled pixels, with its standard error; no edge split and no
HDR-FLIP, which need the whole reference), with --edge-spp runs as curves of their own, a verdict
table, and studies/equal_time_large_scaling.json's seconds against pixels (scaling()).

Every study studies/equal_time_SCENE.json (docs/DESIGN.md section 9) renders, at one bounce (`levels 1`
against `max-bounces 1`):
  ref, ref-twin     the converged reference's two halves: --method path, the same spp, two seeds.
                    The reference is their mean, its noise relative_rmse(twin, ref) / 2; an error
                    under ten times that noise is not told apart from it: the run counts as reaching
                    that floor, no lower.
  path-*            the path tracer, a sweep of --spp (seed 3: independent of both references).
  full-*            the full VPL render, a sweep of the VPL count, at --spp 1 (pixel centres) and 4.
  mrcs-point-*, mrcs-block-*, random-*
                    MRCS's two row estimators and the random baseline on the same VPL sets and
                    gather points, a sweep of --columns (rows at the default 300).
Every run has `reference: ref` (the batch's error, against one half); analyse() measures each against
the merged reference instead, and for MRCS and random adds a second error, against the full render
of the same VPLs and gather points (mrcs.compare on the EXRs read by mrcs.analysis.read_exr, cached
in the study's output as vs_reference.json and vs_full.json): the gap between the two is the VPL
approximation's own bias, the dashed curve MRCS's own error.

Seconds plotted (`render seconds`): for the path tracer its `columns` (all of its rays, camera rays
included); for the VPL methods `vpls` + `gather` + `rows` + `clustering` + `columns` (+ `compensation`
with --bias-compensation): shooting the VPLs and tracing the gather points are charged in full to
every run that uses them, although the batch makes each VPL set and gather-point set once and reuses
it (the reused runs report 0 for it: the analysis takes the seconds from the run that made it). Left
out: `load` and `bvh` (the same for every method of a scene) and writing the outputs and comparing
(not rendering).

Writes docs/equal_time/: SCENE_error_vs_time.png, SCENE_crops.png, SCENE_points.csv (every run),
summary.csv (per scene and method: best error, time to each target), crossings.csv, spp.csv,
summary.json, summary.md, and the generated parts of docs/EQUAL_TIME.md (between
`<!-- generated:NAME -->` and `<!-- end:NAME -->`). With hdr_flip=True every run's HDR-FLIP against
the merged reference is measured too: a column of the points CSVs and of the tables, and
best_hdr_flip in summary.csv. Each stage's wall-clock and CPU seconds are kept in
out/equal_time/stages.json for the doc.
"""
import csv
import io
import json
import math
import os
import resource
import subprocess
import time

import numpy as np

from .. import compare, registry
from . import layer_errors, pyplot, read_exr

# The scenes, in the doc's order; crop = (x0, y0, width, height) as fractions of the image.
SCENES = {
    "cornell_box": {"title": "Cornell box", "crop": (0.15, 0.45, 0.7, 0.5)},
    "holed_wall": {"title": "Holed wall, camera 1 (through the holes)", "crop": (0.0, 0.1, 0.6, 0.8)},
    "office": {"title": "Office, 208 panels and 4 spots", "crop": (0.0, 0.3, 0.6, 0.7)},
    "atrium": {"title": "Atrium, camera 0, sun and sky", "crop": (0.35, 0.1, 0.65, 0.9)},
    "sunroom": {"title": "Sunroom: shade lit by a sunlit floor", "crop": (0.0, 0.0, 1.0, 1.0)},
}
TARGETS = (0.10, 0.05, 0.02)
# The studies: the first, on thumbnails against whole converged references (issue 10), and the one at
# the sizes people render against sparse references (issue 17, docs/DESIGN.md section 15).
STUDIES = {"thumbnails": "equal_time", "large": "equal_time_large"}
# The methods' labels in plots and tables; which methods render from VPLs and which flags are a
# method's own come from the registry (Registry).
LABELS = {"path": "path tracer", "full": "full VPL render", "mrcs": "MRCS", "random": "random VPLs",
          "lightcuts": "Lightcuts", "lightslice": "LightSlice"}
# What makes a VPL set and a set of gather points (src/pipeline.cpp's cache keys).
VPL_KEYS = ("levels", "area-samples", "hemicube", "jitter", "vpl-weights", "vpl-sampling", "seed", "sun-grid",
            "env", "env-color", "env-scale", "env-lights", "env-grid")
GATHER_KEYS = ("camera", "width", "height", "spp", "edge-spp", "seed", "env", "env-color", "env-scale")
METHODS = ["path tracer", "full VPL render", "MRCS, point rows", "MRCS, block rows", "random VPLs", "Lightcuts",
           "LightSlice, point rows", "LightSlice, block rows"]
COLOURS = {"path tracer": "black", "full VPL render": "tab:green", "MRCS, point rows": "tab:blue", "Lightcuts": "tab:red",
           "MRCS, block rows": "tab:purple", "random VPLs": "tab:orange", "LightSlice, point rows": "tab:brown",
           "LightSlice, block rows": "tab:pink"}
EDGE_SUFFIX = ", --edge-spp"  # a method's label with --edge-spp: drawn dash-dotted in the method's colour
VARIANT_COLOURS = {"full VPL render, unclamped": "olive", "full VPL render + bias comp.": "lime",
                   "MRCS, point rows + bias comp.": "deepskyblue", "MRCS, block rows + bias comp.": "orchid",
                   "random VPLs + bias comp.": "gold"}


class Stopwatch:
    """Wall-clock and CPU seconds (this process and its children) since construction."""

    def __init__(self):
        self.wall = time.monotonic()
        self.cpu = self._cpu()

    @staticmethod
    def _cpu():
        s, c = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
        return s.ru_utime + s.ru_stime + c.ru_utime + c.ru_stime

    def seconds(self):
        return time.monotonic() - self.wall, self._cpu() - self.cpu


class Layout:
    """Where the studies, their stage seconds and the docs are, under a root laid out as the repository.
    study: STUDIES' key; each has studies/NAME_SCENE.json, docs/NAME/ and its own blocks of the doc."""

    def __init__(self, root, study="thumbnails"):
        self.root = root
        self.name = STUDIES[study]
        self.block_prefix = "" if study == "thumbnails" else study + ":"
        self.docs = os.path.join(root, "docs", self.name)
        self.doc = os.path.join(root, "docs", "EQUAL_TIME.md")
        self.stages = os.path.join(root, "out", self.name, "stages.json")

    def study(self, scene):
        return os.path.join(self.root, "studies", "%s_%s.json" % (self.name, scene))

    def block(self, name):
        """The name of one of the doc's generated blocks (replace_block) for this study."""
        return self.block_prefix + name

    def output(self, scene):
        with open(self.study(scene)) as f:
            output = json.load(f)["output"]
        return os.path.normpath(os.path.join(os.path.dirname(self.study(scene)), output))

    def read_stages(self):
        if not os.path.exists(self.stages):
            return {}
        with open(self.stages) as f:
            return json.load(f)


def record_stage(layout, scene, stage, wall, cpu):
    stages = layout.read_stages()
    stages.setdefault(scene, {})[stage] = {"wall": round(wall, 2), "cpu": round(cpu, 2),
                                           "load_average": round(os.getloadavg()[0], 2)}
    os.makedirs(os.path.dirname(layout.stages), exist_ok=True)
    write_text(layout.stages, json.dumps(stages, indent=1, sort_keys=True) + "\n")
    print("stage %s %s: %.1f s wall, %.1f s CPU (%.2f cores busy on average)"
          % (scene, stage, wall, cpu, cpu / wall if wall > 0 else 0.0), flush=True)


def write_text(path, text):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


# ---------------------------------------------------------------------------------------------
# Runs


class Registry:
    """What the analysis needs of the methods' registry: which render from VPLs, and every method's own flags."""

    def __init__(self):
        methods = registry()
        self.vpl_methods = {m["name"] for m in methods if m["input"] == "vpls"}
        self.method_flags = {f["name"] for m in methods for f in m["flags"]}


class Run:
    def __init__(self, row, report, folder, methods):
        self.id = row["id"]
        self.report = report
        self.params = report["parameters"]
        self.method = report["method"]
        self.vpl_method = self.method in methods.vpl_methods
        self.method_flags = methods.method_flags
        self.timings = report["timings"]
        self.reused = report.get("reused", [])
        self.vpls = report["vpls"]
        self.spp = self.params.get("spp", 1)
        self.columns = self.params.get("columns")
        self.rows = self.params.get("rows")
        self.estimator = self.params.get("row-estimator")
        self.edge_spp = self.params.get("edge-spp", 0)
        self.error = row.get("relative_rmse")
        self.error_se = None  # over the pixel sample of a sparse reference
        self.pixels = row.get("pixels_compared")
        self.exr = os.path.join(folder, self.id + ".exr")
        self.png = os.path.join(folder, self.id + ".png")
        self.error_full = None  # against the full render of the same VPLs (MRCS and random)
        self.full_id = None
        self.seconds = None
        self.charged_vpls = self.charged_gather = 0.0  # the seconds of its VPL set and gather points
        self.frontier = False
        self.measured_error = None  # against the reference, before the noise floor (analyse_scene)
        self.at_floor = False
        self.hdr_flip = None  # against the reference, with analyse(hdr_flip=True)

    def key(self, keys):
        return json.dumps([self.params.get(k) for k in keys] + [self.report["scene"]])

    def full_key(self):
        """Its flags without the method's own: those of the full render of its VPLs and gather points."""
        return json.dumps({k: v for k, v in sorted(self.params.items()) if k not in self.method_flags and k != "method"})

    def label(self):
        base = label_of(self.method)
        if self.method in ("mrcs", "lightslice"):
            base += ", %s rows" % self.estimator
        if self.params.get("bias-compensation"):
            base += " + bias comp."
        if self.vpl_method and self.params.get("clamp-distance") == 0:
            base += ", unclamped"
        if self.edge_spp:
            base += EDGE_SUFFIX
        return base

    def settings(self):
        """The settings that tell the runs of one method apart, as short text."""
        edge = ", edge-spp %d" % self.edge_spp if self.edge_spp else ""
        if self.method == "path":
            return "%d spp%s" % (self.spp, edge)
        parts = ["%s VPLs" % f"{self.vpls:,}", "spp %d%s" % (self.spp, edge)]
        if "lightcuts-error" in self.params:
            parts.append("ε %g" % self.params["lightcuts-error"])
        if self.columns is not None:
            parts.append("%d columns" % self.columns)
        return ", ".join(parts)


def label_of(method):
    """A method's name in plots and tables: its registry name where it has no label of its own."""
    return LABELS.get(method, method)


def read_json(path):
    with open(path) as f:
        return json.load(f)


def load_runs(layout, scene, methods):
    if not os.path.exists(layout.study(scene)):
        return None, None
    folder = layout.output(scene)
    results = os.path.join(folder, "results.json")
    if not os.path.exists(results):
        return None, folder
    runs = []
    for row in read_json(results):
        report_path = os.path.join(folder, row["id"] + ".json")
        if os.path.exists(report_path):
            runs.append(Run(row, read_json(report_path), folder, methods))
    # Seconds: a VPL set's and a gather-point set's making is charged to every run that uses them.
    made = {}
    for r in runs:
        for what, keys, timing in (("vpls", VPL_KEYS, "vpls"), ("gather_points", GATHER_KEYS, "gather")):
            if r.vpl_method and what not in r.reused:
                made.setdefault((what, r.key(keys)), r.timings.get(timing, 0.0))
    for r in runs:
        t = r.timings
        if not r.vpl_method:
            r.seconds = t["columns"]
        else:
            r.charged_vpls = made.get(("vpls", r.key(VPL_KEYS)), t["vpls"])
            r.charged_gather = made.get(("gather_points", r.key(GATHER_KEYS)), t.get("gather", 0.0))
            r.seconds = (r.charged_vpls + r.charged_gather + t["rows"] + t["clustering"] + t["columns"] +
                         t.get("compensation", 0.0))
    return runs, folder


def mean_exr(paths):
    """The mean of EXRs, layer by layer (float32): the converged reference is that of its two halves
    (the emission layer that tells the emitter pixels is the same in both)."""
    layers = [read_exr(p) for p in paths]
    scale = np.float32(1.0 / len(layers))
    return {name: sum(l[name] for l in layers) * scale for name in layers[0]}


def cached_compares(cache_path, pairs, flip):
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


def compare_with_reference(runs, folder, reference, flip):
    """Each run's error against the merged reference (the batch measured it against one half)."""
    entries, done = cached_compares(os.path.join(folder, "vs_reference.json"),
                                    [(r.id, r.exr, reference) for r in runs], flip)
    for r in runs:
        r.error, r.pixels = entries[r.id]["relative_rmse"], entries[r.id]["pixels_compared"]
        r.error_se = entries[r.id].get("relative_rmse_se")
        r.hdr_flip = entries[r.id].get("hdr_flip")
    return done


def compare_with_full(runs, folder):
    """Each MRCS and random run against the full render of its VPLs and gather points."""
    fulls = {r.full_key(): r for r in runs if r.method == "full"}
    pairs = {r.id: fulls[r.full_key()] for r in runs if r.vpl_method and r.method != "full" and r.full_key() in fulls}
    entries, done = cached_compares(os.path.join(folder, "vs_full.json"),
                                    [(r.id, r.exr, (pairs[r.id].exr,)) for r in runs if r.id in pairs], False)
    for r in runs:
        if r.id in pairs:
            r.full_id, r.error_full = pairs[r.id].id, entries[r.id]["relative_rmse"]
    return done


# ---------------------------------------------------------------------------------------------
# Where the error lies: edges


def edge_analysis(runs, folder, reference):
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


# ---------------------------------------------------------------------------------------------
# Curves: a method's frontier (the lowest error reached in at most t seconds), log-log


def frontier(runs):
    """Runs with an error, by time, each better than every faster one."""
    best, out = math.inf, []
    for r in sorted((r for r in runs if r.error is not None), key=lambda r: (r.seconds, r.error)):
        if r.error < best:
            best = r.error
            out.append(r)
    return out


def time_to(front, target):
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


def log_curve(front):
    return [math.log(r.seconds) for r in front], [math.log(r.error) for r in front]


def crossings(front_a, front_b):
    """Where the two frontiers cross, log-log linear between points, over the times both cover:
    [(seconds, error, which is lower after)]."""
    if len(front_a) < 1 or len(front_b) < 1:
        return []
    ta, ea = log_curve(front_a)
    tb, eb = log_curve(front_b)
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


# ---------------------------------------------------------------------------------------------
# Figures


def colour(label):
    base = label[:-len(EDGE_SUFFIX)] if label.endswith(EDGE_SUFFIX) else label
    return COLOURS.get(base) or VARIANT_COLOURS.get(base, "grey")


def plot(scene, labels, fronts, by_label, ref, path_png):
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(10.0, 5.2))
    # The dashed errors against the full render below a third of the smallest error against the reference
    # (down to 0 where MRCS keeps every VPL that lights anything) are drawn on the axis' floor.
    axis_floor = min(r.error for l in labels for r in by_label[l] if r.error) / 3
    for label in labels:
        c = colour(label)
        for at_floor, marker in ((False, "o"), (True, "v")):
            runs = [r for r in by_label[label] if r.error is not None and r.at_floor == at_floor]
            ax.scatter([r.seconds for r in runs], [100 * r.error for r in runs], s=9 if marker == "o" else 16,
                       marker=marker, color=c, alpha=0.3, lw=0)
        f = fronts[label]
        ax.plot([r.seconds for r in f], [100 * r.error for r in f], "-.o" if label.endswith(EDGE_SUFFIX) else "-o",
                ms=3.5, lw=1.6, color=c, label=label)
        companion = [r for r in f if r.error_full is not None]
        if companion:
            ax.plot([r.seconds for r in companion], [100 * max(r.error_full, axis_floor) for r in companion], "--", lw=1.1,
                    color=c, label=label + " vs full VPL render")
    for target in TARGETS:
        ax.axhline(100 * target, color="0.6", lw=0.7, ls=":")
    ax.axhline(100 * ref["floor"], color="red", lw=0.8, ls=":",
               label="10 x the reference's noise (runs below: drawn on it, v)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_ylim(bottom=100 * axis_floor * 0.8)
    ax.set_xlabel("render seconds (VPL methods: VPLs + gather points + rows + clustering + columns)")
    ax.set_ylabel("relative RMSE (%)")
    ax.set_title("%s: %dx%d, one bounce;%sreference %s spp path tracer%s" %
                 (SCENES[scene]["title"], ref["width"], ref["height"], "\n" if ref["sparse"] else " ", f"{ref['spp']:,}",
                  " on %s sampled pixels" % f"{ref['pixels_sampled']:,}" if ref["sparse"] else ""), fontsize=9)
    ax.grid(True, which="both", lw=0.3, alpha=0.5)
    ax.legend(fontsize=6.5, loc="upper left", bbox_to_anchor=(1.01, 1.0))  # beside the curves, not on them
    fig.tight_layout()
    fig.savefig(path_png, dpi=110)
    plt.close(fig)


def crop_figure(scene, picks, first, path_png):
    """Each method's image nearest the chosen time, cropped beside the first panel's: the converged
    reference, or where it is sparse the path tracer's slowest run (first = (title, text, run))."""
    plt = pyplot()
    import matplotlib.image as mpimg
    x0, y0, w, h = SCENES[scene]["crop"]
    panels = [(first[0], first[1], first[2].png)]
    for label, r in picks:
        panels.append((label, "%.2g s, %s%.1f%%\n%s" % (r.seconds, "≤ " if r.at_floor else "", 100 * r.error,
                                                         r.settings()), r.png))
    images = []
    for _, _, png in panels:
        im = mpimg.imread(png)
        H, W = im.shape[:2]
        images.append(im[int(y0 * H):int((y0 + h) * H), int(x0 * W):int((x0 + w) * W)])
    aspect = images[0].shape[0] / images[0].shape[1]
    fig, axes = plt.subplots(1, len(panels), figsize=(2.5 * len(panels), 2.5 * aspect + 0.8))
    for ax, (title, sub, _), im in zip(np.atleast_1d(axes), panels, images):
        ax.imshow(im, interpolation="nearest")
        ax.set_title(title, fontsize=7)
        ax.set_xlabel(sub, fontsize=6)
        ax.set_xticks([])
        ax.set_yticks([])
    fig.tight_layout()
    fig.savefig(path_png, dpi=100)
    plt.close(fig)


# ---------------------------------------------------------------------------------------------
# Analysis of one scene


def fmt_s(seconds):
    return "" if seconds is None else ("%.3g" % seconds)


def analyse_scene(layout, scene, methods, flip):
    runs, folder = load_runs(layout, scene, methods)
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
    # An error under ten times the reference's noise cannot be told apart from that noise: such a run
    # counts as reaching the floor, no lower (its measured error is kept as measured_error).
    below = {}
    for r in swept:
        r.measured_error = r.error
        r.at_floor = r.error is not None and r.error < floor
        if r.at_floor:
            below[r.label()] = below.get(r.label(), 0) + 1
            r.error = floor
    ref["runs_at_floor"] = below
    ref["smallest_error_plotted"] = min(r.error for r in swept if r.error is not None)
    by_label = {}
    for r in swept:
        by_label.setdefault(r.label(), []).append(r)
    ordered = [l for m in METHODS for l in (m, m + EDGE_SUFFIX)]  # each method beside its --edge-spp runs
    labels = [l for l in ordered if l in by_label] + sorted(l for l in by_label if l not in ordered)
    fronts = {l: frontier(by_label[l]) for l in labels}
    for f in fronts.values():
        for r in f:
            r.frontier = True

    # Per method: best error, the time to each target.
    methods = []
    for label in labels:
        f = fronts[label]
        entry = {"scene": scene, "method": label, "runs": len(by_label[label]),
                 "best_error": f[-1].error if f else None, "best_error_se": f[-1].error_se if f else None,
                 "best_seconds": f[-1].seconds if f else None,
                 "best_settings": f[-1].settings() if f else "",
                 "fastest_seconds": f[0].seconds if f else None, "fastest_error": f[0].error if f else None}
        for target in TARGETS:
            t, r, how = time_to(f, target)
            key = "t_%dpct" % round(100 * target)
            entry[key] = t
            entry[key + "_how"] = "not reached" if t is None else ("at the fastest run" if how == "<=" else "")
            entry[key + "_settings"] = r.settings() if r else ""
            if t is None and label == "path tracer" and f:
                # Unbiased: its error falls as 1/sqrt(seconds).
                entry[key + "_extrapolated"] = f[-1].seconds * (f[-1].error / target) ** 2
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
                row["t_%dpct" % round(100 * target)] = time_to(f, target)[0]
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
    plot(scene, labels, fronts, by_label, ref, os.path.join(layout.docs, "%s_error_vs_time.png" % scene))
    if sparse:
        slowest = max(by_label["path tracer"], key=lambda r: (r.spp, r.edge_spp))
        first = ("path tracer (the reference is sparse)", "%s, %s s" % (slowest.settings(), fmt_s(slowest.seconds)), slowest)
    else:
        first = ("converged reference", "its first half: %s spp path" % f"{ref_run.spp:,}", ref_run)
    crop_figure(scene, picks, first, os.path.join(layout.docs, "%s_crops.png" % scene))
    points_csv(swept, os.path.join(layout.docs, "%s_points.csv" % scene), flip, sparse)

    # Which pixels are edges needs the whole reference.
    edges = None if sparse else edge_analysis(runs, folder, reference)

    timing = {"references": sum(r.timings["total"] for r in runs if r.id in ("ref", "ref-twin"))}
    for r in swept:
        group = "sweep: " + label_of(r.method)
        timing[group] = timing.get(group, 0.0) + r.timings["total"]
    return {"scene": scene, "reference": ref, "methods": methods, "spp": spp_rows, "crossings": cross, "edges": edges,
            "crop_time": crop_time, "crops": [{"method": l, "run": r.id, "seconds": r.seconds, "error": r.error}
                                              for l, r in picks], "render_seconds_by_group": timing}


def points_csv(runs, path, flip, sparse):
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


# ---------------------------------------------------------------------------------------------
# Tables


def pct(x, digits=2):
    return "" if x is None else ("%.*f%%" % (digits, 100 * x))


def markdown(result, stages):
    s, ref = result["scene"], result["reference"]
    out = []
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
    out.append("| method | runs | best error (settings, seconds) | time to 10% | time to 5% | time to 2% | "
               "best error vs full render |" + (" HDR-FLIP of the best error's run |" if flip else ""))
    out.append("| --- | ---: | --- | ---: | ---: | ---: | ---: |" + (" ---: |" if flip else ""))
    for m in result["methods"]:
        cells = []
        for target in TARGETS:
            key = "t_%dpct" % round(100 * target)
            if target < ref["floor"]:
                cells.append("under 10× the reference's noise")
            elif m[key] is None:
                extra = m.get(key + "_extrapolated")
                cells.append("not reached" + (" (≈ %s s at 1/√t)" % fmt_s(extra) if extra else ""))
            else:
                cells.append("%s%s s (%s)" % ("≤ " if m[key + "_how"] else "", fmt_s(m[key]), m[key + "_settings"]))
        se = " ± %.2f" % (100 * m["best_error_se"]) if m.get("best_error_se") is not None else ""
        out.append("| %s | %d | %s%s%s (%s, %s s) | %s | %s | %s | %s |" %
                   (m["method"], m["runs"], "≤ " if m["best_error"] <= ref["floor"] else "", pct(m["best_error"]), se,
                    m["best_settings"], fmt_s(m["best_seconds"]),
                    cells[0], cells[1], cells[2], pct(m["best_error_vs_full"])) +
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
    if result["spp"]:
        out.append("Gather points a pixel: the pixel centre (spp 1) against 4 and 16 jittered ones (each method's "
                   "frontier over its runs of one spp; spp 16 on fewer VPL sets than 1 and 4):")
        out.append("")
        out.append("| method | spp | best error (settings) | time to 10% | time to 5% | time to 2% |")
        out.append("| --- | ---: | --- | ---: | ---: | ---: |")
    for r in result["spp"]:
        cells = ["under 10× the noise" if t < ref["floor"] else fmt_s(r["t_%dpct" % round(100 * t)]) or "not reached"
                 for t in TARGETS]
        out.append("| %s | %d | %s%s (%s) | %s | %s | %s |" % (r["method"], r["spp"],
                                                            "≤ " if r["best_error"] <= ref["floor"] else "",
                                                            pct(r["best_error"]), r["best_settings"], *cells))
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


def path_time(path, key):
    """The path tracer's seconds to a target (key t_Npct of its methods entry, or None without one):
    (seconds, True where extrapolated at 1/sqrt(t) past its sweep) or (None, False)."""
    if path and path.get(key) is not None:
        return path[key], False
    if path and path.get(key + "_extrapolated"):
        return path[key + "_extrapolated"], True
    return None, False


def verdict(result):
    """What follows from the numbers, target by target: which method gets there first, and the path
    tracer's time beside it (extrapolated at 1/sqrt(t) where its sweep stops short); "at the fastest
    run" marks a time that is only an upper bound."""
    m = {e["method"]: e for e in result["methods"]}
    path = m.get("path tracer")
    vpl = [e for e in result["methods"] if not e["method"].startswith("path tracer")]  # and its --edge-spp run
    words = []
    floor = result["reference"]["floor"]
    for target in TARGETS:
        key = "t_%dpct" % round(100 * target)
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


def verdict_table(results):
    """One row a scene: the reference's noise and floor, and for 5% and 2% the method there first (any
    method, the path tracer's --edge-spp run too) beside the path tracer's time."""
    out = ["| scene | size | reference noise (10×: the floor) | 5%: first there | 5%: path tracer | 2%: first there "
           "| 2%: path tracer |", "| --- | --- | ---: | --- | ---: | --- | ---: |"]
    for r in results:
        ref, cells = r["reference"], []
        m = {e["method"]: e for e in r["methods"]}
        for target in (0.05, 0.02):
            key = "t_%dpct" % round(100 * target)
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


def write_summaries(layout, results, stages, scaling_rows=None):
    """summary.csv, crossings.csv, spp.csv, summary.json and summary.md of analyse_scene()'s results,
    and their blocks in the doc (where it exists), with scaling()'s rows where given."""
    rows = [m for r in results for m in r["methods"]]
    keys = ["scene", "method", "runs", "best_error", "best_seconds", "best_settings", "fastest_seconds",
            "fastest_error", "t_10pct", "t_10pct_how", "t_10pct_settings", "t_10pct_extrapolated", "t_5pct", "t_5pct_how", "t_5pct_settings", "t_5pct_extrapolated", "t_2pct", "t_2pct_how",
            "t_2pct_settings", "t_2pct_extrapolated", "best_error_vs_full"]
    if any("best_hdr_flip" in m for m in rows):
        keys.append("best_hdr_flip")
    docs = layout.docs
    write_csv(os.path.join(docs, "summary.csv"), keys, rows)
    write_csv(os.path.join(docs, "crossings.csv"), ["scene", "seconds", "error", "faster_after", "slower_after"],
              [c for r in results for c in r["crossings"]])
    write_csv(os.path.join(docs, "spp.csv"), ["scene", "method", "spp", "best_error", "best_settings", "t_10pct",
                                              "t_5pct", "t_2pct"], [s for r in results for s in r["spp"]])
    for r in results:
        r["verdict"] = verdict(r)
    write_text(os.path.join(docs, "summary.json"), json.dumps({"scenes": results, "stages": stages}, indent=1) + "\n")
    md = []
    for r in results:
        md.append("## %s\n\n%s\n\n%s\n" % (SCENES[r["scene"]]["title"], markdown(r, stages), "Verdict from the "
                                          "numbers: " + r["verdict"]))
    md.append(stage_table(stages))
    write_text(os.path.join(docs, "summary.md"), "\n".join(md))
    if os.path.exists(layout.doc):
        with open(layout.doc) as f:
            doc = f.read()
        for r in results:
            doc = replace_block(doc, layout.block(r["scene"]),
                                markdown(r, stages) + "\n\nVerdict from the numbers: " + r["verdict"])
        doc = replace_block(doc, layout.block("stages"), stage_table(stages))
        doc = replace_block(doc, layout.block("verdicts"), verdict_table(results))
        if scaling_rows:
            doc = replace_block(doc, layout.block(SCALING), scaling_markdown(scaling_rows))
        write_text(layout.doc, doc)


def stage_table(stages):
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


def replace_block(doc, name, text):
    begin, end = "<!-- generated:%s -->" % name, "<!-- end:%s -->" % name
    if begin not in doc or end not in doc:
        return doc
    head, rest = doc.split(begin, 1)
    _, tail = rest.split(end, 1)
    return head + begin + "\n" + text + "\n" + end + tail


def write_csv(path, keys, rows):
    text = io.StringIO()
    w = csv.DictWriter(text, fieldnames=keys, extrasaction="ignore")
    w.writeheader()
    for row in rows:
        w.writerow({k: ("%.6g" % v if isinstance(v, float) else v) for k, v in row.items()})
    write_text(path, text.getvalue())


# ---------------------------------------------------------------------------------------------


def run_batch(layout, scene, mrcs, force=False):
    """`mrcs batch` (the command line mrcs, which prints each run and the study's ETA) of the scene's
    study, its seconds kept as the scene's batch stage."""
    watch = Stopwatch()
    cmd = [mrcs, "batch", layout.study(scene)] + (["--force"] if force else [])
    print("+ " + " ".join(cmd), flush=True)
    subprocess.run(cmd, check=True)
    wall, cpu = watch.seconds()
    record_stage(layout, scene, "batch", wall, cpu)


# ---------------------------------------------------------------------------------------------
# How the seconds grow with the image


SCALING = "scaling"  # the large study's studies/equal_time_large_scaling.json: the Cornell box at 256 and 1024
SCALING_SCENE = "cornell_box"  # whose study has the same runs at 512 (ids without the -wN suffix)


def scaling(layout, methods):
    """Each scaling run's render seconds at its sizes (from the scaling study, 256 and 1024 pixels square,
    and the same run of the Cornell box's study, 512) and k of seconds ~ pixels^k fitted log-log;
    writes scaling.csv and scaling.png, returns the rows (None before both studies have run)."""
    small_large, _ = load_runs(layout, SCALING, methods)
    middle, _ = load_runs(layout, SCALING_SCENE, methods)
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
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    for r in out:
        ax.plot(r["pixels"], [r["seconds"][p] for p in r["pixels"]], "-o", ms=3.5, color=colour(r["method"]),
                label="%s (%s): k = %.2f" % (r["method"], r["settings"], r["exponent"]))
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("pixels (the Cornell box at 256, 512 and 1024 square)")
    ax.set_ylabel("render seconds")
    ax.set_title("How the time grows with the image: seconds ~ pixels^k", fontsize=9)
    ax.grid(True, which="both", lw=0.3, alpha=0.5)
    ax.legend(fontsize=6.5)
    fig.tight_layout()
    fig.savefig(os.path.join(layout.docs, "scaling.png"), dpi=110)
    plt.close(fig)
    return out


def scaling_markdown(rows):
    sizes = sorted({p for r in rows for p in r["pixels"]})
    out = ["| method | settings | %s | k (seconds ~ pixels^k) |" % " | ".join("%d² s" % round(math.sqrt(p)) for p in sizes),
           "| --- | --- |%s ---: |" % (" ---: |" * len(sizes))]
    for r in rows:
        out.append("| %s | %s | %s | %.2f |" % (r["method"], r["settings"], " | ".join(
            fmt_s(r["seconds"].get(p)) for p in sizes), r["exponent"]))
    return "\n".join(out)


def analyse(layout, scenes=SCENES, hdr_flip=False):
    """The extra compares, the plots, the tables and the doc of the scenes' studies (those with results);
    returns analyse_scene()'s results."""
    methods = Registry()
    os.makedirs(layout.docs, exist_ok=True)
    watch = Stopwatch()
    results = [r for r in (analyse_scene(layout, s, methods, hdr_flip) for s in SCENES if s in scenes) if r]
    wall, cpu = watch.seconds()
    if any(r["reference"]["compares_run"] for r in results):
        record_stage(layout, "all", "analysis", wall, cpu)  # the compares, plots and edges; not the summaries' writing
    write_summaries(layout, results, layout.read_stages(), scaling(layout, methods))
    return results
