"""mrcs from Python (docs/DESIGN.md section 16): renders as numpy arrays, the library's metrics and studies.

    import mrcs
    r = mrcs.render("scenes/cornell_box.gltf", method="mrcs", width=64)
    r.image            # H x W x 3 float32
    r.report["vpls"]
    r.save("out/cornell.exr")  # the EXR, PNG and report as `mrcs render` writes them

The library's messages (warnings, a seed study's line, a batch's progress) are records of the
`logging` logger "mrcs": logging.basicConfig(level=logging.INFO) shows them.
"""
import json as _json
import os as _os

from ._mrcs import Error, Render, methods, registry, __version__
from ._camera import Camera
from ._scenes import Scene, load
from . import _mrcs
from ._signature import keyword_parameters as _keyword_parameters

__all__ = ["Error", "Render", "Scene", "Camera", "load", "methods", "registry", "render", "compare", "matrix",
           "reduced_matrix", "batch", "read_exr", "write_exr", "relative_error_map"]


class _TqdmProgress:
    """One tqdm bar per loop (full render, rows, ...), as the library reports them. The library's
    loops run one after another and are polled, so a loop's last steps may go unseen: its bar is
    filled when the next loop starts or the render ends."""

    def __init__(self, tqdm):
        self._tqdm, self._bar, self._label = tqdm, None, None

    def __call__(self, label, done, total):
        if label != self._label:
            self.close(finished=True)
            self._bar, self._label = self._tqdm(total=total, desc=label), label
        self._bar.update(done - self._bar.n)

    def close(self, finished):
        """Closes the current bar, filled to its total if its loop finished (not at Ctrl-C)."""
        if self._bar is not None:
            if finished:
                self._bar.update(self._bar.total - self._bar.n)
            self._bar.close()
            self._bar = None


def _progress(progress):
    """The callback(label, done, total) to give the library: the caller's, else tqdm's where installed."""
    if progress is not None:
        return progress or None
    try:
        from tqdm.auto import tqdm
    except ImportError:
        return None
    return _TqdmProgress(tqdm)


def _watched(run, progress):
    callback = _progress(progress)
    finished = False
    try:
        result = run(callback)
        finished = True
        return result
    finally:
        if isinstance(callback, _TqdmProgress):
            callback.close(finished)


@_keyword_parameters("render")
def render(scene, method="full", progress=None, on_pass=None, flags=None):
    """Renders `scene` (a path, or a Scene from load() to reuse its BVH, VPL sets and gather points).

    The keywords are `mrcs render`'s flags, `_` for `-` (width=64, area_samples=16, hemicube=[8, 4],
    jitter=True), typed (a TypeError otherwise) and checked as the command line checks them
    (mrcs.Error with the same message); one the method does not read is refused. With output=PATH
    the files are written as the command line writes them; else nothing is until Render.save().
    progress: a callable(label, done, total), False for none; default tqdm where installed.
    Ctrl-C stops the render (KeyboardInterrupt) and leaves no file.
    on_pass: a callable(pass, image, stats) called after each pass of a VPL method (passes=K,
    time_budget=S; a single render is one pass): the pass's index from 0, the running mean image
    (H x W x 3 float32, emission included) and the pass's entry of the report's passes block
    (seeds, seconds, shadow rays, relative_standard_error so far, error with reference=).
    """
    return _watched(lambda callback: _mrcs._render(_scene(scene), method, callback, flags, on_pass), progress)


def _scene(scene):
    """The library's scene: a loaded Scene's, else one loaded at its first render."""
    return scene._native if isinstance(scene, Scene) else _mrcs.Scene._fresh(_os.fspath(scene))


@_keyword_parameters("matrix")
def matrix(scene, progress=None, flags=None):
    """The full matrix A of the scene's VPL set as `mrcs matrix` writes it: a (pixels, VPLs, 3)
    float32 array, pixel = y * width + x. flags: `mrcs matrix`'s (the scene, VPL and resource
    flags, max_matrix_bytes)."""
    return _watched(lambda callback: _mrcs._matrix(_scene(scene), callback, flags), progress)


@_keyword_parameters("render", method="mrcs")
def reduced_matrix(scene, progress=None, flags=None):
    """MRCS's reduced matrix R and its clustering, as --rows-out and --clusters-out write them:
    (R as a (rows, VPLs, 3) float32 array, {cluster_of_vpl, representatives, row_pixels,
    column_norms}, the Render), kept in memory by the render. flags: `mrcs render --method mrcs`'s."""
    return _watched(lambda callback: _mrcs._reduced_matrix(_scene(scene), callback, flags), progress)


def _image(x):
    import numpy as np

    return np.ascontiguousarray(x.image if isinstance(x, Render) else x, dtype=np.float32)


