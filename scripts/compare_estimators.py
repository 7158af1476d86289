#!/usr/bin/python3
"""Compares MRCS's two row estimators, point and block, over many MRCS seeds on one VPL set.

    scripts/compare_estimators.py --equal rows     # same row counts r: point vs block (K pixels a row)
    scripts/compare_estimators.py --equal budget   # same row shadow rays: point with K r rows vs block with r

Each configuration is rendered with `mrcs render --method mrcs --seeds S` against one full render
(the ground truth, rendered once); the relative RMSE of every seed goes to OUT/NAME.json and the
mean +- std to a plot OUT/NAME.png. Run from the repository after scripts/setup.sh.
"""
import argparse
import json
import os
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
MRCS = os.path.join(ROOT, "build", "mrcs")


def run(args):
    print("+ " + " ".join(args), file=sys.stderr)
    subprocess.run(args, check=True, stdout=subprocess.DEVNULL)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--equal", choices=["rows", "budget"], required=True)
    p.add_argument("--scene", default=os.path.join(ROOT, "scenes", "cornell_box.gltf"))
    p.add_argument("--camera", type=int, default=0)
    p.add_argument("--size", default="128x128", help="image size WxH")
    p.add_argument("--rows", default="25,50,100,200,400", help="row counts r to try")
    p.add_argument("--block-samples", type=int, default=4, help="K: pixels averaged per block row")
    p.add_argument("--columns", type=int, default=300)
    p.add_argument("--seeds", type=int, default=16)
    p.add_argument("--vpl-flags", default="--area-samples 64 --hemicube 8", help="VPL flags, as for mrcs render")
    p.add_argument("--out", default=os.path.join(ROOT, "out", "estimators"))
    a = p.parse_args()
    os.makedirs(a.out, exist_ok=True)
    width, height = a.size.split("x")
    common = [a.scene, "--width", width, "--height", height, "--camera", str(a.camera)] + a.vpl_flags.split()
    reference = os.path.join(a.out, "full.exr")
    run([MRCS, "render"] + common + ["--method", "full", "-o", reference])

    k = a.block_samples
    results = {"point": [], "block": []}
    for r in [int(x) for x in a.rows.split(",")]:
        configs = {"block": (r, ["--row-estimator", "block", "--block-samples", str(k)])}
        # Equal rows: point gets r rows; equal budget: point gets the K r rows that cost as many rays.
        configs["point"] = (r if a.equal == "rows" else k * r, ["--row-estimator", "point"])
        for name, (rows, flags) in configs.items():
            stem = os.path.join(a.out, "%s_r%d" % (name, rows))
            run([MRCS, "render"] + common + flags + [
                "--method", "mrcs", "--rows", str(rows), "--columns", str(a.columns), "--seeds", str(a.seeds),
                "--reference", reference, "-o", stem + ".exr"])
            with open(stem + ".json") as f:
                report = json.load(f)
            results[name].append({"rows": rows, "row_shadow_rays": report["shadow_rays"]["rows"],
                                  "relative_rmse": report["seeds"]["relative_rmse"],
                                  "mean": report["seeds"]["mean"], "std": report["seeds"]["std"]})

    name = "equal_" + a.equal
    with open(os.path.join(a.out, name + ".json"), "w") as f:
        json.dump({"settings": vars(a), "results": results}, f, indent=1)
    fig, ax = plt.subplots(figsize=(6, 4))
    for est, colour in (("point", "tab:blue"), ("block", "tab:orange")):
        xs = [e["rows"] if a.equal == "rows" else e["row_shadow_rays"] for e in results[est]]
        label = est if est == "point" else "block (K = %d)" % k
        ax.errorbar(xs, [e["mean"] for e in results[est]], yerr=[e["std"] for e in results[est]], marker="o",
                    capsize=3, color=colour, label=label)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("rows r" if a.equal == "rows" else "shadow rays spent on rows")
    ax.set_ylabel("relative RMSE against the full render")
    ax.set_title("%s, %d columns, %d seeds each" % (os.path.basename(a.scene), a.columns, a.seeds))
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, name + ".png"), dpi=120)
    for est in ("point", "block"):
        for e in results[est]:
            print("%-6s rows %5d  row rays %10d  relative RMSE %.4f +- %.4f" % (
                est, e["rows"], e["row_shadow_rays"], e["mean"], e["std"]))
    print("wrote " + os.path.join(a.out, name + ".png"))


if __name__ == "__main__":
    main()
