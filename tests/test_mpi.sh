#!/usr/bin/env bash
# mrcs under mpirun -np 2 (docs/DESIGN.md section 10): renders, a study and failing ranks.
#   test_mpi.sh MRCS SCENES_DIR CASE   with CASE one of renders, passes, study, failing-rank, dead-rank
# Every render is compared byte for byte with the same render by one process.
set -euo pipefail
mrcs=$1 scenes=$2 case=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
# As root (CI) OpenMPI wants both; two ranks on a 2-core machine need --oversubscribe.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
mpi() { mpirun -np 2 --oversubscribe "$@"; }
cornell="$scenes/cornell_box.gltf"
fail() { echo "FAIL: $*" >&2; exit 1; }

case $case in
renders)
  # Full, MRCS (point and block rows, several seeds), random with bias compensation, Lightcuts,
  # LightSlice (point rows refined, block rows over seeds, bias compensation) and path (whole and sparse),
  # and some with --edge-spp: 1 process x 2 threads = 2 ranks x 1 thread.
  runs=("full --spp 2" "mrcs --rows 40 --columns 60" "mrcs --row-estimator block --rows 40 --columns 60 --seeds 2"
        "random --columns 80 --bias-compensation --clamp-distance 0.1" "lightcuts --lightcuts-error 0.05"
        "lightslice --slices 16 --columns 30 --slice-columns 60"
        "lightslice --row-estimator block --slices 16 --columns 30 --seeds 2"
        "lightslice --slices 16 --columns 30 --bias-compensation --clamp-distance 0.1" "path --spp 3"
        "path --spp 3 --pixels 300"
        "full --edge-spp 4" "mrcs --row-estimator block --rows 40 --columns 60 --edge-spp 4"
        "lightslice --slices 16 --columns 30 --edge-spp 4" "path --spp 2 --edge-spp 5")
  for k in "${!runs[@]}"; do
    read -r -a flags <<< "--method ${runs[$k]}"
    "$mrcs" render "$cornell" --width 40 --height 30 "${flags[@]}" --threads 2 -o "one$k.exr" > /dev/null
    mpi "$mrcs" render "$cornell" --width 40 --height 30 "${flags[@]}" --threads 1 -o "two$k.exr" > "two$k.log"
    cmp "one$k.exr" "two$k.exr" || fail "--method ${runs[$k]}: 2 ranks wrote another EXR than 1 process"
    cmp "one$k.png" "two$k.png" || fail "--method ${runs[$k]}: 2 ranks wrote another PNG"
    /usr/bin/python3 - "one$k.json" "two$k.json" <<'EOF'
import json, sys
one, two = (json.load(open(p)) for p in sys.argv[1:])
assert one["ranks"] == 1 and two["ranks"] == 2, (one["ranks"], two["ranks"])
assert one["shadow_rays"] == two["shadow_rays"], (one["shadow_rays"], two["shadow_rays"])
assert one["communication"]["bytes_sent"] == 0 and two["communication"]["bytes_sent"] > 0
assert one.get("seeds", {}).get("relative_rmse") == two.get("seeds", {}).get("relative_rmse")
EOF
    grep -q "ranks: 2" "two$k.log" || fail "the summary does not say it ran on 2 ranks"
  done
  ;;
passes)
  # Progressive passes dealt whole to the ranks (docs/DESIGN.md section 17), an odd count so that one
  # round leaves a rank idle: the same EXR (image, sums and header) as one process; and resumed.
  runs=("mrcs --rows 20 --columns 30 --passes 3 --jitter" "full --passes 4 --bias-compensation --area-samples 8"
        "lightcuts --lightcuts-error 0.05 --passes 3 --jitter")
  for k in "${!runs[@]}"; do
    read -r -a flags <<< "--method ${runs[$k]}"
    "$mrcs" render "$cornell" --width 24 --height 16 "${flags[@]}" --threads 2 -o "one$k.exr" > /dev/null 2>&1
    mpi "$mrcs" render "$cornell" --width 24 --height 16 "${flags[@]}" --threads 1 -o "two$k.exr" > /dev/null 2>&1
    cmp "one$k.exr" "two$k.exr" || fail "--method ${runs[$k]}: 2 ranks wrote another EXR than 1 process"
    /usr/bin/python3 - "one$k.json" "two$k.json" <<'EOF'
