"""mrcs.render's keyword parameters, generated from the library's one description of its flags
(docs/DESIGN.md sections 6 and 16): listed by inspect.signature and help(), typed as Python expects,
an unknown keyword a TypeError naming the nearest one, a value error the command line's message."""
import inspect
import pydoc

import numpy as np
import pytest

import mrcs
from mrcs import _mrcs
from conftest import CORNELL

TINY = dict(width=8, area_samples=4, hemicube=[2])


def test_every_flag_is_a_keyword_parameter_with_its_type_and_default():
    parameters = inspect.signature(mrcs.render).parameters
    described = _mrcs._settings()
    names = {f["name"].replace("-", "_") for f in described if "render" in f["commands"]} - {"scene"}
    assert names <= set(parameters), names - set(parameters)
    assert list(parameters)[:3] == ["scene", "method", "progress"]
    assert parameters["width"].annotation is int and parameters["width"].default is None  # the scene's
    assert parameters["spp"].annotation is int and parameters["spp"].default == 1
    assert parameters["clamp_distance"].annotation is float and parameters["clamp_distance"].default == 0.02
    assert parameters["jitter"].annotation is bool and parameters["jitter"].default is False
    assert parameters["vpl_weights"].default == "formfactor"
    assert parameters["rows"].default == 300 and parameters["columns"].default == 900  # the methods' own
    assert parameters["rows_out"].kind is inspect.Parameter.KEYWORD_ONLY
    matrix = inspect.signature(mrcs.matrix).parameters
    assert "max_matrix_bytes" in matrix and "rows" not in matrix and "bias_compensation" not in matrix
    reduced = inspect.signature(mrcs.reduced_matrix).parameters
    assert "rows" in reduced and "lightcuts_error" not in reduced and "max_bounces" not in reduced
    text = pydoc.render_doc(mrcs.render)
    assert "area_samples: int = 64" in text and "INT in [1, 16777216]" in text


def test_each_setting_names_the_methods_that_read_it():
    by_name = {f["name"]: f for f in _mrcs._settings()}
    assert by_name["rows"]["methods"] == ["mrcs"]
    assert "path" not in by_name["levels"]["methods"] and "full" in by_name["levels"]["methods"]
    assert by_name["spp"]["methods"] == mrcs.methods()
    assert by_name["vpl-weights"]["kind"] == "enum" and by_name["vpl-weights"]["choices"] == ["formfactor", "seed"]
    assert by_name["env-color"]["kind"] == "rgb" and by_name["hemicube"]["kind"] == "int_list"


@pytest.mark.parametrize("keyword,value", [("width", 16.0), ("width", "16"), ("width", True), ("spp", np.float64(2)),
                                           ("clamp_distance", "0.1"), ("clamp_distance", False), ("jitter", 1),
                                           ("env_color", 1.0), ("env_color", "1,1,1"), ("hemicube", [2.5]),
                                           ("vpl_weights", 1)])
def test_a_value_of_the_wrong_type_is_a_type_error_naming_the_parameter(keyword, value):
    with pytest.raises(TypeError, match=f"^{keyword}: "):
        mrcs.render(CORNELL, **{keyword: value})


def test_an_int_a_real_number_and_an_array_are_taken_as_python_gives_them():
    base = mrcs.render(CORNELL, **TINY, env_color=[1.0, 1.0, 1.0], clamp_distance=0.05)
    same = mrcs.render(CORNELL, width=np.int64(8), area_samples=4, hemicube=np.array([2]),
                       env_color=np.array([1, 1, 1]), clamp_distance=np.float64(0.05))
    assert np.array_equal(base.image, same.image)
    assert same.report["parameters"]["env-color"] == [1.0, 1.0, 1.0]
    # Any real number where a float is meant: an int, a numpy scalar.
    assert mrcs.render(CORNELL, **TINY, clamp_distance=0).report["parameters"]["clamp-distance"] == 0.0
    assert mrcs.render(CORNELL, **TINY, env_scale=np.float64(2), env_color=(1, 1, 1)).report["parameters"]["env-scale"] == 2.0


def test_an_unknown_keyword_is_a_type_error_naming_the_nearest():
    with pytest.raises(TypeError, match="'widht'.*did you mean width"):
        mrcs.render(CORNELL, widht=16)
    with pytest.raises(TypeError, match="'max_bytes'.*did you mean max_matrix_bytes"):
        mrcs.matrix(CORNELL, max_bytes=16)


@pytest.mark.parametrize("method,flags,message", [
    ("full", dict(rows=5), "--rows is not read by --method full (it is read by mrcs)"),
    ("path", dict(levels=3), "--levels is not read by --method path"),
    ("random", dict(rows_out="r.npy"), "--rows-out is not read by --method random (it is read by mrcs)"),
    ("mrcs", dict(lightcuts_error=0.1), "--lightcuts-error is not read by --method mrcs (it is read by lightcuts)"),
    ("full", dict(rows=300), "--rows is not read by --method full"),  # given, though the default
])
def test_a_keyword_the_method_does_not_read_is_refused(method, flags, message):
    with pytest.raises(mrcs.Error) as raised:
        mrcs.render(CORNELL, method=method, **TINY if method != "path" else dict(width=8), **flags)
    assert str(raised.value).startswith(message)


def test_a_value_error_is_the_command_lines_message():
    with pytest.raises(mrcs.Error, match=r"^--width: '0' is not a whole number in \[1, 65536\]"):
        mrcs.render(CORNELL, width=0)
    with pytest.raises(mrcs.Error, match="--env-color"):
        mrcs.render(CORNELL, **TINY, env_color=[1, 1])