def compare(test, ref, emission=None, pixels=None, sampled=None, test_emission=None, allow_nonfinite=False):
    """The error of `test` against `ref` (docs/DESIGN.md section 5): a dict of relative_rmse, relmse,
    mean_relative_error, max_abs_error, mean_test, mean_reference, pixels_compared, pixels_excluded.

    test, ref: Renders or H x W x 3 arrays. The pixels where `emission` (H x W x 3; default: ref's
    emission when ref is a Render) or `test_emission` (default: test's when test is a Render) is
    non-zero see an emitter directly and are left out. A NaN or infinity in either image raises
    Error, as does having no pixel left to compare; with allow_nonfinite those pixels are counted
    (pixels_nonfinite) and left out. With
    `pixels` (H x W, H x W x 1 or H x W x 3) only the pixels where it is non-zero (in any channel)
    are compared. pixels_compared counts the pixels compared, pixels_excluded those of the selection
    (every pixel without one) left out as emitters.

    `sampled` (as `pixels`; default: ref's when ref is a sparse reference's Render, unless `pixels`
    is given) is a sparse reference's sampled layer (section 15): its pixels are compared as a
    sample of the image, and the dict adds pixels_sampled and the standard errors over that
    sample relative_rmse_se, relmse_se and mean_relative_error_se.
    """
    return _mrcs._compare(*_comparison(test, ref, emission, pixels, sampled, test_emission, allow_nonfinite, "compare"))


def relative_error_map(test, ref, emission=None, pixels=None, sampled=None, test_emission=None, allow_nonfinite=False):
    """Per pixel, the relative error that compare()'s mean_relative_error averages, sum over RGB of
    |test - ref| / sum of |ref|: an H x W float32 array, NaN where compare() would leave the pixel
    out (an emitter, outside `pixels` or `sampled`, non-finite) or the reference is near-black
    (below 1e-3 of its mean). The arguments and their defaults are compare()'s."""
    return _mrcs._relative_error_map(*_comparison(test, ref, emission, pixels, sampled, test_emission, allow_nonfinite,
                                                  "relative_error_map"))


def _comparison(test, ref, emission, pixels, sampled, test_emission, allow_nonfinite, name):
    """compare()'s arguments as the library takes them."""
    if emission is None and isinstance(ref, Render):
        emission = ref.emission
    if test_emission is None and isinstance(test, Render):
        test_emission = test.emission
    if pixels is not None and sampled is not None:
        raise Error("%s: pixels or sampled, not both" % name)
    if pixels is None and sampled is None and isinstance(ref, Render):
        sampled = ref.sampled
    selection = pixels if sampled is None else sampled
    return (_image(test), _image(ref), None if emission is None else _image(emission),
            None if selection is None else _selection(selection), sampled is not None,
            None if test_emission is None else _image(test_emission), allow_nonfinite)


def _selection(pixels):
    """An H x W (x 1 or 3) selection as the H x W x 3 image the library takes."""
    import numpy as np

    pixels = np.asarray(pixels)
    if pixels.ndim == 2:
        pixels = pixels[:, :, None]
    if pixels.ndim != 3 or pixels.shape[2] not in (1, 3):
        raise Error("pixels: an H x W, H x W x 1 or H x W x 3 array, not %s" % (pixels.shape,))
    return np.ascontiguousarray(np.broadcast_to(pixels != 0, pixels.shape[:2] + (3,)), dtype=np.float32)


def batch(path, force=False, threads=0, progress=None):
    """Runs the study `path` as `mrcs batch` does (resuming unless force) and returns its results.json rows."""
    output = _watched(lambda callback: _mrcs._batch(_os.fspath(path), force, threads, callback), progress)
    with open(_os.path.join(output, "results.json")) as f:
        return _json.load(f)


def read_exr(path):
    """Every layer of an EXR (or any image file the library reads) as float32 arrays, in the file's
    order: {"RGB": H x W x 3, "emission": H x W x 3, ...}, a layer of one channel H x W ("depth")."""
    return _mrcs._read_exr(_os.fspath(path))


def write_exr(path, image, layers=None):
    """Writes `image` (H x W x 3, or a Render's image) as a 32-bit float EXR at `path` (.exr), with
    `layers` ({name: H x W x 3, or H x W for one channel}) as mrcs writes its own (NAME.R/G/B,
    NAME.Z), atomically (under a temporary name, then renamed)."""
    import numpy as np

    rgb = _image(image)
    if rgb.ndim != 3 or rgb.shape[2] != 3:
        raise Error("write_exr: the image must be H x W x 3, not %s" % " x ".join(map(str, rgb.shape)))
    named = [(name, np.ascontiguousarray(a, dtype=np.float32)) for name, a in (layers or {}).items()]
    _mrcs._write_exr(_os.fspath(path), rgb, named)
