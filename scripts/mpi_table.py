#!/usr/bin/env python3
"""Measures mrcs under MPI on this machine for docs/CLUSTER.md: the same renders as 1 rank x 2
threads and as 2 ranks x 1 thread (byte-identical EXRs checked), the communication per gather
point, and `mrcs batch --distribute render|runs` on a study of many small runs and one of few large
ones. Writes docs/cluster/mpi_table.md (mrcs.analysis.mpi_table) and .json.

    .venv/bin/python scripts/mpi_table.py [--mrcs build/mrcs] [--out docs/cluster]
"""
import argparse
import filecmp
import json
import os
import subprocess
import tempfile
import time

from mrcs import analysis

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CORNELL = os.path.join(ROOT, "scenes", "cornell_box.gltf")
STRESS = os.path.join(ROOT, "scenes", "stress.gltf")
ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")

RENDERS = [  # (label, scene, flags)
    ("full, Cornell 256², 9.5k VPLs", CORNELL, ["--width", "256", "--method", "full"]),
    ("mrcs 300/900, Cornell 256²", CORNELL, ["--width", "256", "--method", "mrcs"]),
    ("path 256 spp, Cornell 256²", CORNELL, ["--width", "256", "--method", "path", "--spp", "256"]),
    ("full, stress 256², 4.8k VPLs", STRESS, ["--width", "256", "--area-samples", "32", "--method", "full"]),
]


def launch(ranks, threads, argv, log):
    """mrcs as `ranks` MPI ranks (1: one plain process) of `threads` threads; returns wall seconds."""
    # One rank may use every core only if mpirun does not bind it to one.
    prefix = [] if ranks == 1 else ["mpirun", "-np", str(ranks), "--oversubscribe", "--bind-to", "none"]
    start = time.monotonic()
    with open(log, "w") as out:
        subprocess.run(prefix + argv + ["--threads", str(threads)], check=True, env=ENV, stdout=out,
                       stderr=subprocess.STDOUT)
    return time.monotonic() - start


def renders(mrcs, work):
    rows = []
    for k, (label, scene, flags) in enumerate(RENDERS):
        row = {"case": label}
        exrs = []
        for ranks, threads in ((1, 2), (2, 1)):
            exr = os.path.join(work, f"r{k}_{ranks}x{threads}.exr")
            wall = launch(ranks, threads, [mrcs, "render", scene, *flags, "-o", exr], exr + ".log")
            report = json.load(open(exr[:-4] + ".json"))
            t = report["timings"]
            row[f"{ranks}x{threads}"] = {
                "wall": wall, "total": t["total"], "render": t["rows"] + t["clustering"] + t["columns"],
                "communication_seconds": report["communication"]["seconds"],
                "bytes_sent": report["communication"]["bytes_sent"]}
            exrs.append(exr)
            gather_points = report["width"] * report["height"]
        row["identical"] = filecmp.cmp(exrs[0], exrs[1], shallow=False)
        row["bytes_per_pixel"] = row["2x1"]["bytes_sent"] / gather_points
        rows.append(row)
        print(label, json.dumps(row), flush=True)
    return rows


def study(path, runs):
    with open(path, "w") as f:
        json.dump({"output": os.path.splitext(path)[0] + "_out", "runs": runs}, f)


def batches(mrcs, work):
    small = [{"id": f"small-{s}", "scene": CORNELL, "method": "mrcs", "width": 96, "mrcs-seed": s} for s in range(16)]
    large = [{"id": f"large-{k}", "scene": CORNELL, "method": "full", "width": 160, "seed": k} for k in range(3)]
    rows = []
    for label, runs in (("16 small runs (MRCS, 96², ~0.3 s each)", small), ("3 large runs (full, 160², ~5 s each)", large)):
        row = {"study": label}
        for mode, ranks, threads in (("one process", 1, 2), ("render", 2, 1), ("runs", 2, 1)):
            path = os.path.join(work, f"{label.split()[1]}_{mode.replace(' ', '_')}.json")
            study(path, runs)
            argv = [mrcs, "batch", path, "--force"] + ([] if ranks == 1 else ["--distribute", mode])
            row[mode] = launch(ranks, threads, argv, path + ".log")
        rows.append(row)
        print(label, json.dumps(row), flush=True)
    return rows


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--mrcs", default=os.path.join(ROOT, "build", "mrcs"))
    parser.add_argument("--out", default=os.path.join(ROOT, "docs", "cluster"))
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    with tempfile.TemporaryDirectory() as work:
        render_rows = renders(os.path.abspath(args.mrcs), work)
        batch_rows = batches(os.path.abspath(args.mrcs), work)
    with open(os.path.join(args.out, "mpi_table.json"), "w") as f:
        json.dump({"renders": render_rows, "batches": batch_rows}, f, indent=1)
    with open(os.path.join(args.out, "mpi_table.md"), "w") as f:
        f.write(analysis.mpi_table(render_rows, batch_rows))
    print(analysis.mpi_table(render_rows, batch_rows))


if __name__ == "__main__":
    main()
