#!/usr/bin/env bash
# The equal-time study of docs/EQUAL_TIME.md from a fresh clone (it runs scripts/setup.sh first):
# renders studies/equal_time_large_SCENE.json with mrcs batch into out/equal_time_large/SCENE/ (an
# interrupted study resumes where it stopped; --force renders everything again): every method over the
# whole image at 512 to 640 pixels wide, with and without --edge-spp and each VPL method once
# progressive (--passes), against a sparse converged reference (the mean of its two halves, on 256 to
# 1024 sampled pixels), and the Cornell box at three sizes. It compares every run with the reference
# and every VPL method's run with the full render of the same VPLs, and writes the plots, crops and
# tables to docs/equal_time_large/ (summary.md), each scene's page to docs/equal_time_large/report/,
# and the verdict and scaling tables of docs/EQUAL_TIME.md. Each stage prints its wall-clock and CPU
# seconds (out/equal_time_large/stages.json). It takes about 100 minutes on two idle cores (the
# thumbnails study, 91), half of it the references.
#
#   bash scripts/equal_time.sh [--force] [SCENE ...]    SCENE: cornell_box holed_wall office atrium sunroom scaling
#   bash scripts/equal_time.sh --study thumbnails       the first study, on thumbnails (docs/equal_time/)
#
# On a shared machine run it under nice (nice -n 10 bash scripts/equal_time.sh): the seconds it
# measures are wall-clock seconds, and other work inflates them.
set -euo pipefail
cd "$(dirname "$0")/.."
start=$(date +%s)
bash scripts/setup.sh  # the dependencies and an up-to-date build/mrcs (fast when both are there)
.venv/bin/python scripts/equal_time.py all "$@"
echo "equal_time.sh: everything in $(( $(date +%s) - start )) s"
