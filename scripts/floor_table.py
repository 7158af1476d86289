#!/usr/bin/env python3
"""The floor taken apart (docs/DESIGN.md section 17, issue 25): per scene, each component's share of
the full render's squared error against the converged path tracer.

    scripts/floor_table.py batch [SCENE ...]    run studies/floor_SCENE.json (mrcs batch)
    scripts/floor_table.py table [SCENE ...]    the table: docs/floor/floor.md|.csv|.json and
                                                the generated block `floor` of docs/RESULTS.md
                                                (a scene whose outputs are not here keeps its
                                                rows of the committed floor.json)
    scripts/floor_table.py all [SCENE ...]      both

SCENE is one of cornell_box holed_wall atrium office sunroom (default: all). The studies render at
the equal-time studies' sizes (studies/equal_time_large_*.json), which takes hours; --width W renders
a copy of each study at W pixels wide (the height in proportion), with --ref-spp N samples and at
most --ref-pixels P pixels in the path references and about 1/--vpl-divisor D of the VPLs, into
out/floor_wW/ (a test of the tooling, not a
result: the table then goes to out/floor_wW/floor.md and docs/ is not touched). --mrcs PATH (default
build/mrcs), --force (mrcs batch --force). Runs in the venv of scripts/setup.sh; mrcs.analysis.floor
does the measuring and its docstring says how.
"""
import argparse
import json
import os
import subprocess

from mrcs import analysis
from mrcs.analysis import floor

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENES = ["cornell_box", "holed_wall", "atrium", "office", "sunroom"]


# The flags that set a VPL set's size; the hemicube's resolution and the grids are per axis.
VPL_COUNTS = ("area-samples", "sun-grid", "env-lights", "env-grid")
DEFAULT_COUNTS = {"area-samples": 64, "sun-grid": 64, "env-lights": 1024, "env-grid": 4}  # include/mrcs/vpl.h


def smaller(key, value, divisor):
    """A VPL count flag's value with about 1/divisor as many VPLs (a resolution per axis by the square
    root; the hemicube's even), at least the least the flag takes."""
    if key == "hemicube":
        return [max(2, 2 * round(h / divisor ** 0.5 / 2)) for h in value]
    return max(1, round(value / (divisor ** 0.5 if key.endswith("-grid") else divisor)))


def small_study(scene, width, ref_spp, ref_pixels, vpl_divisor):
    """studies/floor_SCENE.json at `width` pixels wide and about 1/vpl_divisor of its VPLs, written to
    out/floor_wWIDTH/SCENE.json; its path."""
    path = os.path.join(ROOT, "studies", "floor_%s.json" % scene)
    study = analysis.read_json(path)
    defaults = study["defaults"]
    defaults["height"] = max(1, round(defaults["height"] * width / defaults["width"]))
    defaults["width"] = width
    for key in ("scene", "env"):  # relative to the study's folder
        if key in defaults:
            defaults[key] = os.path.normpath(os.path.join(os.path.dirname(path), defaults[key]))
    # The counts the study sets or sweeps somewhere: where a run leaves one to its default, the
    # default's share too, so that the variants stay what they are against the baseline.
    mentioned = {k for run in study["runs"] for k in list(run) + list(run.get("sweep", {})) if k in VPL_COUNTS}
    for run in study["runs"]:
        sweep = run.get("sweep", {})
        for key in set(run) & set(VPL_COUNTS + ("hemicube",)):
            run[key] = smaller(key, run[key], vpl_divisor)
        for key in set(sweep) & set(VPL_COUNTS + ("hemicube",)):
            sweep[key] = [smaller(key, v, vpl_divisor) for v in sweep[key]]
        if run["method"] == "full":
            for key, default in [("hemicube", [8])] + [(k, DEFAULT_COUNTS[k]) for k in sorted(mentioned)]:
                if key not in run and key not in sweep:  # the default's share (include/mrcs/vpl.h)
                    run[key] = smaller(key, default, vpl_divisor)
        if run["method"] == "path":
            run["spp"] = ref_spp
            run["pixels"] = min(run["pixels"], ref_pixels, width * defaults["height"])
    folder = os.path.join(ROOT, "out", "floor_w%d" % width)
    study["output"] = scene
    os.makedirs(folder, exist_ok=True)
    small = os.path.join(folder, scene + ".json")
    analysis.write_text(small, json.dumps(study, indent=1) + "\n")
    return small


