"""Progress through tqdm where it is installed: a bar per loop, filled and closed at the end."""
import sys
import types

import pytest

import mrcs
from conftest import CORNELL, SMALL


class FakeBar:
    """tqdm's bar as mrcs uses it: total, desc, n, update, close."""

    made = []

    def __init__(self, total, desc):
        self.total, self.desc, self.n, self.closed = total, desc, 0, False
        self.made.append(self)

    def update(self, steps):
        assert not self.closed and steps >= 0
        self.n += steps

    def close(self):
        self.closed = True


@pytest.fixture
def fake_tqdm(monkeypatch):
    FakeBar.made = []
    auto = types.ModuleType("tqdm.auto")
    auto.tqdm = FakeBar
    monkeypatch.setitem(sys.modules, "tqdm", types.ModuleType("tqdm"))
    monkeypatch.setitem(sys.modules, "tqdm.auto", auto)
    return FakeBar.made


def test_a_render_shows_its_loop_as_a_bar_filled_and_closed(fake_tqdm):
    mrcs.render(CORNELL, method="full", width=64, area_samples=16, hemicube=[8], levels=1)
    assert [bar.desc for bar in fake_tqdm] == ["full render"]
    bar = fake_tqdm[0]
    assert bar.closed and bar.n == bar.total > 0


def test_a_bar_per_loop_each_filled_when_the_next_starts_not_at_a_stop(fake_tqdm):
    progress = mrcs._progress(None)
    for label, done, total in [("rows", 3, 10), ("rows", 7, 10), ("columns", 5, 20)]:
        progress(label, done, total)
    progress.close(finished=False)  # stopped in its second loop
    assert [(b.desc, b.n, b.total, b.closed) for b in fake_tqdm] == [("rows", 10, 10, True), ("columns", 5, 20, True)]


def test_no_bar_when_progress_is_false(fake_tqdm):
    mrcs.render(CORNELL, **SMALL, progress=False)
    assert fake_tqdm == []
