"""Ctrl-C stops a render with KeyboardInterrupt and leaves no file."""
import os
import signal

import pytest

import mrcs
from conftest import CORNELL

LONG = dict(method="full", width=128, area_samples=32, hemicube=[8], levels=1)


def test_ctrl_c_stops_the_render_and_writes_nothing(tmp_path):
    seen = []

    def interrupt_at_first_report(label, done, total):
        seen.append((done, total))
        if len(seen) == 1:
            os.kill(os.getpid(), signal.SIGINT)

    with pytest.raises(KeyboardInterrupt):
        mrcs.render(CORNELL, output=str(tmp_path / "a.exr"), progress=interrupt_at_first_report, **LONG)
    assert len(seen) == 1 and seen[0][0] < seen[0][1]  # interrupted mid-render, no report after
    assert os.listdir(tmp_path) == []


def test_an_exception_from_the_callback_stops_the_render(tmp_path):
    def fail(label, done, total):
        raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        mrcs.render(CORNELL, output=str(tmp_path / "a.exr"), progress=fail, **LONG)
    assert os.listdir(tmp_path) == []
    # and the next render runs
    assert mrcs.render(CORNELL, width=8, area_samples=4, hemicube=[4]).image.shape == (8, 8, 3)
