"""The equal-time analysis of docs/EQUAL_TIME.md (scripts/equal_time.py is its command line): how close
to the converged image each method gets in a given time.

Three studies (STUDIES, Layout(root, study)): "thumbnails", the first, described below, and "large",
studies/equal_time_large_SCENE.json into docs/equal_time_large/ and the doc's `large:` blocks: the
same runs and analysis over whole images of 512 to 640 pixels wide against a sparse reference
(`--pixels`: each error on its sampled pixels, with its standard error; no edge split and no
HDR-FLIP, which need the whole reference), with --edge-spp and progressive runs as curves of
their own, a verdict table, and studies/equal_time_large_scaling.json's seconds against pixels (scaling()).
The third, "glossy", is the large one's analysis of studies/equal_time_glossy_SCENE.json, the glossy
scenes with their glTF materials (docs/DESIGN.md section 18), into docs/equal_time_glossy/ and the doc's
`glossy:` blocks.

Every study studies/equal_time_SCENE.json (docs/DESIGN.md section 9) renders, at one bounce (`levels 1`
against `max-bounces 1`):
  ref, ref-twin     the converged reference's two halves: --method path, the same spp, two seeds.
                    The reference is their mean, its noise relative_rmse(twin, ref) / 2; an error
                    under ten times that noise is not told apart from it: the run counts as reaching
                    that floor, no lower.
  path-*            the path tracer, a sweep of --spp (seed 3: independent of both references).
  full-*            the full VPL render, a sweep of the VPL count, at --spp 1 (pixel centres) and 4.
  mrcs-point-*, mrcs-block-*, random-*
                    MRCS's two row estimators and the random baseline on the same VPL sets and
                    gather points, a sweep of --columns (rows at the default 300).
  *-pK              progressive runs (`passes: K`, docs/DESIGN.md section 17, e.g. with --jitter and
                    --bias-compensation; `reference: ref` needed, and not resumed): K independent VPL
                    sets averaged, each a curve of its own (label + results.PASSES_SUFFIX, dotted): a
                    point after each pass. The last pass is the run, measured as any run; before it,
                    the report's error after that pass against ref, less that half's noise:
                    e² = e_half² − twin²/4 (the twin's error against ref holds two halves' noise, the
                    merged reference's is a quarter of it), the noise floor applied as to any run.
                    The curve is read settled: a pass's error is the largest of its own and every
                    later pass's (a lucky pass can dip and the run climb back: a target counts as
                    reached once the run stays under it; the passes CSV has both).
Every run has `reference: ref` (the batch's error, against one half); analyse() measures each against
the merged reference instead, and for MRCS and random adds a second error, against the full render
of the same VPLs and gather points (mrcs.compare on the EXRs read by mrcs.analysis.read_exr, cached
in the study's output as vs_reference.json and vs_full.json): the gap between the two is the VPL
approximation's own bias, the dashed curve MRCS's own error.

Seconds plotted (`render seconds`): for the path tracer its `columns` (all of its rays, camera rays
included); for the VPL methods `vpls` + `gather` + `rows` + `clustering` + `columns` (+ `compensation`
with --bias-compensation): shooting the VPLs and tracing the gather points are charged in full to
every run that uses them, although the batch makes each VPL set and gather-point set once and reuses
it (the reused runs report 0 for it: the analysis takes the seconds from the run that made it, and
which runs share a set from their reports' `cache_keys`; a VPL run's report without them is an error
naming it, made by a build before them). A progressive run is charged its own timings (its
passes' sums: each pass makes its own VPL set and gather points, shared with no run), and the
point after pass k that times the share of its passes' seconds up to k. Left out: `load` and
`bvh` (the same for every method of a scene) and writing the outputs and comparing (not rendering).

Writes docs/equal_time/: SCENE_error_vs_time.png, SCENE_crops.png, SCENE_points.csv (every run; a
progressive one as its last pass), SCENE_passes.csv (where the scene has progressive runs: each
pass's seconds so far, its error against the merged reference, settled, and against ref, and the
report's relative standard error), summary.csv (per scene and method, a progressive run's label its own:
best error, time to each of TARGETS), crossings.csv, spp.csv, summary.json, summary.md (every
scene's tables and verdict, and the stages' seconds), and the generated blocks of docs/EQUAL_TIME.md
(tables.DOC_BLOCKS, between `<!-- generated:NAME -->` and `<!-- end:NAME -->`): the verdict table,
and the large study's scaling table. With hdr_flip=True every run's HDR-FLIP against the merged reference is measured too: a column of the points CSVs and of the tables, and
best_hdr_flip in summary.csv. Each stage's wall-clock and CPU seconds are kept in
out/equal_time/stages.json for the doc.

The modules: study (the scenes, Layout, batches, the runs' charged seconds), measure (the compares,
edges, frontiers, figures, scaling and analyse()), tables (the CSVs, Markdown and the doc's blocks).
"""
from .measure import (analyse, analyse_scene, compare_with_full, compare_with_reference, edge_analysis, pass_points,
                      scaling, target_times)
from .study import (METHODS, SCALING, SCALING_SCENE, SCENES, STUDIES, TARGETS, Layout, Stopwatch, charge_seconds,
                    load_study, mrcs_batch, record_stage, run_batch, target_key)
from .tables import (DOC_BLOCKS, VERDICT_TARGETS, markdown, path_time, points_csv, scaling_markdown, stage_table,
                     verdict, verdict_table, write_summaries)

__all__ = ["DOC_BLOCKS", "METHODS", "SCALING", "SCALING_SCENE", "SCENES", "STUDIES", "TARGETS", "VERDICT_TARGETS",
           "Layout", "Stopwatch", "analyse", "analyse_scene", "charge_seconds", "compare_with_full",
           "compare_with_reference", "edge_analysis", "load_study", "markdown", "mrcs_batch", "pass_points",
           "path_time", "points_csv", "record_stage", "run_batch", "scaling", "scaling_markdown", "stage_table",
           "target_key", "target_times", "verdict", "verdict_table", "write_summaries"]
