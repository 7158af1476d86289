"""docs/BENCHMARKS.md's per-ISA tables from `mrcs bench --json` (scripts/bench_tables.py)."""
from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Any


def bench_tables(full_runs: Iterable[Mapping[str, Any]], mrcs_runs: Sequence[Mapping[str, Any]]) -> list[str]:
    """docs/BENCHMARKS.md's per-ISA tables as Markdown lines, from `mrcs bench --json` outputs:
    the full render against raw Embree (full_runs), then MRCS at the paper's scale (mrcs_runs)."""
    lines = ["| CPU | ISA (config) | native width | packets | full render Mrays/s | raw Embree Mrays/s | full / raw |",
             "| --- | --- | ---: | --- | ---: | ---: | ---: |"]
    for r in full_runs:
        e = r["embree"]
        lines.append("| %s | %s | %d | %d-wide (%s) | %.2f | %.2f | %.1f%% |" % (
            r["cpu"], e["config"] or "best", e["native_width"], e["packet_width"], r["raw_embree"]["call"],
            r["full_render"]["mrays_per_s"], r["raw_embree"]["mrays_per_s"], 100 * r["fraction_of_raw"]))
    if mrcs_runs:
        lines += ["", "| CPU | ISA (config) | packets | rows s | clustering s | columns s | MRCS s | "
                  "full render s (extrapolated) | speed-up | error on sampled tiles |",
                  "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
        for r in mrcs_runs:
            m, e = r["mrcs"], r["embree"]
            lines.append("| %s | %s | %d | %.2f | %.2f | %.2f | %.2f | %.0f | %.1fx | %.2f%% |" % (
                r["cpu"], e["config"] or "best", e["packet_width"], m["rows_seconds"], m["clustering_seconds"],
                m["columns_seconds"], m["seconds"], r["full_render"]["extrapolated_seconds"], r["speedup"],
                100 * r["error_on_sampled_tiles"]["relative_rmse"]))
    return lines
