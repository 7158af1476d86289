"""The analysis of studies (docs/DESIGN.md section 16): what scripts/ makes of `mrcs batch` results,
as functions. Every relative RMSE is mrcs.compare's (the C++ metrics); this package reads, groups,
tabulates and plots. By concept:

    io           EXRs (OpenEXR's Python package), results.csv, JSON; atomic writes, the doc's blocks
    results      a results.csv's cells, filters and groups; a study's runs from their reports
    metrics      HDR-FLIP beside mrcs.compare, errors of EXR files, cached compares
    curves       error against cost: costs to targets, errors at a cost, frontiers, crossings
    plots        the figures
    estimators   the methods at equal cost (scripts/estimators_summary.py)
    lightslice   LightSlice against MRCS (scripts/lightslice_summary.py)
    paper_table  the report's Table 1 beside ours (scripts/table1.py)
    cluster      MPI's table (scripts/mpi_table.py)
    bench        the per-ISA tables of `mrcs bench` (scripts/bench_tables.py)
    demo         scripts/demo.sh's summary line
    study_report the study's web page (`mrcs report`, report()), its viewer in report_page/
    equal_time   the equal-time studies (scripts/equal_time.py; a package of its own)
    floor        the floor taken apart per scene (scripts/floor_table.py; `from mrcs.analysis import floor`)
    glossy       the roughness study (scripts/glossy_study.py; `from mrcs.analysis import glossy`)

What scripts/ and python/tests call (all but the figures' and equal_time's helpers) is importable
from mrcs.analysis itself."""
from .bench import bench_tables
from .cluster import mpi_table
from .curves import at_equal_cost, cost_to, crossings, error_at, frontier, time_to
from .demo import demo_summary
from .estimators import estimators_summary, method_label, setting
from .io import (atomic_write, mean_exr, read_exr, read_json, read_results, replace_block, write_csv,
                 write_text)
from .lightslice import LIGHTSLICE_PAIRS, lightslice_summary
from .metrics import cached_compares, errors, hdr_flip, hdr_flip_map, layer_errors, run_flips
from .paper_table import TABLE1_PAPER, TABLE1_REPORT, table1
from .plots import plot_error_vs_time, plot_study, pyplot, side_by_side
from .results import (ReportError, Run, as_number, cell, filter_rows, load_runs, matches, render_seconds,
                      setting_id, sort_key, study_output, study_points, with_cells)
from .study_report import report

__all__ = ["LIGHTSLICE_PAIRS", "TABLE1_PAPER", "TABLE1_REPORT", "ReportError", "Run", "as_number", "at_equal_cost",
           "atomic_write", "bench_tables", "cached_compares", "cell", "cost_to", "crossings", "demo_summary",
           "error_at", "errors", "estimators_summary", "filter_rows", "frontier", "hdr_flip", "hdr_flip_map", "layer_errors",
           "lightslice_summary", "load_runs", "matches", "mean_exr", "method_label", "mpi_table",
           "plot_error_vs_time", "plot_study", "pyplot", "read_exr", "read_json", "read_results",
           "render_seconds", "replace_block", "report", "run_flips", "setting", "setting_id", "side_by_side", "sort_key",
           "study_output", "study_points", "table1", "time_to", "with_cells", "write_csv", "write_text"]
