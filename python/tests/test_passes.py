"""Progressive passes from Python (docs/DESIGN.md section 17): passes= and the per-pass callback."""
import inspect

import numpy as np
import pytest

import mrcs
from conftest import CORNELL

FLAGS = dict(width=16, area_samples=4, hemicube=[4], progress=False)


def test_on_pass_sees_every_pass_with_the_running_mean():
    seen = []
    r = mrcs.render(CORNELL, method="random", columns=20, passes=3, jitter=True,
                    on_pass=lambda p, image, stats: seen.append((p, image.copy(), stats)), **FLAGS)
    assert [p for p, _, _ in seen] == [0, 1, 2]
    assert np.array_equal(seen[-1][1], r.image)
    assert [s["seed"] for _, _, s in seen] == [1, 2, 3]
    assert seen[0][2]["relative_standard_error"] is None and seen[2][2]["relative_standard_error"] > 0
    assert r.report["passes"]["passes"] == 3
    # After one pass the mean is the single render.
    single = mrcs.render(CORNELL, method="random", columns=20, jitter=True, **FLAGS)
    assert np.array_equal(seen[0][1], single.image)
    assert not np.array_equal(r.image, single.image)


def test_an_error_in_the_callback_stops_the_render():
    def stop(p, image, stats):
        raise RuntimeError("stop at pass %d" % p)

    with pytest.raises(RuntimeError, match="stop at pass 0"):
        mrcs.render(CORNELL, passes=3, on_pass=stop, **FLAGS)


def test_passes_are_keyword_parameters_and_refused_by_the_path_tracer():
    parameters = inspect.signature(mrcs.render).parameters
    for name in ("passes", "time_budget", "clamp_decay", "resume", "on_pass"):
        assert name in parameters, name
    with pytest.raises(mrcs.Error, match="--passes is not read by --method path"):
        mrcs.render(CORNELL, method="path", passes=2, width=16, progress=False)
