"""Ctrl-C stops a render with KeyboardInterrupt and leaves no file."""
import os
import signal
import threading

import numpy as np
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


def test_ctrl_c_stops_only_the_render_its_thread_waits_on():
    expected = mrcs.render(CORNELL, progress=False, **LONG).image
    started, other = threading.Event(), {}

    def render_beside():
        try:
            other["image"] = mrcs.render(CORNELL, progress=lambda *report: started.set(), **LONG).image
        except BaseException as e:  # noqa: B036: what stopped it is the test's failure message
            other["error"] = e

    beside = threading.Thread(target=render_beside)
    beside.start()
    assert started.wait(60)
    running_beside = []

    def interrupt(label, done, total):
        running_beside.append(beside.is_alive())
        os.kill(os.getpid(), signal.SIGINT)

    with pytest.raises(KeyboardInterrupt):
        mrcs.render(CORNELL, progress=interrupt, **LONG)
    beside.join()
    assert running_beside[:1] == [True]  # the other render was under way at the Ctrl-C
    assert "error" not in other, other.get("error")
    assert np.array_equal(other["image"], expected)
