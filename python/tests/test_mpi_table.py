"""mrcs.analysis.mpi_table remakes docs/cluster/mpi_table.md from the measurements beside it."""
import json
import os

from conftest import ROOT

from mrcs import analysis


def test_mpi_table_remakes_the_docs_table():
    docs = os.path.join(ROOT, "docs", "cluster")
    with open(os.path.join(docs, "mpi_table.json")) as f:
        measured = json.load(f)
    with open(os.path.join(docs, "mpi_table.md")) as f:
        assert analysis.mpi_table(measured["renders"], measured["batches"]) == f.read()
