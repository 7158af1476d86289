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


@pytest.mark.parametrize("which", ["test", "reference"])
def test_non_finite_data_is_an_error_naming_the_image_unless_allowed(which):
    test, reference, emission = known_case()
    bad = test if which == "test" else reference
    bad[2, 3, 1] = np.nan
    bad[0, 0, 0] = np.inf
    with pytest.raises(mrcs.Error, match="the %s image has 2 of 35 pixels NaN or infinite" % which):
        mrcs.compare(test, reference, emission)
    error = mrcs.compare(test, reference, emission, allow_nonfinite=True)
    assert error["pixels_nonfinite"] == 2 and error["pixels_compared"] == 31 and error["pixels_excluded"] == 2
    assert all(math.isfinite(error[k]) for k in ("relative_rmse", "relmse", "mean_relative_error", "max_abs_error"))


def test_no_pixel_to_compare_is_an_error():
    test, reference, _ = known_case()
    with pytest.raises(mrcs.Error, match="no pixel to compare"):
        mrcs.compare(test, reference, np.ones_like(reference))


def test_a_pixel_is_left_out_where_the_test_sees_an_emitter():
    test, reference, emission = known_case()
    test_emission = emission.copy()
    test_emission[3, 3] = 0.5  # a render at several samples a pixel sees part of the light here
    test[3, 3] = 20.0
    assert mrcs.compare(test, reference, emission)["relative_rmse"] > 2.0
    both = mrcs.compare(test, reference, emission, test_emission=test_emission)
    assert both["pixels_excluded"] == 3
    clean = test.copy()
    clean[3, 3] = reference[3, 3]
    expected = mrcs.compare(clean, reference, test_emission)
    assert both["relative_rmse"] == expected["relative_rmse"] and both["pixels_compared"] == 32


def test_the_relative_error_map_is_what_the_mean_relative_error_averages():
    test, reference, emission = known_case()
    test_emission = np.zeros_like(emission)
    test_emission[3, 3] = 1.0
    pixels = np.ones((5, 7), dtype=bool)
    pixels[0, 0] = False
    args = dict(emission=emission, pixels=pixels, test_emission=test_emission)
    rel = mrcs.relative_error_map(test, reference, **args)
    assert rel.shape == (5, 7) and rel.dtype == np.float32
    out = np.isnan(rel)
    assert out.sum() == 4 and out[1, 2] and out[4, 6] and out[3, 3] and out[0, 0]
    by_hand = np.abs(test - reference).sum(axis=2, dtype=np.float64) / np.abs(reference).sum(axis=2, dtype=np.float64)
    assert np.allclose(rel[~out], by_hand[~out], rtol=1e-6)
    assert math.isclose(rel[~out].astype(np.float64).mean(),
                        mrcs.compare(test, reference, **args)["mean_relative_error"], rel_tol=1e-6)
    with pytest.raises(mrcs.Error, match="pixels or sampled, not both"):
        mrcs.relative_error_map(test, reference, pixels=pixels, sampled=pixels)
