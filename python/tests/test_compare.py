"""mrcs.compare's pixel selection: only the pixels it selects are compared, emitters still left out."""
import math

import numpy as np
import pytest

import mrcs


def known_case():
    rng = np.random.default_rng(5)
    reference = rng.uniform(0.1, 1.0, (5, 7, 3)).astype(np.float32)
    test = (reference * rng.uniform(0.9, 1.1, reference.shape)).astype(np.float32)
    emission = np.zeros_like(reference)
    emission[1, 2] = emission[4, 6] = 1.0
    return test, reference, emission


@pytest.mark.parametrize("shape", [(5, 7), (5, 7, 1), (5, 7, 3)])
def test_selecting_every_pixel_is_no_selection(shape):
    test, reference, emission = known_case()
    assert mrcs.compare(test, reference, emission, pixels=np.ones(shape)) == mrcs.compare(test, reference, emission)


def test_a_selection_is_its_pixels_compared_alone():
    test, reference, emission = known_case()
    block = (slice(0, 3), slice(1, 5))  # 12 pixels, one of them the emitter pixel (1, 2)
    pixels = np.zeros((5, 7), dtype=bool)
    pixels[block] = True
    error = mrcs.compare(test, reference, emission, pixels=pixels)
    assert error == mrcs.compare(np.ascontiguousarray(test[block]), np.ascontiguousarray(reference[block]),
                                 np.ascontiguousarray(emission[block]))
    assert error["pixels_compared"] == 11 and error["pixels_excluded"] == 1
    # docs/DESIGN.md section 5's relative RMSE by hand over the compared pixels
    compared = pixels & (emission.sum(axis=2) == 0)
    x, y = test[compared].astype(np.float64), reference[compared].astype(np.float64)
    assert math.isclose(error["relative_rmse"], math.sqrt(((x - y) ** 2).sum() / (y ** 2).sum()), rel_tol=1e-12)
    assert math.isclose(error["relmse"], ((x - y) ** 2 / (y ** 2 + 0.01)).mean(), rel_tol=1e-12)


def test_a_selection_of_the_wrong_shape_is_an_error():
    test, reference, _ = known_case()
    with pytest.raises(mrcs.Error, match="differ in size"):
        mrcs.compare(test, reference, pixels=np.ones((5, 6)))
    with pytest.raises(mrcs.Error, match="H x W"):
        mrcs.compare(test, reference, pixels=np.ones((5, 7, 2)))
