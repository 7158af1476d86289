"""One VPL set of the Cornell box: the full render (the ground truth), then MRCS with point rows and
with block rows and the random baseline over seeds; their error against it as a table and a plot.
    .venv/bin/python examples/error_analysis.py [PLOT.png]"""
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import mrcs

scene = mrcs.load(os.path.join(os.path.dirname(__file__), "..", "scenes", "cornell_box.gltf"))
vpls = dict(width=128, area_samples=32, hemicube=[8], levels=1)  # every render below shares these VPLs
full = mrcs.render(scene, method="full", **vpls)
columns, seeds = [100, 300, 1000], range(1, 5)
estimators = {"MRCS, point rows": dict(method="mrcs", row_estimator="point"),
              "MRCS, block rows": dict(method="mrcs", row_estimator="block", block_samples=4),
              "random": dict(method="random")}
error = {name: np.array([[mrcs.compare(mrcs.render(scene, columns=c, mrcs_seed=s, **flags, **vpls), full)["relative_rmse"]
                          for s in seeds] for c in columns]) for name, flags in estimators.items()}

print(f"{full.report['vpls']} VPLs: relative RMSE against the full render, mean ± std over {len(seeds)} seeds")
print(f"{'columns':18}" + "".join(f"{c:>18}" for c in columns))
for name, e in error.items():
    print(f"{name:18}" + "".join(f"{m:>10.4f} ± {s:.4f}" for m, s in zip(e.mean(1), e.std(1))))
    plt.errorbar(columns, e.mean(1), e.std(1), label=name, capsize=3, marker="o")
plt.xscale("log"), plt.yscale("log"), plt.xlabel("columns (shadow rays per pixel)"), plt.ylabel("relative RMSE")
plt.title(f"Cornell box, {full.report['vpls']} VPLs"), plt.legend(), plt.grid(True, which="both", alpha=0.3)
plt.savefig(sys.argv[1] if len(sys.argv) > 1 else "error_analysis.png", dpi=100)
