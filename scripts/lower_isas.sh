#!/usr/bin/env bash
# Prints the Embree configs (isa=avx2, isa=sse4.2) that this CPU runs with another native packet
# width than its best ISA, one a line: what test.sh and CI force through MRCS_EMBREE_CONFIG
# (docs/DESIGN.md section 11) besides the default. An ISA as wide as the best runs the same kernels.
# Says on stderr what it leaves out and why. Needs build/mrcs.
set -euo pipefail
cd "$(dirname "$0")/.."
native_width() { MRCS_EMBREE_CONFIG="$1" ./build/mrcs --version 2>/dev/null | sed -n 's/.*(native \([0-9]*\)).*/\1/p'; }
best=$(native_width "")
[ -n "$best" ] || { echo "lower_isas.sh: ./build/mrcs --version fails" >&2; exit 1; }
for isa in avx2 sse4.2; do
  width=$(native_width "isa=$isa")
  if [ -z "$width" ]; then echo "lower_isas.sh: this CPU does not run isa=$isa" >&2
  elif [ "$width" = "$best" ]; then echo "lower_isas.sh: isa=$isa is as wide as this CPU's best ($width lanes)" >&2
  else echo "isa=$isa"; fi
done
