#!/usr/bin/env python3
"""Writes the shipped scenes to scenes/NAME.gltf (+ NAME.bin). Standard library only.

    python3 scripts/make_scenes.py [--out scenes]

cornell_box  red left wall, green right wall, a sphere, a torus (non-convex), a small area light
holed_wall   the report's Figure 5: a point light in the right part of a room shines through a wall
             with holes onto a large red plane (the left part's end wall), which lights the rest of
             the left part; camera 0 looks away from the wall (left part hidden), camera 1 through the holes
stress       a room with 16 finely tessellated spheres and tori (over 100k triangles)
"""
import argparse
import json
import math
import os
import struct


def normalize(v):
    n = math.sqrt(sum(c * c for c in v))
    return [c / n for c in v]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def add(a, b):
    return [x + y for x, y in zip(a, b)]


def scale(a, s):
    return [x * s for x in a]


class Mesh:
    def __init__(self):
        self.positions, self.normals, self.indices = [], [], []

    def quad(self, corner, edge_u, edge_v):
        """Quad corner + [0,1]^2 (edge_u, edge_v); its front face is edge_u x edge_v (CCW)."""
        base = len(self.positions) // 3
        n = normalize(cross(edge_u, edge_v))
        for p in (corner, add(corner, edge_u), add(add(corner, edge_u), edge_v), add(corner, edge_v)):
            self.positions += p
            self.normals += n
        self.indices += [base, base + 1, base + 2, base, base + 2, base + 3]

    def parametric(self, nu, nv, point, normal):
        """Grid surface over (u, v) in [0,1]^2 with smooth normals, front face along `normal`."""
        base = len(self.positions) // 3
        for j in range(nv + 1):
            for i in range(nu + 1):
                u, v = i / nu, j / nv
                self.positions += point(u, v)
                self.normals += normal(u, v)
        for j in range(nv):
            for i in range(nu):
                a = base + j * (nu + 1) + i
                b, c, d = a + 1, a + nu + 2, a + nu + 1
                self.indices += [a, b, c, a, c, d]

    def sphere(self, centre, radius, nu=48, nv=24):
        def normal(u, v):
            th, ph = math.pi * v, 2 * math.pi * u
            return [math.sin(th) * math.cos(ph), math.cos(th), -math.sin(th) * math.sin(ph)]
        self.parametric(nu, nv, lambda u, v: add(centre, scale(normal(u, v), radius)), normal)

    def torus(self, centre, major, minor, nu=64, nv=32):
        """Torus around the local y axis (lying flat), outward normals."""
        def normal(u, v):
            a, b = 2 * math.pi * u, 2 * math.pi * v
            return [math.cos(b) * math.cos(a), math.sin(b), -math.cos(b) * math.sin(a)]
        def point(u, v):
            a = 2 * math.pi * u
            ring = [major * math.cos(a), 0.0, -major * math.sin(a)]
            return add(add(centre, ring), scale(normal(u, v), minor))
        self.parametric(nu, nv, point, normal)


