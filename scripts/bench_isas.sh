#!/usr/bin/env bash
# docs/BENCHMARKS.md's per-ISA tables: `mrcs bench` (the full render against raw Embree over the
# same packets) at each ISA this CPU runs and each packet width, and `mrcs bench --case mrcs` (the
# paper's scale) at each ISA; every JSON names its CPU, ISA and width. Writes docs/bench/*.json
# and prints the tables. Run on a quiet machine (about 25 minutes on 2 cores of an AVX2 CPU).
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
/usr/bin/python3 - "$out" <<'PY'
import glob, json, sys
rows = [json.load(open(f)) for f in sorted(glob.glob(sys.argv[1] + "/full-*.json"))]
print("| CPU | ISA (config) | native width | packets | full render Mrays/s | raw Embree Mrays/s | full / raw |")
print("| --- | --- | ---: | --- | ---: | ---: | ---: |")
for r in rows:
    e = r["embree"]
    print("| %s | %s | %d | %d-wide (%s) | %.2f | %.2f | %.1f%% |" % (
        r["cpu"], e["config"] or "best", e["native_width"], e["packet_width"], r["raw_embree"]["call"],
        r["full_render"]["mrays_per_s"], r["raw_embree"]["mrays_per_s"], 100 * r["fraction_of_raw"]))
rows = [json.load(open(f)) for f in sorted(glob.glob(sys.argv[1] + "/mrcs-*.json"))]
if rows:
    print()
    print("| CPU | ISA (config) | packets | rows s | clustering s | columns s | MRCS s | full render s (extrapolated) | speed-up | error on sampled tiles |")
    print("| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    for r in rows:
        m, e = r["mrcs"], r["embree"]
        print("| %s | %s | %d | %.2f | %.2f | %.2f | %.2f | %.0f | %.1fx | %.2f%% |" % (
            r["cpu"], e["config"] or "best", e["packet_width"], m["rows_seconds"], m["clustering_seconds"],
            m["columns_seconds"], m["seconds"], r["full_render"]["extrapolated_seconds"], r["speedup"],
            100 * r["error_on_sampled_tiles"]["relative_rmse"]))
PY