def scene_tables(scenes, studies, kept):
    """{scene: floor.floor_table()} in SCENES' order: of each of `scenes` whose study's results are
    here (studies: {scene: study file}), and of every other scene its table in `kept` (the committed
    floor.json). A scene's batch takes hours, so the table is made scene by scene, one sitting each."""
    tables = {}
    for s in SCENES:
        output = analysis.study_output(studies[s]) if s in scenes else None
        if output and os.path.exists(os.path.join(output, "results.json")):
            tables[s] = floor.floor_table(analysis.read_json(os.path.join(output, "results.json")), output)
        elif s in kept:
            print("%s: kept from the committed floor.json (its outputs are not here)" % s)
            tables[s] = kept[s]
        elif s in scenes:
            print("%s: no results yet (run its batch first)" % s)
    return tables


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("command", choices=["batch", "table", "all"])
    p.add_argument("scenes", nargs="*", metavar="SCENE")
    p.add_argument("--mrcs", default=os.path.join(ROOT, "build", "mrcs"))
    p.add_argument("--force", action="store_true", help="mrcs batch --force: render everything again")
    p.add_argument("--width", type=int, help="render a copy of each study at this width (a test of the tooling)")
    p.add_argument("--ref-spp", type=int, default=4096, help="with --width: the path references' spp (default 4096)")
    p.add_argument("--vpl-divisor", type=float, default=16,
                   help="with --width: about 1/D as many VPLs (--area-samples, --sun-grid, --env-lights, "
                        "--env-grid divided by D, --hemicube by its root; default 16)")
    p.add_argument("--ref-pixels", type=int, default=256,
                   help="with --width: at most this many sampled pixels in the references (default 256)")
    args = p.parse_args()
    scenes = args.scenes or SCENES
    for s in scenes:
        if s not in SCENES:
            p.error("unknown scene %s (one of %s)" % (s, " ".join(SCENES)))
    studies = {s: small_study(s, args.width, args.ref_spp, args.ref_pixels, args.vpl_divisor) if args.width
               else os.path.join(ROOT, "studies", "floor_%s.json" % s) for s in scenes}
    if args.command in ("batch", "all"):
        for s in scenes:
            subprocess.run([args.mrcs, "batch", studies[s]] + (["--force"] if args.force else []), check=True)
    if args.command in ("table", "all"):
        out = os.path.join(ROOT, "out", "floor_w%d" % args.width) if args.width else os.path.join(ROOT, "docs", "floor")
        committed = os.path.join(out, "floor.json")
        kept = analysis.read_json(committed) if not args.width and os.path.exists(committed) else {}
        tables = scene_tables(scenes, studies, kept)
        lines, rows = [], []
        for s, table in tables.items():
            lines += floor.floor_markdown(s, table)
            rows += floor.floor_rows(s, table)
        os.makedirs(out, exist_ok=True)
        analysis.write_text(os.path.join(out, "floor.md"), "\n".join(lines) + "\n")
        analysis.write_csv(os.path.join(out, "floor.csv"), ["scene", "reference", "part", "setting", "value", "se"], rows)
        analysis.write_text(os.path.join(out, "floor.json"), json.dumps(tables, indent=1, sort_keys=True) + "\n")
        if not args.width:
            results = os.path.join(ROOT, "docs", "RESULTS.md")
            with open(results) as f:
                doc = f.read()
            analysis.write_text(results, analysis.replace_block(doc, "floor", "\n".join(lines)))


if __name__ == "__main__":
    main()
