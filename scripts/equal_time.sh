#!/usr/bin/env bash
# The equal-time study of docs/EQUAL_TIME.md from a fresh clone, after the build (bash scripts/setup.sh,
# or cmake -S . -B build && cmake --build build): renders studies/equal_time_SCENE.json with mrcs batch
# into out/equal_time/SCENE/ (an interrupted study resumes where it stopped; --force renders everything
# again), compares every MRCS and random run with the full render of the same VPLs, and writes the
# plots, crops and tables to docs/equal_time/ and the generated parts of docs/EQUAL_TIME.md.
# Each stage prints its wall-clock and CPU seconds (kept in out/equal_time/stages.json for the doc).
#
#   bash scripts/equal_time.sh [--force] [SCENE ...]    SCENE: cornell_box holed_wall office atrium sunroom
#
# On a shared machine run it under nice (nice -n 10 bash scripts/equal_time.sh): the seconds it
# measures are wall-clock seconds, and other work inflates them.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -x build/mrcs ]; then
  echo "equal_time.sh: build/mrcs is missing; build first (cmake -S . -B build && cmake --build build -j2)" >&2
  exit 1
fi
start=$(date +%s)
/usr/bin/python3 scripts/equal_time.py all "$@"
echo "equal_time.sh: everything in $(( $(date +%s) - start )) s"
