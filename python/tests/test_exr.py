"""mrcs.read_exr and mrcs.write_exr: the library's own EXR code, the files any EXR reader opens."""
import os

import numpy as np
import pytest

import mrcs
from mrcs import analysis
from conftest import CORNELL, SMALL


@pytest.fixture(scope="module")
def render():
    return mrcs.render(CORNELL, **SMALL, aovs=True)


def test_read_exr_gives_every_layer_a_render_writes_as_the_render_has_it(render, tmp_path):
    render.save(str(tmp_path / "r.exr"))
    layers = mrcs.read_exr(tmp_path / "r.exr")
    assert sorted(layers) == ["RGB", "albedo", "depth", "emission", "normal"]
    assert all(a.dtype == np.float32 for a in layers.values())
    assert np.array_equal(layers["RGB"], render.image)
    assert np.array_equal(layers["emission"], render.emission)
    for name, aov in render.aovs.items():
        assert layers[name].shape == aov.shape and np.array_equal(layers[name], aov), name


def test_read_exr_gives_the_arrays_openexrs_package_does(render, tmp_path):
    render.save(str(tmp_path / "r.exr"))
    sparse = mrcs.render(CORNELL, method="path", width=24, spp=2, pixels=50)
    sparse.save(str(tmp_path / "sparse.exr"))
    for path in (tmp_path / "r.exr", tmp_path / "sparse.exr"):
        ours, theirs = mrcs.read_exr(path), analysis.read_exr(path)
        # OpenEXR's package names a one-channel layer by its channel (depth.Z), read_exr by its layer.
        assert {name if name in ours else name.rsplit(".", 1)[0] for name in theirs} == set(ours)
        for name, array in theirs.items():
            mine = ours[name if name in ours else name.rsplit(".", 1)[0]]
            assert mine.dtype == array.dtype and mine.shape == array.shape and np.array_equal(mine, array), name
    assert np.array_equal(mrcs.read_exr(tmp_path / "sparse.exr")["sampled"], sparse.sampled)


def test_write_exr_writes_the_bytes_a_render_saves_and_reads_back(render, tmp_path):
    render.save(str(tmp_path / "saved.exr"))
    layers = {"emission": render.emission, **render.aovs}
    mrcs.write_exr(tmp_path / "written.exr", render.image, layers=layers)
    with open(tmp_path / "saved.exr", "rb") as a, open(tmp_path / "written.exr", "rb") as b:
        assert a.read() == b.read()
    # Any float array: a Render, float64, H x W x 1 for one channel, OpenEXR's package reading it.
    height, width, _ = render.image.shape
    ramp = np.arange(height * width, dtype=np.float64).reshape(height, width, 1) / 7.0
    mrcs.write_exr(tmp_path / "mine.exr", render, layers={"ramp": ramp})
    theirs = analysis.read_exr(tmp_path / "mine.exr")
    assert np.array_equal(theirs["RGB"], render.image)
    assert np.array_equal(theirs["ramp.Z"], ramp[:, :, 0].astype(np.float32))
    assert sorted(os.listdir(tmp_path)) == ["mine.exr", "saved.exr", "saved.json", "saved.png", "written.exr"]


@pytest.mark.parametrize("path, image, layers, message", [
    ("x.png", np.zeros((2, 3, 3)), None, "x.png: write_exr writes an EXR: give a path ending in .exr"),
    ("x.exr", np.zeros((2, 3, 3)), {"a": np.zeros((3, 2))},
     "write_exr: layer 'a': expected 2 x 3 (x 1 or 3) as the image, not 3 x 2"),
    ("x.exr", np.zeros((2, 3, 3)), {"a": np.zeros((2, 3, 2))},
     "write_exr: layer 'a': expected 2 x 3 (x 1 or 3) as the image, not 2 x 3 x 2"),
    ("x.exr", np.zeros((2, 3, 3)), {"a.b": np.zeros((2, 3))},
     "write_exr: layer 'a.b': a layer's name must be non-empty, not RGB, and without '.'"),
    ("x.exr", np.zeros((2, 3, 3)), {"RGB": np.zeros((2, 3))},
     "write_exr: layer 'RGB': a layer's name must be non-empty, not RGB, and without '.'"),
    ("nowhere/x.exr", np.zeros((2, 3, 3)), None, "nowhere/x.exr: the folder nowhere does not exist"),
])
def test_write_exr_refuses_what_it_cannot_write_in_one_line_and_leaves_no_file(tmp_path, path, image, layers, message):
    os.chdir(tmp_path)
    with pytest.raises(mrcs.Error) as e:
        mrcs.write_exr(path, image, layers=layers)
    assert str(e.value) == message
    assert os.listdir(tmp_path) == []


def test_write_exr_takes_only_an_rgb_image_and_read_exr_names_a_missing_file(tmp_path):
    with pytest.raises(mrcs.Error, match="^write_exr: the image must be H x W x 3, not 2 x 3$"):
        mrcs.write_exr(tmp_path / "x.exr", np.zeros((2, 3)))
    with pytest.raises(mrcs.Error, match="nowhere.exr: cannot open file"):
        mrcs.read_exr(tmp_path / "nowhere.exr")
