"""scripts/demo.sh's summary line from its renders' reports."""
from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from .results import render_seconds


def demo_summary(full_report: Mapping[str, Any], mrcs_report: Mapping[str, Any]) -> str:
    """scripts/demo.sh's last line: the full render's and MRCS's seconds, and the speed-up."""
    full, mrcs = render_seconds(full_report), render_seconds(mrcs_report)
    t = mrcs_report["timings"]
    return "render seconds: full %.2f, MRCS %.2f (rows %.2f, clustering %.2f, columns %.2f): %.1fx faster" % (
        full, mrcs, t["rows"], t["clustering"], t["columns"], full / mrcs)
