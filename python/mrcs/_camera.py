"""A camera given by where it stands and what it looks at (docs/DESIGN.md section 16)."""
from dataclasses import dataclass

from ._mrcs import Error


def _point(name, value):
    try:
        point = tuple(float(x) for x in value)
    except TypeError:
        point = ()
    if len(point) != 3:
        raise Error("Camera: %s needs three numbers X, Y, Z, not %r" % (name, value))
    return point


@dataclass(frozen=True)
class Camera:
    """A perspective camera at `eye` looking at `target`, with `up` towards the image's top and a
    vertical field of view of `fov` degrees: mrcs.render(scene, camera=mrcs.Camera((0, 1, 3), (0, 1, 0))).

    Its str() is `--camera`'s look-at text, "eye=X,Y,Z;target=X,Y,Z;up=X,Y,Z;fov=DEG", which the
    library checks (eye apart from target, up not along the view, fov in (0, 180)).
    """

    eye: tuple
    target: tuple
    up: tuple = (0.0, 1.0, 0.0)
    fov: float = 45.0

    def __post_init__(self):
        for name in ("eye", "target", "up"):
            object.__setattr__(self, name, _point(name, getattr(self, name)))
        object.__setattr__(self, "fov", float(self.fov))

    def __str__(self):
        xyz = lambda p: ",".join(map(repr, p))
        return "eye=%s;target=%s;up=%s;fov=%r" % (xyz(self.eye), xyz(self.target), xyz(self.up), self.fov)
