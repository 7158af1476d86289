#!/usr/bin/env bash
# The main job: set up, then render the Cornell box twice from the same 10k VPLs, exactly (every
# pixel against every VPL: the ground truth) and with MRCS (300 rows, 900 columns), and compare.
# Writes EXR, PNG, overlay and JSON report of each to out/ and prints the error and timings, then
# the page of both (mrcs report: out/report/index.html) and its path.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
mkdir -p out
scene=scenes/cornell_box.gltf
vpl_flags=(--width 256 --height 256 --area-samples 72 --hemicube 8 --levels 1)
echo "== ground truth: the full VPL sum"
./build/mrcs render "$scene" "${vpl_flags[@]}" --method full -o out/full.exr --overlay out/full_vpls.png
echo "== MRCS: 300 point rows, 900 representative columns"
./build/mrcs render "$scene" "${vpl_flags[@]}" --method mrcs --rows 300 --columns 900 \
  -o out/mrcs.exr --overlay out/mrcs_representatives.png --reference out/full.exr
echo "== MRCS against the ground truth"
./build/mrcs compare out/mrcs.exr out/full.exr --error-map out/mrcs_error.png
.venv/bin/python -c 'import json; from mrcs import analysis
print(analysis.demo_summary(*(json.load(open("out/%s.json" % n)) for n in ("full", "mrcs"))))'
echo "outputs in out/: full.{exr,png,json}, mrcs.{exr,png,json}, full_vpls.png, mrcs_representatives.png, mrcs_error.png"
echo "== the report: both images, zoom, exposure, error maps (open it in a browser)"
./build/mrcs report out/mrcs.json -o out/report
