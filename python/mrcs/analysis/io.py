"""Reading and writing what studies leave behind: EXRs (through OpenEXR's own Python package), a
batch's results.csv and JSON, and the analysis' outputs, written atomically (a CSV of dicts, the
generated blocks of a Markdown doc)."""
from __future__ import annotations

import csv
import io
import json
import os
import tempfile
from collections.abc import Callable, Iterable, Sequence
from typing import IO, Any

import numpy as np

Layers = dict[str, np.ndarray]


def read_exr(path: str | os.PathLike) -> Layers:
    """An EXR's layers through OpenEXR's Python package: {"RGB": H x W x 3, "emission": ..., ...}
    as float32 arrays (one-channel layers H x W)."""
    import OpenEXR

    with OpenEXR.File(os.fspath(path), separate_channels=False) as f:
        return {name: np.asarray(channel.pixels, dtype=np.float32) for name, channel in f.channels().items()}


def mean_exr(paths: Iterable[str]) -> Layers:
    """The mean of EXRs, layer by layer (float32): the converged reference is that of its two halves
    (the emission layer that tells the emitter pixels is the same in both)."""
    layers = [read_exr(p) for p in paths]
    scale = np.float32(1.0 / len(layers))
    return {name: sum(l[name] for l in layers) * scale for name in layers[0]}


def read_results(path: str | os.PathLike) -> tuple[list[str], list[dict[str, str]]]:
    """The columns and rows (dicts) of a results.csv."""
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        return reader.fieldnames or [], list(reader)


def read_json(path: str | os.PathLike) -> Any:
    """A JSON file's value."""
    with open(path) as f:
        return json.load(f)


def atomic_write(path: str | os.PathLike, write: Callable[[IO], Any], mode: str) -> None:
    """Calls write(file) on a temporary file next to path, then renames it to path."""
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=".tmp-", suffix=os.path.basename(path))
    try:
        with os.fdopen(fd, mode, newline=None if "b" in mode else "") as f:
            write(f)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def write_text(path: str | os.PathLike, text: str) -> None:
    """Writes text to path atomically."""
    atomic_write(path, lambda f: f.write(text), "w")


def write_csv(path: str | os.PathLike, keys: Sequence[str], rows: Iterable[dict[str, Any]]) -> None:
    """A CSV of the rows' cells under keys (others left out), floats to 6 significant digits."""
    text = io.StringIO()
    w = csv.DictWriter(text, fieldnames=keys, extrasaction="ignore")
    w.writeheader()
    for row in rows:
        w.writerow({k: ("%.6g" % v if isinstance(v, float) else v) for k, v in row.items()})
    write_text(path, text.getvalue())


def replace_block(doc: str, name: str, text: str) -> str:
    """The Markdown doc with the text between `<!-- generated:NAME -->` and `<!-- end:NAME -->`
    replaced by text; the doc as it is where it has no such block."""
    begin, end = "<!-- generated:%s -->" % name, "<!-- end:%s -->" % name
    if begin not in doc or end not in doc:
        return doc
    head, rest = doc.split(begin, 1)
    _, tail = rest.split(end, 1)
    return head + begin + "\n" + text + "\n" + end + tail