class Gltf:
    def __init__(self):
        self.doc = {"asset": {"version": "2.0", "generator": "mrcs scripts/make_scenes.py"},
                    "scenes": [{"nodes": []}], "scene": 0, "nodes": [], "meshes": [], "materials": [],
                    "accessors": [], "bufferViews": [], "buffers": [], "cameras": []}
        self.bin = bytearray()

    def _view(self, data, target):
        while len(self.bin) % 4:
            self.bin.append(0)
        self.doc["bufferViews"].append({"buffer": 0, "byteOffset": len(self.bin), "byteLength": len(data),
                                        "target": target})
        self.bin += data
        return len(self.doc["bufferViews"]) - 1

    def _accessor(self, values, kind):
        if kind == "SCALAR":
            view = self._view(struct.pack("<%dI" % len(values), *values), 34963)
            acc = {"bufferView": view, "componentType": 5125, "count": len(values), "type": "SCALAR"}
        else:
            view = self._view(struct.pack("<%df" % len(values), *values), 34962)
            acc = {"bufferView": view, "componentType": 5126, "count": len(values) // 3, "type": "VEC3"}
            if kind == "POSITION":
                acc["min"] = [min(values[i::3]) for i in range(3)]
                acc["max"] = [max(values[i::3]) for i in range(3)]
        self.doc["accessors"].append(acc)
        return len(self.doc["accessors"]) - 1

    def material(self, name, colour, emission=None, strength=1.0):
        m = {"name": name, "pbrMetallicRoughness": {"baseColorFactor": list(colour) + [1.0],
                                                    "metallicFactor": 0.0, "roughnessFactor": 1.0}}
        if emission:
            m["emissiveFactor"] = list(emission)
            if strength != 1.0:
                m["extensions"] = {"KHR_materials_emissive_strength": {"emissiveStrength": strength}}
                self.doc.setdefault("extensionsUsed", []).append("KHR_materials_emissive_strength")
        self.doc["materials"].append(m)
        return len(self.doc["materials"]) - 1

    def mesh(self, name, mesh, material, smooth=True, **node):
        attributes = {"POSITION": self._accessor(mesh.positions, "POSITION")}
        if smooth:
            attributes["NORMAL"] = self._accessor(mesh.normals, "NORMAL")
        prim = {"attributes": attributes, "indices": self._accessor(mesh.indices, "SCALAR"), "material": material}
        self.doc["meshes"].append({"name": name, "primitives": [prim]})
        self.node(name, mesh=len(self.doc["meshes"]) - 1, **node)

    def node(self, name, **fields):
        self.doc["nodes"].append(dict(name=name, **fields))
        self.doc["scenes"][0]["nodes"].append(len(self.doc["nodes"]) - 1)
        return len(self.doc["nodes"]) - 1

    @staticmethod
    def look_rotation(eye, target):
        """The quaternion [x, y, z, w] that turns -Z towards target (+Y up), as cameras and spots look."""
        f = normalize([t - e for t, e in zip(target, eye)])
        r = normalize(cross(f, [0, 1, 0]))
        u = cross(r, f)
        z = scale(f, -1)
        m = [[r[0], u[0], z[0]], [r[1], u[1], z[1]], [r[2], u[2], z[2]]]
        w = math.sqrt(max(0.0, 1 + m[0][0] + m[1][1] + m[2][2])) / 2
        x = math.copysign(math.sqrt(max(0.0, 1 + m[0][0] - m[1][1] - m[2][2])) / 2, m[2][1] - m[1][2])
        y = math.copysign(math.sqrt(max(0.0, 1 - m[0][0] + m[1][1] - m[2][2])) / 2, m[0][2] - m[2][0])
        zq = math.copysign(math.sqrt(max(0.0, 1 - m[0][0] - m[1][1] + m[2][2])) / 2, m[1][0] - m[0][1])
        return [x, y, zq, w]

    def camera(self, name, eye, target, yfov):
        self.doc["cameras"].append({"name": name, "type": "perspective",
                                    "perspective": {"yfov": yfov, "znear": 0.01}})
        self.node(name, camera=len(self.doc["cameras"]) - 1, translation=list(eye),
                  rotation=self.look_rotation(eye, target))

    def punctual_light(self, name, position, colour, intensity, target=None, cone=None):
        """A point light, or with target and cone = (inner, outer) radians a spot aimed at target."""
        ext = self.doc.setdefault("extensions", {}).setdefault("KHR_lights_punctual", {"lights": []})
        light = {"name": name, "type": "point", "color": list(colour), "intensity": intensity}
        node = {"translation": list(position)}
        if target is not None:
            light["type"] = "spot"
            light["spot"] = {"innerConeAngle": cone[0], "outerConeAngle": cone[1]}
            node["rotation"] = self.look_rotation(position, target)
        ext["lights"].append(light)
        self.doc.setdefault("extensionsUsed", []).append("KHR_lights_punctual")
        self.node(name, extensions={"KHR_lights_punctual": {"light": len(ext["lights"]) - 1}}, **node)

    def write(self, folder, name, image_size):
        self.doc["scenes"][0]["extras"] = {"image_size": list(image_size)}
        if "extensionsUsed" in self.doc:
            self.doc["extensionsUsed"] = sorted(set(self.doc["extensionsUsed"]))
        self.doc["buffers"] = [{"uri": name + ".bin", "byteLength": len(self.bin)}]
        with open(os.path.join(folder, name + ".bin"), "wb") as f:
            f.write(self.bin)
        with open(os.path.join(folder, name + ".gltf"), "w") as f:
            json.dump(self.doc, f, indent=1)
            f.write("\n")
        triangles = sum(self.doc["accessors"][p["indices"]]["count"] // 3
                        for m in self.doc["meshes"] for p in m["primitives"])
        print("wrote %s/%s.gltf: %d triangles" % (folder, name, triangles))


def room(g, lo, hi, white, left=None, right=None):
    """Walls of the box lo..hi, open at the front (z = hi); left (x = lo) and right (x = hi) may have own materials."""
    (x0, y0, z0), (x1, y1, z1) = lo, hi
    dx, dy, dz = x1 - x0, y1 - y0, z1 - z0
    walls = [("floor", [x0, y0, z0], [0, 0, dz], [dx, 0, 0], white),
             ("ceiling", [x0, y1, z0], [dx, 0, 0], [0, 0, dz], white),
             ("back", [x0, y0, z0], [dx, 0, 0], [0, dy, 0], white),
             ("left", [x0, y0, z0], [0, dy, 0], [0, 0, dz], white if left is None else left),
             ("right", [x1, y0, z0], [0, 0, dz], [0, dy, 0], white if right is None else right)]
    for name, corner, eu, ev, mat in walls:
        m = Mesh()
        m.quad(corner, eu, ev)
        g.mesh(name, m, mat, smooth=False)


def area_light(g, centre, size_x, size_z, material):
    """A horizontal quad facing down (-y)."""
    m = Mesh()
    m.quad([centre[0] - size_x / 2, centre[1], centre[2] - size_z / 2], [size_x, 0, 0], [0, 0, size_z])
    g.mesh("light", m, material, smooth=False)


def cornell_room(g):
    """The Cornell box's room (red left, green right wall) and its light."""
    white = g.material("white", (0.75, 0.75, 0.75))
    red = g.material("red", (0.63, 0.065, 0.05))
    green = g.material("green", (0.14, 0.45, 0.091))
    light = g.material("light", (0.78, 0.78, 0.78), emission=(1.0, 0.9, 0.75), strength=40.0)
    room(g, (-1, 0, -1), (1, 2, 1), white, left=red, right=green)
    area_light(g, (0, 1.98, 0), 0.5, 0.4, light)


def cornell_box(folder):
    g = Gltf()
    cornell_room(g)
    blue = g.material("pale blue", (0.55, 0.65, 0.8))
    yellow = g.material("yellow", (0.8, 0.7, 0.3))
    s = Mesh()
    s.sphere([0, 0, 0], 0.4)
    g.mesh("sphere", s, blue, translation=[-0.42, 0.4, -0.3])
    t = Mesh()
    t.torus([0, 0, 0], 0.3, 0.11)
    # Standing up and turned towards the camera: a node rotation (TRS) and a non-convex shape.
    q = (math.sin(math.radians(70) / 2), 0.0, 0.0, math.cos(math.radians(70) / 2))
    g.mesh("torus", t, yellow, translation=[0.45, 0.42, 0.25], rotation=list(q))
    g.camera("front", [0, 1, 3.4], [0, 1, 0], 0.80)
    g.write(folder, "cornell_box", (512, 512))


def holed_wall(folder):
    g = Gltf()
    white = g.material("white", (0.7, 0.7, 0.7))
    grey = g.material("grey floor", (0.5, 0.5, 0.5))
    red = g.material("red plane", (0.85, 0.08, 0.06))
    x0, x1, y1, z0, z1, wall_x = -4.0, 4.0, 2.5, -2.0, 2.0, -1.0
    for name, corner, eu, ev, mat in [
            ("red plane", [x0, 0, z0], [0, 0, z1 - z0], [wall_x - x0, 0, 0], red),  # the left part's floor
            ("floor", [wall_x, 0, z0], [0, 0, z1 - z0], [x1 - wall_x, 0, 0], grey),
            ("ceiling", [x0, y1, z0], [x1 - x0, 0, 0], [0, 0, z1 - z0], white),
            ("back", [x0, 0, z0], [x1 - x0, 0, 0], [0, y1, 0], white),
            ("front", [x0, 0, z1], [0, y1, 0], [x1 - x0, 0, 0], white),
            ("right end", [x1, 0, z0], [0, 0, z1 - z0], [0, y1, 0], white),
            ("left end", [x0, 0, z0], [0, y1, 0], [0, 0, z1 - z0], white)]:
        m = Mesh()
        m.quad(corner, eu, ev)
        g.mesh(name, m, mat, smooth=False)
    # The wall with holes: 0.25 m cells over (z, y); two rows of four holes, 0.75 m wide.
    m = Mesh()
    nz, ny = 16, 10
    dz, dy = (z1 - z0) / nz, y1 / ny
    for j in range(ny):
        for i in range(nz):
            if j in (1, 2, 3, 5, 6) and i % 4 != 0:
                continue
            m.quad([wall_x, j * dy, z0 + i * dz], [0, dy, 0], [0, 0, dz])
    g.mesh("holed wall", m, white, smooth=False)
    # The only light: a point light in the right part. What passes the holes lands on the red
    # plane, whose bounce is nearly all the light of the rest of the left part.
    g.punctual_light("lamp", [-0.45, 2.0, 0.3], (1.0, 0.95, 0.85), 8.0)
    g.camera("right part (left part hidden)", [-0.6, 1.5, -1.5], [4.0, 0.7, 0.8], 0.9)
    g.camera("through the holes", [1.6, 1.0, 1.5], [-4.0, 0.8, -1.4], 0.8)
    g.write(folder, "holed_wall", (640, 360))


def stress(folder):
    g = Gltf()
    cornell_room(g)
    colours = [g.material("c%d" % k, c) for k, c in enumerate(
        [(0.8, 0.8, 0.8), (0.8, 0.5, 0.3), (0.3, 0.5, 0.8), (0.6, 0.75, 0.4)])]
    k = 0
    for j in range(4):
        for i in range(4):
            centre = [-0.72 + 0.48 * i, 0.0, -0.72 + 0.48 * j]
            m = Mesh()
            if (i + j) % 2 == 0:
                m.sphere([0, 0, 0], 0.17, nu=96, nv=48)
                g.mesh("sphere %d" % k, m, colours[k % 4], translation=[centre[0], 0.17 + 0.3 * (j % 2), centre[2]])
            else:
                m.torus([0, 0, 0], 0.15, 0.06, nu=96, nv=48)
                g.mesh("torus %d" % k, m, colours[k % 4], translation=[centre[0], 0.5, centre[2]],
                       rotation=[math.sin(0.5), 0.0, 0.0, math.cos(0.5)])
            k += 1
    g.camera("front", [0, 1, 3.4], [0, 0.8, 0], 0.80)
    g.write(folder, "stress", (512, 512))


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", default=os.path.join(os.path.dirname(__file__), "..", "scenes"))
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    cornell_box(args.out)
    holed_wall(args.out)
    stress(args.out)


if __name__ == "__main__":
    main()
