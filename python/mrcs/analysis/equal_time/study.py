"""The equal-time studies: their scenes and targets, where their files are (Layout), running their
batches with each stage's seconds kept, and their runs with the seconds each is charged."""
from __future__ import annotations

import json
import os
import resource
import subprocess
import time
from collections.abc import Sequence

from ..io import read_json, write_text
from ..results import Registry, Run, load_runs, study_output

# The scenes, in the doc's order; crop = (x0, y0, width, height) as fractions of the image.
SCENES = {
    "cornell_box": {"title": "Cornell box", "crop": (0.15, 0.45, 0.7, 0.5)},
    "holed_wall": {"title": "Holed wall, camera 1 (through the holes)", "crop": (0.0, 0.1, 0.6, 0.8)},
    "office": {"title": "Office, 208 panels and 4 spots", "crop": (0.0, 0.3, 0.6, 0.7)},
    "atrium": {"title": "Atrium, camera 0, sun and sky", "crop": (0.35, 0.1, 0.65, 0.9)},
    "sunroom": {"title": "Sunroom: shade lit by a sunlit floor", "crop": (0.0, 0.0, 1.0, 1.0)},
    # The glossy scenes (docs/DESIGN.md section 18, glTF materials): the glossy study's.
    "glossy_cornell_box": {"title": "Glossy Cornell box (glTF materials)", "crop": (0.15, 0.45, 0.7, 0.5)},
    "spheres": {"title": "Spheres: metallic x roughness, sun and sky (glTF materials)", "crop": (0.1, 0.2, 0.8, 0.6)},
    "glossy_office": {"title": "Glossy office: polished floor, lacquered desks (glTF materials)",
                      "crop": (0.0, 0.3, 0.6, 0.7)},
}
TARGETS = (0.10, 0.05, 0.02, 0.01)
# The studies: the first, on thumbnails against whole converged references (issue 10), the one at the
# sizes people render against sparse references (issue 17, docs/DESIGN.md section 15), and the same on
# the glossy scenes with their glTF materials (issue 26), whose files and blocks are apart so that
# analysing one never rewrites the other's.
STUDIES = {"thumbnails": "equal_time", "large": "equal_time_large", "glossy": "equal_time_glossy"}
# The methods' labels in the order of the plots and tables.
METHODS = ["path tracer", "full VPL render", "MRCS, point rows", "MRCS, block rows", "random VPLs", "Lightcuts",
           "LightSlice, point rows", "LightSlice, block rows"]
SCALING = "scaling"  # the large study's studies/equal_time_large_scaling.json: the Cornell box at 256 and 1024
SCALING_SCENE = "cornell_box"  # whose study has the same runs at 512 (ids without the -wN suffix)


def target_key(target: float) -> str:
    """The key of a target's time in the tables and CSVs: t_10pct, t_5pct, ..."""
    return "t_%dpct" % round(100 * target)


class Stopwatch:
    """Wall-clock and CPU seconds (this process and its children) since construction."""

    def __init__(self) -> None:
        self.wall = time.monotonic()
        self.cpu = self._cpu()

    @staticmethod
    def _cpu() -> float:
        s, c = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
        return s.ru_utime + s.ru_stime + c.ru_utime + c.ru_stime

    def seconds(self) -> tuple[float, float]:
        """(wall, CPU) seconds since construction."""
        return time.monotonic() - self.wall, self._cpu() - self.cpu


