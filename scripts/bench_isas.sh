#!/usr/bin/env bash
# docs/BENCHMARKS.md's per-ISA tables: `mrcs bench` (the full render against raw Embree over the
# same packets) at each ISA this CPU runs and each packet width, and `mrcs bench --case mrcs` (the
# paper's scale) at each ISA; every JSON names its CPU, ISA and width. Writes docs/bench/*.json
# and prints the tables. Run on a quiet machine (about 7 minutes on 2 cores of an AVX2 CPU, once built).
# --quick: the full-render case only.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
out=docs/bench
mkdir -p "$out"
configs=("" $(bash scripts/lower_isas.sh))
for config in "${configs[@]}"; do
  name=${config#isa=}; name=${name:-best}
  for width in 4 8 16; do
    MRCS_EMBREE_CONFIG="$config" MRCS_PACKET_WIDTH=$width ./build/mrcs bench --json "$out/full-$name-w$width.json"
  done
  [ "${1:-}" = "--quick" ] || MRCS_EMBREE_CONFIG="$config" ./build/mrcs bench --case mrcs --json "$out/mrcs-$name.json"
done
.venv/bin/python scripts/bench_tables.py "$out"
