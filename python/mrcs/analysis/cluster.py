"""docs/cluster/mpi_table.md: MPI's renders and batches as scripts/mpi_table.py measured them."""
from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any


def mpi_table(render_rows: Iterable[Mapping[str, Any]], batch_rows: Iterable[Mapping[str, Any]]) -> str:
    """docs/cluster/mpi_table.md from the renders and batches scripts/mpi_table.py measured (its .json)."""
    lines = ["| render | 1 rank × 2 threads | 2 ranks × 1 thread | of which communicating | sent | bytes per pixel | EXR identical |",
             "| --- | ---: | ---: | ---: | ---: | ---: | :---: |"]
    for r in render_rows:
        one, two = r["1x2"], r["2x1"]
        lines.append(f"| {r['case']} | {one['total']:.2f} s | {two['total']:.2f} s | {two['communication_seconds']:.3f} s | "
                     f"{two['bytes_sent'] / 1e6:.2f} MB | {r['bytes_per_pixel']:.1f} | {'yes' if r['identical'] else 'NO'} |")
    lines += ["", "| study (wall seconds) | one process × 2 threads | `--distribute render`, 2 ranks × 1 | `--distribute runs`, 2 ranks × 1 |",
              "| --- | ---: | ---: | ---: |"]
    for b in batch_rows:
        lines.append(f"| {b['study']} | {b['one process']:.1f} | {b['render']:.1f} | {b['runs']:.1f} |")
    return "\n".join(lines) + "\n"
