#!/usr/bin/env bash
# The equal-time study of docs/EQUAL_TIME.md from a fresh clone (it runs scripts/setup.sh first):
# renders studies/equal_time_SCENE.json with mrcs batch into out/equal_time/SCENE/ (an interrupted
# study resumes where it stopped; --force renders everything again), compares every run with the
# converged reference (the mean of its two halves) and every MRCS and random run with the full render
# of the same VPLs, and writes the plots, crops and tables to docs/equal_time/ and the generated parts
# of docs/EQUAL_TIME.md. Each stage prints its wall-clock and CPU seconds (out/equal_time/stages.json).
#
#   bash scripts/equal_time.sh [--force] [SCENE ...]    SCENE: cornell_box holed_wall office atrium sunroom
#
# On a shared machine run it under nice (nice -n 10 bash scripts/equal_time.sh): the seconds it
# measures are wall-clock seconds, and other work inflates them.
set -euo pipefail
cd "$(dirname "$0")/.."
start=$(date +%s)
bash scripts/setup.sh  # the dependencies and an up-to-date build/mrcs (fast when both are there)
.venv/bin/python scripts/equal_time.py all "$@"
echo "equal_time.sh: everything in $(( $(date +%s) - start )) s"
