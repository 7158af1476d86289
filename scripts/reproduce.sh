#!/usr/bin/env bash
# Regenerates every study figure, table and plot in docs/ from a fresh clone: the report's Table 1
# and Figures 2-5, the row estimators against each other and the random baseline, LightSlice and
# Lightcuts against them, and the images of docs/RESULTS.md, each study with its page (mrcs report).
# Renders go to out/studies/ (a study that was interrupted resumes there; pass --force to render
# everything again); what docs show is copied to docs/studies/.
#
#   bash scripts/reproduce.sh [--force] [STUDY ...]
#
# STUDY: table1 table1_glossy figures estimators results lightslice lightcuts (default: all of them, in
# that order).
# All of them take about two hours and a quarter on 2 cores, most of it estimators, lightslice and
# lightcuts (each stage prints its seconds).
set -euo pipefail
cd "$(dirname "$0")/.."
all=(table1 table1_glossy figures estimators results lightslice lightcuts)
batch_flags=() studies=()
for a in "$@"; do
  if [[ $a == -* ]]; then batch_flags+=("$a")
  elif [[ " ${all[*]} " == *" $a "* ]]; then studies+=("$a")
  else echo "reproduce.sh: unknown study '$a' (one of: ${all[*]})" >&2; exit 2
  fi
done
[ ${#studies[@]} -gt 0 ] || studies=("${all[@]}")
bash scripts/setup.sh
py=.venv/bin/python  # the venv of scripts/setup.sh, with the mrcs module
out=out/studies
docs=docs/studies

batch() {  # STUDY [FILE ...]: render it and copy its results.csv (and the FILEs of its output) to docs/studies/STUDY/
  local study=$1; shift
  ./build/mrcs batch "studies/$study.json" ${batch_flags[@]+"${batch_flags[@]}"}
  mkdir -p "$docs/$study"
  cp "$out/$study/results.csv" "${@/#/$out/$study/}" "$docs/$study/"
}

# Each study's page (mrcs report, docs/DESIGN.md section 19): its runs beside their references, error
# maps, numbers and plots, in docs/studies/STUDY/report/ (open index.html). At most 6 runs a scene
# have their images there (each method's lowest error first), so a page stays small enough to commit.
report() {  # STUDY [PLOT ...]
  local study=$1; shift
  ./build/mrcs report "studies/$study.json" -o "$docs/$study/report" --max-runs 6 ${1:+--plots "$@"}
}

paper_table() {  # STUDY: Table 1's runs, the report's times beside ours.
  batch "$1" results.json
  $py scripts/table1.py "$out/$1/results.csv" > "$docs/$1/table1.md"
  report "$1"
}
table1() { paper_table table1; }
table1_glossy() { paper_table table1_glossy; }  # the same runs on the glossy Cornell box, with its glTF materials

figures() {  # Figures 2-5: every image, and Figure 2's convergence.
  batch figures results.json
  cp "$out"/figures/*.png "$docs/figures/"
  $py scripts/plot_study.py "$out/figures/results.csv" --x vpls --y relative_rmse --filter method=full --log \
    --title "Figure 2: full render against the largest VPL set (--area-samples 280 --hemicube 8)" -o "$docs/figures/fig2_convergence.png"
  ./build/mrcs compare "$out/figures/fig4-sampled-150.exr" "$out/figures/fig4-all-1327.exr" \
    --error-map "$docs/figures/fig4-sampled-150_error.png" > /dev/null
  report figures "$docs"/figures/fig2_convergence.png
}

estimators() {  # Error against columns per scene, error against time, the time to 2% and 1%.
  batch estimators results.json
  for scene in cornell_box holed_wall; do
    $py scripts/plot_study.py "$out/estimators/results.csv" --x columns --y relative_rmse \
      --group method,row-estimator,rows --filter "scene=../scenes/$scene.gltf" --log \
      --title "$scene: error against columns, mean ± std over 16 MRCS seeds" \
      -o "$docs/estimators/error_vs_columns_$scene.png"
  done
  $py scripts/estimators_summary.py "$out/estimators/results.csv" --out "$docs/estimators"
  report estimators "$docs"/estimators/*.png
}

results() {  # docs/RESULTS.md's images, and the error maps it shows (|test - reference|).
  batch results results.json
  cp "$out"/results/*.png "$docs/results/"
  for pair in cornell-mrcs:cornell-levels1 cornell-vpls-unclamped-4spp:cornell-path-1024spp demo-mrcs:demo-full \
      atrium-camera0-mrcs:atrium-camera0 atrium-camera1-mrcs:atrium-camera1 office-mrcs:office; do
    ./build/mrcs compare "$out/results/${pair%%:*}.exr" "$out/results/${pair##*:}.exr" \
      --error-map "$docs/results/${pair%%:*}_error.png" > /dev/null
  done
  report results
}

lightslice() {  # LightSlice against MRCS, Lightcuts and random (16 seeds), its seconds again on one seed.
  batch lightslice
  ./build/mrcs batch studies/lightslice_time.json ${batch_flags[@]+"${batch_flags[@]}"}
  cp "$out/lightslice_time/results.csv" "$docs/lightslice/timings.csv"
  $py scripts/lightslice_summary.py "$docs/lightslice/results.csv" --timings "$docs/lightslice/timings.csv" \
    --out "$docs/lightslice" --images "$out/lightslice" --hdr-flip
  report lightslice "$docs"/lightslice/*.png
  report lightslice_time
}

lightcuts() {  # Lightcuts against MRCS and random on the same VPLs, and its cut maps at its default ε.
  batch lightcuts
  $py scripts/estimators_summary.py "$out/lightcuts/results.csv" --out "$docs/lightcuts" --targets 0.05,0.02,0.01
  local lambert=(--materials lambert --method lightcuts --lightcuts-error 0.02)
  ./build/mrcs render scenes/office.gltf "${lambert[@]}" --area-samples 1 --width 320 --height 200 \
    --cut-map "$docs/lightcuts/cut_map_office.png" --png "$docs/lightcuts/office_lightcuts_e0.02.png" \
    -o "$out/lightcuts/cut_map_office.exr"
  ./build/mrcs render scenes/atrium.gltf "${lambert[@]}" --env scenes/sky.hdr --exposure 1 --width 320 --height 180 \
    --cut-map "$docs/lightcuts/cut_map_atrium.png" --png "$docs/lightcuts/atrium_lightcuts_e0.02.png" \
    -o "$out/lightcuts/cut_map_atrium.exr"
  report lightcuts "$docs"/lightcuts/error_vs_time_*.png
}

for study in "${studies[@]}"; do
  start=$(date +%s)
  "$study"
  echo "reproduce: $study in $(( $(date +%s) - start )) s; its page is $docs/$study/report/index.html"
done
