"""A loaded scene and what it holds (docs/DESIGN.md section 16)."""
import math as _math
import os as _os
from dataclasses import dataclass
from typing import Optional, Tuple

from . import _mrcs
from ._camera import Camera as _LookAt

_Xyz = Tuple[float, float, float]


def _rgb_unit(rgb):
    """rgb over its largest channel: a light's colour apart from its strength."""
    top = max(rgb)
    return tuple(c / top for c in rgb) if top > 0 else tuple(rgb)


def _xyz(values):
    return None if values is None else tuple(values)


class Scene:
    """A glTF scene, loaded once: its BVH is built now, and the VPL sets and gather points of its
    renders (mrcs.render(scene, ...)) are kept for the next render with the same settings.

    cameras, lights, materials: what the scene holds, in the library's order (a camera's index in
    cameras is its --camera index; the materials are the glTF's, then glTF's default material for
    primitives that name none); bounds: of its geometry and punctual lights; triangles: how many.
    """

    @dataclass(frozen=True)
    class Camera:
        """A camera of the scene: position, unit direction and up, vertical fov in degrees (None for
        an orthographic one, whose half image height is ymag), and the aspect (width / height) of
        the scene's image size, which renders follow unless given width and height."""

        name: str
        projection: str
        position: _Xyz
        direction: _Xyz
        up: _Xyz
        fov: Optional[float]
        ymag: Optional[float]
        aspect: float

        def look_at(self):
            """The same view as an mrcs.Camera (perspective cameras only)."""
            if self.fov is None:
                raise _mrcs.Error("camera '%s' is orthographic: a look-at camera is perspective" % self.name)
            target = tuple(p + d for p, d in zip(self.position, self.direction))
            return _LookAt(self.position, target, self.up, self.fov)

    @dataclass(frozen=True)
    class Light:
        """A light: kind area, point, spot or directional; position (None for directional: the
        centroid of an area light), unit direction (where it shines: an area light's mean normal, a
        spot's axis, the way a directional light travels; None for a point light or a closed
        emitter), colour (RGB over its largest channel), power (W per channel) or, for a
        directional light, irradiance (W/m^2 per channel), area (m^2, area lights)."""

        kind: str
        position: Optional[_Xyz]
        direction: Optional[_Xyz]
        color: _Xyz
        power: Optional[_Xyz]
        irradiance: Optional[_Xyz]
        area: Optional[float]

    @dataclass(frozen=True)
    class Material:
        """A material: base colour (linear RGB), emission (radiance Le, RGB), whether it emits, and
        whether a texture modulates its base colour."""

        name: str
        base_color: _Xyz
        emission: _Xyz
        emissive: bool
        textured: bool

    @dataclass(frozen=True)
    class Bounds:
        """An axis-aligned box: min and max corners, and the length of its diagonal."""

        min: _Xyz
        max: _Xyz
        diagonal: float

    def __init__(self, path):
        self._native = _mrcs.load(_os.fspath(path))
        d = self._native._describe()
        self.triangles = d["triangles"]
        self.cameras = tuple(
            Scene.Camera(c["name"], c["projection"], tuple(c["position"]), tuple(c["direction"]), tuple(c["up"]),
                         None if c["yfov"] is None else _math.degrees(c["yfov"]), c["ymag"], c["aspect"])
            for c in d["cameras"])
        self.lights = tuple(
            Scene.Light(l["kind"], _xyz(l["position"]), _xyz(l["direction"]),
                        _rgb_unit(l["power"] if l["power"] is not None else l["irradiance"]), _xyz(l["power"]),
                        _xyz(l["irradiance"]), l["area"])
            for l in d["lights"])
        self.materials = tuple(
            Scene.Material(m["name"], tuple(m["base_color"]), tuple(m["emission"]), max(m["emission"]) > 0, m["textured"])
            for m in d["materials"])
        b = d["bounds"]
        self.bounds = Scene.Bounds(tuple(b["min"]), tuple(b["max"]), b["diagonal"])

    @property
    def path(self):
        """The glTF file, as given to load()."""
        return self._native.path

    def __repr__(self):
        def count(n, what):
            return "%d %s%s" % (n, what, "" if n == 1 else "s")

        kinds = sorted({l.kind for l in self.lights})
        names = ", ".join(repr(c.name) for c in self.cameras[:4]) + (", ..." if len(self.cameras) > 4 else "")
        low, high = (", ".join("%g" % x for x in corner) for corner in (self.bounds.min, self.bounds.max))
        return "mrcs.Scene(%r: %s, %s, %s (%s), %s (%s), bounds (%s) to (%s))" % (
            self.path, count(self.triangles, "triangle"), count(len(self.materials), "material"),
            count(len(self.cameras), "camera"), names, count(len(self.lights), "light"), ", ".join(kinds) or "none",
            low, high)


def load(path):
    """Loads a glTF scene (.gltf or .glb) and builds its BVH: a Scene, whose renders keep their VPL
    sets and gather points for the next, and which lists its cameras, lights, materials and bounds."""
    return Scene(path)
