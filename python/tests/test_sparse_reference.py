"""A sparse path-traced reference (docs/DESIGN.md section 15) through the module."""
import numpy as np

import mrcs
from conftest import CORNELL, SMALL


def test_sparse_reference_has_its_sampled_layer_and_compare_measures_on_it(tmp_path):
    whole = mrcs.render(CORNELL, method="path", width=48, spp=2, seed=3)
    sparse = mrcs.render(CORNELL, method="path", width=48, spp=2, seed=3, pixels=200, pixel_seed=5)
    assert whole.sampled is None and "sampled" not in sparse.aovs
    sampled = sparse.sampled
    assert sampled.shape == (48, 48, 3) and sampled.dtype == np.float32
    traced = sampled[:, :, 0] == 1
    assert traced.sum() == 200 == sparse.report["pixels_sampled"]
    assert set(np.unique(sampled)) == {0.0, 1.0}
    assert np.array_equal(sparse.image[traced], whole.image[traced])
    assert not sparse.image[~traced].any()

    test = mrcs.render(CORNELL, method="mrcs", rows=40, columns=120, **SMALL)
    error = mrcs.compare(test, sparse)  # a sparse Render measures on its own sampled pixels
    assert error["pixels_sampled"] == 200
    assert error["pixels_compared"] + error["pixels_excluded"] == 200
    for key in ("relative_rmse", "relmse", "mean_relative_error"):
        assert 0 < error[key + "_se"] < error[key], key
    # The same as an array, and as the command line's report measures it.
    assert mrcs.compare(test.image, sparse.image, emission=sparse.emission, sampled=sampled) == error
    sparse.save(str(tmp_path / "sparse.exr"))
    measured = mrcs.render(CORNELL, method="mrcs", rows=40, columns=120, reference=str(tmp_path / "sparse.exr"),
                           **SMALL).report["error"]
    assert {k: v for k, v in measured.items() if k not in ("reference", "emitters_excluded")} == error
    # Against the whole reference: the whole image's keys alone.
    assert "relative_rmse_se" not in mrcs.compare(test, whole)
