#!/usr/bin/env bash
# Regenerates every study figure, table and plot in docs/ from a fresh clone: the report's Table 1
# and Figures 2-5, the row estimators against each other and the random baseline, LightSlice against
# them, and the images of docs/RESULTS.md. Renders go to out/studies/ (a study that was interrupted resumes there;
# pass --force to render everything again); what docs show is copied to docs/studies/.
# About an hour and a half on 2 cores, most of it studies/estimators.json and studies/lightslice.json.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
py=.venv/bin/python  # the venv of scripts/setup.sh, with the mrcs module
out=out/studies
docs=docs/studies
for study in table1 figures estimators results; do
  ./build/mrcs batch "studies/$study.json" "$@"
  mkdir -p "$docs/$study"
  cp "$out/$study/results.csv" "$out/$study/results.json" "$docs/$study/"
done

# Table 1: the report's times beside ours.
$py scripts/table1.py "$out/table1/results.csv" > "$docs/table1/table1.md"

# Figures 2-5: every image, and Figure 2's convergence.
cp "$out"/figures/*.png "$docs/figures/"
$py scripts/plot_study.py "$out/figures/results.csv" --x vpls --y relative_rmse --filter method=full --log \
  --title "Figure 2: full render against 41,753 VPLs" -o "$docs/figures/fig2_convergence.png"

# Estimators: error against columns per scene, error against time, the time to 2% and 1%.
for scene in cornell_box holed_wall; do
  $py scripts/plot_study.py "$out/estimators/results.csv" --x columns --y relative_rmse \
    --group method,row-estimator,rows --filter "scene=../scenes/$scene.gltf" --log \
    --title "$scene: error against columns, mean ± std over 16 MRCS seeds" \
    -o "$docs/estimators/error_vs_columns_$scene.png"
done
$py scripts/estimators_summary.py "$out/estimators/results.csv" --out "$docs/estimators"

# docs/RESULTS.md's images, and the error maps the docs show (|test - reference|).
cp "$out"/results/*.png "$docs/results/"
for pair in figures/fig4-sampled-150:fig4-all-1327 results/cornell-mrcs:cornell-levels1 \
    results/cornell-vpls-unclamped-4spp:cornell-path-1024spp results/demo-mrcs:demo-full \
    results/atrium-camera0-mrcs:atrium-camera0 results/atrium-camera1-mrcs:atrium-camera1 results/office-mrcs:office; do
  test=${pair%%:*} study=${pair%%/*}
  ./build/mrcs compare "$out/$test.exr" "$out/$study/${pair##*:}.exr" --error-map "$docs/${test}_error.png" > /dev/null
done
# LightSlice against MRCS, Lightcuts and random (16 seeds), its seconds again on one seed, the summary.
./build/mrcs batch studies/lightslice.json "$@"
./build/mrcs batch studies/lightslice_time.json "$@"
cp "$out/lightslice/results.csv" "$docs/lightslice/results.csv"
cp "$out/lightslice_time/results.csv" "$docs/lightslice/timings.csv"
$py scripts/lightslice_summary.py "$docs/lightslice/results.csv" --timings "$docs/lightslice/timings.csv" \
  --out "$docs/lightslice" --images "$out/lightslice" --hdr-flip
echo "reproduce: docs/studies/ regenerated"

# Each study's page (mrcs report, docs/DESIGN.md section 19): its runs beside their references, error
# maps, numbers and plots, in docs/studies/STUDY/report/ (open index.html). At most 6 runs a scene
# have their images there (each method's lowest error first), so a page stays small enough to commit.
shopt -s nullglob  # a study without plots yet has none to add
report() {  # STUDY [PLOT ...]
  local study=$1; shift
  ./build/mrcs report "studies/$study.json" -o "$docs/$study/report" --max-runs 6 ${1:+--plots "$@"}
}
report table1
report figures "$docs"/figures/fig2_convergence.png
report estimators "$docs"/estimators/*.png
report results
report lightslice "$docs"/lightslice/*.png
report lightslice_time
echo "reproduce: the study reports are in $docs/*/report/index.html"