class Layout:
    """Where the studies, their stage seconds and the docs are, under a root laid out as the repository.
    study: STUDIES' key; each has studies/NAME_SCENE.json, docs/NAME/ and its own blocks of the doc."""

    def __init__(self, root: str, study: str = "thumbnails") -> None:
        self.root = root
        self.name = STUDIES[study]
        self.block_prefix = "" if study == "thumbnails" else study + ":"
        self.docs = os.path.join(root, "docs", self.name)
        self.doc = os.path.join(root, "docs", "EQUAL_TIME.md")
        self.stages = os.path.join(root, "out", self.name, "stages.json")

    def study(self, scene: str) -> str:
        """The scene's study file."""
        return os.path.join(self.root, "studies", "%s_%s.json" % (self.name, scene))

    def block(self, name: str) -> str:
        """The name of one of the doc's generated blocks (io.replace_block) for this study."""
        return self.block_prefix + name

    def output(self, scene: str) -> str:
        """The scene's study's output folder."""
        return study_output(self.study(scene))

    def read_stages(self) -> dict:
        """{scene: {stage: {wall, cpu, load_average}}} as record_stage() kept them."""
        if not os.path.exists(self.stages):
            return {}
        return read_json(self.stages)


def record_stage(layout: Layout, scene: str, stage: str, wall: float, cpu: float) -> None:
    """Keeps a stage's wall and CPU seconds (and the load average at its end) in the study's stages.json."""
    stages = layout.read_stages()
    stages.setdefault(scene, {})[stage] = {"wall": round(wall, 2), "cpu": round(cpu, 2),
                                           "load_average": round(os.getloadavg()[0], 2)}
    write_text(layout.stages, json.dumps(stages, indent=1, sort_keys=True) + "\n")
    print("stage %s %s: %.1f s wall, %.1f s CPU (%.2f cores busy on average)"
          % (scene, stage, wall, cpu, cpu / wall if wall > 0 else 0.0), flush=True)


def mrcs_batch(study: str, mrcs: str, force: bool = False) -> None:
    """`mrcs batch` of a study file by the command line mrcs (which prints each run and the study's ETA)."""
    cmd = [mrcs, "batch", study] + (["--force"] if force else [])
    print("+ " + " ".join(cmd), flush=True)
    subprocess.run(cmd, check=True)


def run_batch(layout: Layout, scene: str, mrcs: str, force: bool = False) -> None:
    """mrcs_batch() of the scene's study, its seconds kept as the scene's batch stage."""
    watch = Stopwatch()
    mrcs_batch(layout.study(scene), mrcs, force)
    wall, cpu = watch.seconds()
    record_stage(layout, scene, "batch", wall, cpu)


def charge_seconds(runs: Sequence[Run]) -> None:
    """Sets each run's seconds: the path tracer's columns; a VPL method's VPLs + gather points + rows
    + clustering + columns (+ compensation), the VPL set's and gather points' making charged to every
    run that shares them (the report's cache keys say which do; the runs that reused one report 0
    for it). A progressive run is charged its own timings, the sums over its passes."""
    made = {}
    for r in runs:
        for what, timing in (("vpls", "vpls"), ("gather_points", "gather")):
            if r.vpl_method and not r.progressive and what not in r.reused:
                made.setdefault((what, r.cache_key(what)), r.timings.get(timing, 0.0))
    for r in runs:
        t = r.timings
        if not r.vpl_method:
            r.seconds = t["columns"]
            continue
        if r.progressive:
            # Each pass shoots its own VPL set and gather points and shares them with no run: its cache
            # keys are its first pass's alone.
            r.charged_vpls, r.charged_gather = t["vpls"], t.get("gather", 0.0)
        else:
            r.charged_vpls = made.get(("vpls", r.cache_key("vpls")), t["vpls"])
            r.charged_gather = made.get(("gather_points", r.cache_key("gather_points")), t.get("gather", 0.0))
        r.seconds = (r.charged_vpls + r.charged_gather + t["rows"] + t["clustering"] + t["columns"] +
                     t.get("compensation", 0.0))


def load_study(layout: Layout, scene: str, methods: Registry) -> tuple[list[Run] | None, str | None]:
    """results.load_runs() of the scene's study, with their seconds charged (charge_seconds())."""
    runs, folder = load_runs(layout.study(scene), methods)
    if runs:
        charge_seconds(runs)
    return runs, folder