import json, sys
one, two = (json.load(open(p)) for p in sys.argv[1:])
assert one["shadow_rays"] == two["shadow_rays"], (one["shadow_rays"], two["shadow_rays"])
assert {p["rank"] for p in two["passes"]["per_pass"]} == {0, 1}, two["passes"]["per_pass"]
assert one["passes"]["relative_standard_error"] == two["passes"]["relative_standard_error"]
EOF
  done
  "$mrcs" render "$cornell" --width 24 --height 16 --method random --columns 30 --passes 2 -o half.exr > /dev/null 2>&1
  mpi "$mrcs" render "$cornell" --width 24 --height 16 --method random --columns 30 --passes 5 --resume half.exr \
    --threads 1 -o resumed.exr > /dev/null 2>&1
  "$mrcs" render "$cornell" --width 24 --height 16 --method random --columns 30 --passes 5 -o five.exr > /dev/null 2>&1
  cmp five.exr resumed.exr || fail "2 passes resumed to 5 under 2 ranks differ from 5 passes"
  ;;
study)
  # The same study without MPI, with each run on both ranks, and with runs dealt to the ranks.
  cat > study.json <<EOF
{"output": "out", "defaults": {"scene": "$cornell", "width": 32, "height": 24},
 "runs": [
  {"id": "full", "method": "full"},
  {"id": "mrcs-{columns}", "method": "mrcs", "rows": 30, "reference": "full", "sweep": {"columns": [20, 40, 80]}},
  {"id": "path", "method": "path", "spp": 2, "reference": "full"},
  {"id": "random", "method": "random", "columns": 50, "reference": "mrcs-20"}
 ]}
EOF
  "$mrcs" batch study.json --threads 2 2> /dev/null > /dev/null && mv out one
  mpi "$mrcs" batch study.json --threads 1 > /dev/null 2>&1 && mv out render
  mpi "$mrcs" batch study.json --threads 1 --distribute runs > /dev/null 2>&1 && mv out runs
  for mode in render runs; do
    for f in one/*.exr one/*.png; do
      cmp "$f" "$mode/$(basename "$f")" || fail "--distribute $mode: $(basename "$f") differs"
    done
    /usr/bin/python3 - one/results.csv "$mode/results.csv" <<'EOF'
import csv, sys
one, other = (list(csv.DictReader(open(p))) for p in sys.argv[1:])
assert len(one) == len(other) == 6
for a, b in zip(one, other):
    for key in a:
        if not key.startswith("time_"):
            assert a[key] == b[key], (a["id"], key, a[key], b[key])
EOF
  done
  # Resumed under MPI: nothing is rendered again.
  cp -r runs out
  mpi "$mrcs" batch study.json --threads 1 --distribute runs 2> resume.log > /dev/null
  grep -q "6 runs, 0 to render" resume.log || fail "a finished study rendered again under MPI"
  ;;
failing-rank)
  # Rank 1 cannot read its scene: the job fails with rank 1's message naming the file, nothing is written.
  mkdir out
  set +e
  mpirun -np 1 "$mrcs" render "$cornell" --width 32 -o out/x.exr : \
         -np 1 "$mrcs" render "$work/missing/scene.gltf" --width 32 -o out/x.exr > log 2>&1
  status=$?
  set -e
  [ $status -ne 0 ] || fail "the job succeeded though rank 1 could not read its scene"
  grep -q "mrcs: error: rank 1 of 2: .*missing/scene.gltf" log || { cat log; fail "no message from rank 1 naming the file"; }
  [ -z "$(ls -A out)" ] || fail "files were left: $(ls -A out)"
  ;;
dead-rank)
  # Rank 1 is killed in the middle of the render: the job ends non-zero and leaves no output.
  mkdir out
  flags=(render "$cornell" --width 96 --area-samples 256 --hemicube 16 -o out/x.exr --threads 1)
  set +e
  mpirun -np 1 "$mrcs" "${flags[@]}" : -np 1 timeout -s KILL 2 "$mrcs" "${flags[@]}" > log 2>&1
  status=$?
  set -e
  [ $status -ne 0 ] || fail "the job succeeded though rank 1 was killed"
  [ -z "$(ls -A out)" ] || fail "files were left: $(ls -A out)"
  ;;
*)
  fail "unknown case $case"
  ;;
esac
echo "ok: $case"
