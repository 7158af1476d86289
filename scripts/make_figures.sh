#!/usr/bin/env bash
# Renders the figures of docs/RESULTS.md into docs/images/ (about 10 minutes on 2 cores).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
out=docs/images
mkdir -p "$out" out/figures
m=./build/mrcs
cb=scenes/cornell_box.gltf

# Cornell box, one and two bounce levels, ground truth at the default clamping.
$m render $cb --levels 1 -o out/figures/cornell_l1.exr --png $out/cornell_levels1.png --overlay $out/cornell_levels1_vpls.png
$m render $cb --width 384 --height 384 --levels 2 --area-samples 32 --hemicube 8,2 \
  -o out/figures/cornell_l2.exr --png $out/cornell_levels2.png --overlay $out/cornell_levels2_vpls.png
# MRCS of the level-1 image, 300 rows and 900 columns, and its error.
$m render $cb --levels 1 --method mrcs -o out/figures/cornell_mrcs.exr --png $out/cornell_mrcs.png \
  --overlay $out/cornell_mrcs_representatives.png
$m compare out/figures/cornell_mrcs.exr out/figures/cornell_l1.exr --json --error-map $out/cornell_mrcs_error.png \
  > $out/cornell_mrcs_error.json
# The VPL render against the path tracer: the same transport, unclamped, box-filtered pixels.
$m render $cb --width 256 --height 256 --spp 16 --clamp-distance 0 -o out/figures/cornell_vpl_noclamp.exr \
  --png $out/cornell_vpl_noclamp.png
$m render $cb --width 256 --height 256 --spp 1024 --method path --max-bounces 1 -o out/figures/cornell_path.exr \
  --png $out/cornell_path.png
$m compare out/figures/cornell_vpl_noclamp.exr out/figures/cornell_path.exr --json \
  --error-map $out/cornell_vpl_vs_path_error.png > $out/cornell_vpl_vs_path.json
# Holed wall (the report's Figure 5): MRCS representatives seen from both cameras.
for cam in 0 1; do
  $m render scenes/holed_wall.gltf --camera $cam --hemicube 48 --method mrcs --columns 300 \
    -o out/figures/holed_wall_$cam.exr --png $out/holed_wall_camera$cam.png \
    --overlay $out/holed_wall_camera${cam}_representatives.png --report out/figures/holed_wall_$cam.json
done
/usr/bin/python3 - <<'PY'
import json
for cam in (0, 1):
    r = json.load(open("out/figures/holed_wall_%d.json" % cam))
    print("holed_wall camera %d: representatives by material %s" % (cam, r["mrcs"]["representatives"]["per_material"]))
PY
