#!/usr/bin/env bash
# The main job: set up, then render the Cornell box exactly (every pixel against every VPL) and
# with the path tracer, and compare them. Outputs go to out/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
mkdir -p out
scene=scenes/cornell_box.gltf
./build/mrcs render "$scene" --width 256 --height 256 --spp 4 --levels 1 --clamp-distance 0 \
  -o out/full.exr --overlay out/full_vpls.png
./build/mrcs render "$scene" --width 256 --height 256 --method path --spp 64 --max-bounces 1 -o out/path.exr
echo "full VPL render against the path tracer (same transport, unclamped):"
./build/mrcs compare out/full.exr out/path.exr --error-map out/full_vs_path.png
