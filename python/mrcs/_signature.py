"""The keyword parameters of mrcs.render, mrcs.matrix and mrcs.reduced_matrix, generated from the
library's one description of its flags (`_mrcs._settings()`, docs/DESIGN.md sections 6 and 16): real
parameters with their types and defaults, so help(), completion and inspect.signature show them;
typed as Python expects (an int where an int is meant, any real number where a float is, a sequence
or array for R,G,B, a TypeError naming the nearest keyword for an unknown one); handed to the
library as the command line's text, which checks their values with its own one-line messages."""
import difflib
import functools
import inspect
import numbers
import os
import typing

from . import _mrcs
from ._camera import Camera


def _is_int(value):
    return isinstance(value, numbers.Integral) and not _is_bool(value)


def _is_real(value):
    return isinstance(value, numbers.Real) and not _is_bool(value)


def _is_bool(value):
    return isinstance(value, bool) or type(value).__name__ == "bool_"  # numpy's bool is no bool


def _items(keyword, value, is_item, what):
    """The items of a sequence or array, each as is_item wants; else a TypeError naming the keyword."""
    if isinstance(value, (str, bytes)) or not hasattr(value, "__len__"):
        raise TypeError(f"{keyword}: {what}, not {type(value).__name__}")
    items = list(value)
    for item in items:
        if not is_item(item):
            raise TypeError(f"{keyword}: {what}, not one holding {type(item).__name__}")
    return items


def _text(flag, keyword, value):
    """`value` as the command line's text for `flag`, or a TypeError naming the keyword."""
    kind = flag["kind"]
    if kind == "bool":
        if not _is_bool(value):
            raise TypeError(f"{keyword}: True or False, not {type(value).__name__}")
        return bool(value)
    if kind == "int" or (kind == "int_list" and _is_int(value)):
        if not _is_int(value):
            raise TypeError(f"{keyword}: an int, not {type(value).__name__}")
        return str(int(value))
    if kind == "float":
        if not _is_real(value):
            raise TypeError(f"{keyword}: a real number, not {type(value).__name__}")
        return repr(float(value))
    if kind == "int_list":
        return ",".join(str(int(v)) for v in _items(keyword, value, _is_int, "an int or a sequence of ints"))
    if kind == "rgb":
        return ",".join(repr(float(v)) for v in _items(keyword, value, _is_real, "a sequence or array of 3 numbers"))
    if kind == "file" and isinstance(value, os.PathLike):
        return os.fspath(value)
    if flag["name"] == "camera" and isinstance(value, Camera):  # a look-at, as its text
        return str(value)
    if kind == "text" and _is_int(value):  # "K|NAME", "K|all"
        return str(int(value))
    if not isinstance(value, str):
        raise TypeError(f"{keyword}: a string, not {type(value).__name__}")
    return value


def _annotation(flag):
    kind = flag["kind"]
    if kind == "enum":
        return typing.Literal[tuple(flag["choices"])]
    return {
        "int": int,
        "float": float,
        "bool": bool,
        "file": typing.Union[str, os.PathLike],
        "int_list": typing.Union[int, typing.Sequence[int]],
        "rgb": typing.Sequence[float],
        "text": (typing.Union[str, int, Camera] if flag["name"] == "camera" else
                 typing.Union[str, int] if "|" in flag["allowed"] else str),
    }[kind]


def _flags(command, method):
    """The flags of `command` (render, matrix) that are keywords, those `method` reads if given."""
    return [f for f in _mrcs._settings()
            if command in f["commands"] and f["name"] != "scene" and (method is None or method in f["methods"])]


def _doc_line(keyword, flag):
    default = "" if flag["default"] is None else f" (default {flag['default']!r})"
    allowed = f" {flag['allowed']}" if flag["allowed"] else ""
    readers = "" if len(flag["methods"]) == len(_mrcs.methods()) else f" [{', '.join(flag['methods'])}]"
    return f"    {keyword}:{allowed}{readers}{default}: {flag['help']}"


def keyword_parameters(command, method=None):
    """Decorates run(..., flags) as a function of run's own parameters and, keyword-only, every flag of
    `command` (with `method`: those it reads), `_` for `-`. run gets the flags given (not None, and
    not False for a switch) as {flag name: text}."""

    def decorate(run):
        flags = {f["name"].replace("-", "_"): f for f in _flags(command, method)}
        own = [p for name, p in inspect.signature(run).parameters.items() if name != "flags"]
        keywords = [inspect.Parameter(k, inspect.Parameter.KEYWORD_ONLY, default=f["default"], annotation=_annotation(f))
                    for k, f in flags.items()]
        signature = inspect.Signature(own + keywords)

        @functools.wraps(run)
        def wrapper(*args, **kwargs):
            for keyword in kwargs:
                if keyword not in signature.parameters:
                    near = difflib.get_close_matches(keyword, list(signature.parameters), n=1)
                    hint = f"; did you mean {near[0]}?" if near else ""
                    raise TypeError(f"{run.__name__}() got an unexpected keyword argument '{keyword}'{hint}")
            bound = signature.bind(*args, **kwargs)
            given = {}
            for keyword, value in bound.arguments.items():
                if keyword in flags and value is not None:
                    text = _text(flags[keyword], keyword, value)
                    if text is not False:
                        given[flags[keyword]["name"]] = text
            plain = {k: v for k, v in bound.arguments.items() if k not in flags}
            return run(**plain, flags=given)

        wrapper.__signature__ = signature
        wrapper.__doc__ = (run.__doc__ or "") + "\n    Keyword parameters (the command line's flags, `_` for `-`):\n" + \
            "\n".join(_doc_line(k, f) for k, f in flags.items()) + "\n"
        return wrapper

    return decorate
