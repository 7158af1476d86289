#!/usr/bin/env python3
"""Writes the shipped scenes to scenes/NAME.gltf (+ NAME.bin). Standard library only.

    python3 scripts/make_scenes.py [--out scenes]

cornell_box  red left wall, green right wall, a sphere, a torus (non-convex), a small area light
holed_wall   the report's Figure 5: a point light in the right part of a room shines through a wall
             with holes onto a large red plane (the left part's end wall), which lights the rest of
             the left part; camera 0 looks away from the wall (left part hidden), camera 1 through the holes
stress       a room with 16 finely tessellated spheres and tori (over 100k triangles)
atrium       a Sponza-like courtyard: two storeys of arcades (tessellated columns and arches, over 300k
             triangles) around an open roof, cloth banners with alpha-masked holes, a low directional sun;
             camera 0 in a gallery lit mostly by bounced light, camera 1 over the courtyard. Meant to be
             rendered with --env scenes/sky.hdr (a sky gradient with a glow around the sun, also written here)
office       an open-plan office lit only by 208 small emissive ceiling panels and four spots, with desks,
             partitions and cabinets: the many-light problem with real lights
glossy_cornell_box  the Cornell room with a glossy dielectric floor, a rough gold block and a copper sphere
roughness/glossy_cornell_rR  the same with every glossy surface (floor, block, sphere) at roughness R, for R in
             0.05 0.1 0.25 0.5 1: the roughness study's scenes (studies/glossy.json)
spheres      a MetalRoughSpheres-like grid (metallic 0..1 x roughness 0.05..1) under a sun (and --env scenes/sky.hdr)
glossy_office  the office with a polished floor and lacquered desks, at 160 x 100
sunroom      a closed room lit only by a low sun through one large window in its left wall; the camera
             looks up at the ceiling, the far walls and a cabinet, none of which the sun reaches: every
             pixel's light is the bounce off the sunlit floor (docs/EQUAL_TIME.md)
"""
import argparse
import base64
import json
import math
import os
import struct
import zlib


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
        self.positions, self.normals, self.indices, self.uvs = [], [], [], []

    def quad(self, corner, edge_u, edge_v):
        """Quad corner + [0,1]^2 (edge_u, edge_v); its front face is edge_u x edge_v (CCW). Its uvs run
        (0,1) at the corner to (1,0) at the opposite one: the texture's top row along edge_v's end."""
        base = len(self.positions) // 3
        n = normalize(cross(edge_u, edge_v))
        for p in (corner, add(corner, edge_u), add(add(corner, edge_u), edge_v), add(corner, edge_v)):
            self.positions += p
            self.normals += n
        self.uvs += [0, 1, 1, 1, 1, 0, 0, 0]
        self.indices += [base, base + 1, base + 2, base, base + 2, base + 3]

    def box(self, lo, hi):
        """The six outward faces of the box lo..hi."""
        (x0, y0, z0), (x1, y1, z1) = lo, hi
        dx, dy, dz = x1 - x0, y1 - y0, z1 - z0
        self.quad([x0, y0, z0], [dx, 0, 0], [0, 0, dz])  # bottom
        self.quad([x0, y1, z0], [0, 0, dz], [dx, 0, 0])  # top
        self.quad([x0, y0, z0], [0, dy, 0], [dx, 0, 0])  # -z
        self.quad([x0, y0, z1], [dx, 0, 0], [0, dy, 0])  # +z
        self.quad([x0, y0, z0], [0, 0, dz], [0, dy, 0])  # -x
        self.quad([x1, y0, z0], [0, dy, 0], [0, 0, dz])  # +x

    def cylinder(self, base, radius, height, nu, nv):
        """An open vertical cylinder standing on base, outward smooth normals."""
        def normal(u, v):
            a = 2 * math.pi * u
            return [math.cos(a), 0.0, -math.sin(a)]
        self.parametric(nu, nv, lambda u, v: add(base, add(scale(normal(u, v), radius), [0, v * height, 0])), normal)

    def parametric(self, nu, nv, point, normal):
        """Grid surface over (u, v) in [0,1]^2 with smooth normals, front face along `normal`."""
        base = len(self.positions) // 3
        for j in range(nv + 1):
            for i in range(nu + 1):
                u, v = i / nu, j / nv
                self.positions += point(u, v)
                self.normals += normal(u, v)
                self.uvs += [u, 1 - v]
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
        elif kind == "VEC2":
            view = self._view(struct.pack("<%df" % len(values), *values), 34962)
            acc = {"bufferView": view, "componentType": 5126, "count": len(values) // 2, "type": "VEC2"}
        else:
            view = self._view(struct.pack("<%df" % len(values), *values), 34962)
            acc = {"bufferView": view, "componentType": 5126, "count": len(values) // 3, "type": "VEC3"}
            if kind == "POSITION":
                acc["min"] = [min(values[i::3]) for i in range(3)]
                acc["max"] = [max(values[i::3]) for i in range(3)]
        self.doc["accessors"].append(acc)
        return len(self.doc["accessors"]) - 1

    def material(self, name, colour, emission=None, strength=1.0, metallic=0.0, roughness=1.0):
        """glTF's default metallicFactor is 1: every material says its own (a rough dielectric unless told)."""
        m = {"name": name, "pbrMetallicRoughness": {"baseColorFactor": list(colour) + [1.0],
                                                    "metallicFactor": metallic, "roughnessFactor": roughness}}
        if emission:
            m["emissiveFactor"] = list(emission)
            if strength != 1.0:
                m["extensions"] = {"KHR_materials_emissive_strength": {"emissiveStrength": strength}}
                self.doc.setdefault("extensionsUsed", []).append("KHR_materials_emissive_strength")
        self.doc["materials"].append(m)
        return len(self.doc["materials"]) - 1

    def masked_material(self, name, width, height, rgba, cutoff=0.5):
        """A material whose base colour is an embedded RGBA PNG texture, alpha-tested (alphaMode MASK)."""
        self.doc.setdefault("images", []).append({"uri": "data:image/png;base64," +
                                                  base64.b64encode(png_rgba(width, height, rgba)).decode()})
        self.doc.setdefault("samplers", []).append({"magFilter": 9728, "wrapS": 33071, "wrapT": 33071})
        self.doc.setdefault("textures", []).append({"source": len(self.doc["images"]) - 1,
                                                    "sampler": len(self.doc["samplers"]) - 1})
        m = {"name": name, "alphaMode": "MASK", "alphaCutoff": cutoff, "doubleSided": True,
             "pbrMetallicRoughness": {"baseColorTexture": {"index": len(self.doc["textures"]) - 1},
                                      "metallicFactor": 0.0, "roughnessFactor": 1.0}}
        self.doc["materials"].append(m)
        return len(self.doc["materials"]) - 1

    def mesh(self, name, mesh, material, smooth=True, uvs=False, **node):
        attributes = {"POSITION": self._accessor(mesh.positions, "POSITION")}
        if smooth:
            attributes["NORMAL"] = self._accessor(mesh.normals, "NORMAL")
        if uvs:
            attributes["TEXCOORD_0"] = self._accessor(mesh.uvs, "VEC2")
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

    def directional_light(self, name, direction, colour, irradiance):
        """A sun whose light travels along `direction` (its node's -Z), of irradiance colour x irradiance."""
        ext = self.doc.setdefault("extensions", {}).setdefault("KHR_lights_punctual", {"lights": []})
        ext["lights"].append({"name": name, "type": "directional", "color": list(colour), "intensity": irradiance})
        self.doc.setdefault("extensionsUsed", []).append("KHR_lights_punctual")
        # A node looking from the origin along the light; up must not be parallel to it.
        self.node(name, extensions={"KHR_lights_punctual": {"light": len(ext["lights"]) - 1}},
                  rotation=self.look_rotation([0, 0, 0], direction))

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


def png_rgba(width, height, rgba):
    """An 8-bit RGBA PNG (rows top first, 4 bytes per pixel)."""
    def chunk(kind, data):
        body = kind + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body) & 0xffffffff)
    raw = b"".join(b"\0" + bytes(rgba[4 * width * y:4 * width * (y + 1)]) for y in range(height))
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 6, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


def write_hdr(path, width, height, radiance):
    """A Radiance .hdr (RGBE, flat scanlines, top row first) of radiance(x, y) -> (r, g, b)."""
    out = bytearray(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y %d +X %d\n" % (height, width))
    for y in range(height):
        for x in range(width):
            c = radiance(x, y)
            v = max(c)
            if v < 1e-32:
                out += b"\0\0\0\0"
                continue
            m, e = math.frexp(v)
            f = m * 256.0 / v
            out += bytes([min(255, int(c[0] * f)), min(255, int(c[1] * f)), min(255, int(c[2] * f)), e + 128])
    with open(path, "wb") as f:
        f.write(out)
    print("wrote %s: %dx%d" % (path, width, height))


def room(g, lo, hi, white, left=None, right=None, floor=None):
    """Walls of the box lo..hi, open at the front (z = hi); left (x = lo), right (x = hi) and the floor may have own materials."""
    (x0, y0, z0), (x1, y1, z1) = lo, hi
    dx, dy, dz = x1 - x0, y1 - y0, z1 - z0
    walls = [("floor", [x0, y0, z0], [0, 0, dz], [dx, 0, 0], white if floor is None else floor),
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


def cornell_room(g, floor=None):
    """The Cornell box's room (red left, green right wall) and its light."""
    white = g.material("white", (0.75, 0.75, 0.75))
    red = g.material("red", (0.63, 0.065, 0.05))
    green = g.material("green", (0.14, 0.45, 0.091))
    light = g.material("light", (0.78, 0.78, 0.78), emission=(1.0, 0.9, 0.75), strength=40.0)
    room(g, (-1, 0, -1), (1, 2, 1), white, left=red, right=green, floor=floor)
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
    # yfov 0.78: the frustum meets the open front (z = 1, 2.4 ahead) at 0.987 of the box's half
    # size, so no pixel sees past the box (at 0.80 it met it at 1.015: a black rim). 0.01 right
    # of the box's axis: centred, the creases of the walls project onto the image's diagonals, so
    # a square image's diagonal pixel centres see exactly the crease, and which wall such a ray
    # hits is a tie that Embree breaks differently on each ISA.
    g.camera("front", [0.01, 1, 3.4], [0.01, 1, 0], 0.78)
    g.write(folder, "cornell_box", (512, 512))


def glossy_cornell_box(folder, roughness=None):
    """The Cornell box with a glossy dielectric floor, a rough gold block and a smooth copper sphere;
    with roughness r, every one of those three takes roughnessFactor r, written as
    roughness/glossy_cornell_r{r:g} (the roughness study's scenes, docs/DESIGN.md section 18)."""
    def glossy(own):
        return own if roughness is None else roughness

    g = Gltf()
    cornell_room(g, floor=g.material("glossy floor", (0.7, 0.7, 0.7), roughness=glossy(0.25)))
    gold = g.material("rough gold", (1.0, 0.78, 0.34), metallic=1.0, roughness=glossy(0.45))
    copper = g.material("copper", (0.95, 0.64, 0.54), metallic=1.0, roughness=glossy(0.15))
    b = Mesh()
    b.box([0.1, 0.0, -0.5], [0.7, 0.9, 0.1])
    g.mesh("gold block", b, gold, smooth=False)
    s = Mesh()
    s.sphere([0, 0, 0], 0.33, 32, 16)
    g.mesh("copper sphere", s, copper, translation=[-0.45, 0.33, 0.2])
    g.camera("front", [0.01, 1, 3.4], [0.01, 1, 0], 0.78)
    if roughness is None:
        g.write(folder, "glossy_cornell_box", (128, 128))
    else:
        os.makedirs(os.path.join(folder, "roughness"), exist_ok=True)
        g.write(os.path.join(folder, "roughness"), "glossy_cornell_r%g" % roughness, (128, 128))


def spheres(folder):
    """A MetalRoughSpheres-like grid: metallic 0..1 down the rows, roughness 0.05..1 across, on a grey
    ground, under a low sun; meant to be rendered with --env scenes/sky.hdr as well."""
    g = Gltf()
    g.mesh("ground", ground_quad(), g.material("ground", (0.5, 0.5, 0.5)), smooth=False)
    metallics, roughnesses = (0.0, 0.25, 0.5, 0.75, 1.0), (0.05, 0.25, 0.5, 0.75, 1.0)
    for row, metallic in enumerate(metallics):
        for col, roughness in enumerate(roughnesses):
            mat = g.material("m%.2f r%.2f" % (metallic, roughness), (0.9, 0.55, 0.3), metallic=metallic, roughness=roughness)
            m = Mesh()
            m.sphere([0, 0, 0], 0.4, 32, 16)
            g.mesh("sphere m%.2f r%.2f" % (metallic, roughness), m, mat,
                   translation=[-2.0 + col, 0.4, -2.0 + row])
    elevation = math.radians(40.0)
    g.directional_light("sun", [0.5 * math.cos(elevation), -math.sin(elevation), -0.866 * math.cos(elevation)],
                        (1.0, 0.95, 0.85), 3.0)
    g.camera("above", [0.0, 4.2, 4.6], [0.0, 0.0, -0.2], 0.75)
    g.write(folder, "spheres", (160, 128))


def ground_quad(half=6.0):
    m = Mesh()
    m.quad([-half, 0, half], [2 * half, 0, 0], [0, 0, -2 * half])
    return m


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


# The atrium's sun: low (30 degrees up), raking across the courtyard; the sky map's glow is around it.
ATRIUM_SUN = normalize([math.cos(math.radians(30)) * math.cos(math.radians(25)), -math.sin(math.radians(30)),
                        math.cos(math.radians(30)) * math.sin(math.radians(25))])


def arcade_bay(mesh, x_front, x_back, z0, z1, spring, top, n=48):
    """The wall band over one bay of an arcade between columns at z0 and z1 (facing -x when x_front <
    x_back): front and back faces with a semicircular opening from the columns' edges, and the arch's
    underside (intrados) through the wall."""
    zc, r = 0.5 * (z0 + z1), 0.5 * (z1 - z0) - 0.3
    arc = [(zc - r * math.cos(math.pi * i / n), spring + r * math.sin(math.pi * i / n)) for i in range(n + 1)]
    for x, side in ((x_front, 1), (x_back, -1)):
        # Vertical strips from the arc up to the top; the strips over the column halves are plain.
        strips = [((z0, spring), (zc - r, spring))] + list(zip(arc, arc[1:])) + [((zc + r, spring), (z1, spring))]
        for (za, ya), (zb, yb) in strips:
            a, b = [x, ya, za], [x, yb, zb]
            ta, tb = [x, top, za], [x, top, zb]
            base = len(mesh.positions) // 3
            normal = [-side, 0, 0] if x_front < x_back else [side, 0, 0]
            for p in (a, b, tb, ta):
                mesh.positions += p
                mesh.normals += normal
                mesh.uvs += [0, 0]
            # Wound so the front faces outwards (towards the courtyard at x_front, the gallery at x_back).
            flip = (side == 1) == (x_front < x_back)
            mesh.indices += ([base, base + 2, base + 1, base, base + 3, base + 2] if flip else
                             [base, base + 1, base + 2, base, base + 2, base + 3])
    # The intrados: the half cylinder under the arch, normals towards its axis.
    def point(u, v):
        a = math.pi * u
        return [x_front + (x_back - x_front) * v, spring + r * math.sin(a), zc - r * math.cos(a)]
    def normal(u, v):
        a = math.pi * u
        return [0.0, -math.sin(a), math.cos(a)]
    if x_front < x_back:
        mesh.parametric(n, 4, point, normal)
    else:
        mesh.parametric(n, 4, lambda u, v: point(1 - u, v), lambda u, v: normal(1 - u, v))


def banner_texture(width=32, height=96):
    """Cloth: red with gold bands and a lattice of diamond holes; a zig-zag fringe at the bottom."""
    rgba = []
    for y in range(height):
        for x in range(width):
            u, v = (x + 0.5) / width, (y + 0.5) / height
            band = 0.1 < v < 0.14 or 0.78 < v < 0.82
            hole = (abs((u * 4) % 1 - 0.5) + abs((v * 12) % 1 - 0.5) < 0.22) and 0.2 < v < 0.74
            fringe = v > 0.9 and (v - 0.9) * 10 > 1 - abs((u * 8) % 2 - 1)
            colour = (214, 170, 60) if band else (150, 24, 30)
            rgba += list(colour) + [0 if hole or fringe else 255]
    return width, height, rgba


def atrium(folder):
    g = Gltf()
    stone = g.material("stone", (0.62, 0.58, 0.5))
    floor = g.material("floor", (0.45, 0.42, 0.38))
    plaster = g.material("plaster", (0.75, 0.72, 0.66))
    column_stone = g.material("column", (0.68, 0.64, 0.56))
    banner = g.masked_material("banner", *banner_texture())
    # The courtyard is x in [-5.75, 5.75], z in [-12, 12], open to the sky; galleries 3 m deep on
    # both long sides, two storeys (0-4 m, 4.3-8 m), roofed.
    X, Z, wall = 9.0, 12.0, 0.5
    front = 6.0 - wall / 2
    def solid(name, lo, hi, material):
        m = Mesh()
        m.box(lo, hi)
        g.mesh(name, m, material, smooth=False)
    solid("floor", [-X, -0.2, -Z], [X, 0.0, Z], floor)
    for sx in (-1, 1):
        side = "east" if sx > 0 else "west"
        solid(side + " outer wall", [sx * X if sx < 0 else X - 0.3, 0, -Z], [-X + 0.3 if sx < 0 else X, 8.3, Z], plaster)
        for y0, name in ((4.0, "upper floor"), (8.0, "roof")):
            lo, hi = sorted((sx * front, sx * X))
            solid("%s %s" % (side, name), [lo, y0, -Z], [hi, y0 + 0.3, Z], stone)
    for sz in (-1, 1):
        solid("%s end wall" % ("north" if sz < 0 else "south"), [-X, 0, sz * Z if sz < 0 else Z - 0.4],
              [X, 8.3, -Z + 0.4 if sz < 0 else Z], plaster)
    # Arcades: 8 columns a side a storey, 3 m apart; arches between them, plain wall over the end bays.
    zs = [-10.5 + 3 * k for k in range(8)]
    for sx in (-1, 1):
        for base_y, spring, top in ((0.0, 2.6, 4.0), (4.3, 6.6, 8.0)):
            columns = Mesh()
            for z in zs:
                columns.cylinder([sx * 6.0, base_y + 0.25, z], 0.3, spring - base_y - 0.5, 96, 50)
                columns.box([sx * 6.0 - 0.38, base_y, z - 0.38], [sx * 6.0 + 0.38, base_y + 0.25, z + 0.38])
                columns.box([sx * 6.0 - 0.4, spring - 0.25, z - 0.4], [sx * 6.0 + 0.4, spring, z + 0.4])
            g.mesh("columns", columns, column_stone)
            arches = Mesh()
            x_front, x_back = sx * front, sx * (front + wall)
            for z0, z1 in zip(zs, zs[1:]):
                arcade_bay(arches, x_front, x_back, z0, z1, spring, top)
            g.mesh("arches", arches, stone)
            for z0, z1 in ((-Z + 0.4, zs[0]), (zs[-1], Z - 0.4)):
                lo, hi = sorted((x_front, x_back))
                solid("arcade end", [lo, spring, z0], [hi, top, z1], stone)
    # Banners hang in front of the west upper arcade, their pattern cut out by the alpha mask.
    for k, z in enumerate((-7.5, -1.5, 4.5)):
        m = Mesh()
        m.quad([-5.45, 4.6, z - 0.8], [0, 0, 1.6], [0, 3.2, 0])  # faces +x, into the courtyard
        g.mesh("banner %d" % k, m, banner, smooth=False, uvs=True)
    g.directional_light("sun", ATRIUM_SUN, (1.0, 0.93, 0.8), 6.0)
    g.camera("west gallery", [-7.6, 1.7, 10.6], [-6.6, 1.4, -6.0], 1.0)
    g.camera("over the courtyard", [0.0, 15.0, 15.5], [0.0, 2.0, -3.0], 0.9)
    g.write(folder, "atrium", (640, 360))


def sky(folder, width=128, height=64):
    """A lat-long sky (Mitsuba's convention, row 0 straight up): blue at the zenith, paler at the
    horizon, a warm glow around the atrium's sun and a dull ground below the horizon."""
    towards_sun = scale(ATRIUM_SUN, -1)
    def radiance(x, y):
        u, v = (x + 0.5) / width, (y + 0.5) / height
        theta, phi = math.pi * v, 2 * math.pi * u
        d = [math.sin(theta) * math.sin(phi), math.cos(theta), -math.sin(theta) * math.cos(phi)]
        if d[1] < 0:
            return (0.12, 0.11, 0.1)
        h = 1 - d[1]
        base = [0.12 + 0.5 * h ** 3, 0.25 + 0.45 * h ** 3, 0.6 + 0.3 * h ** 3]
        glow = 2.5 * math.exp(-(1 - sum(a * b for a, b in zip(d, towards_sun))) / 0.02)
        return (base[0] + glow, base[1] + 0.9 * glow, base[2] + 0.7 * glow)
    write_hdr(os.path.join(folder, "sky.hdr"), width, height, radiance)


def office(folder, glossy=False):
    """glossy: glossy_office, a polished floor (a dielectric of roughness 0.2) and lacquered desks (0.35), small images."""
    g = Gltf()
    wall = g.material("wall", (0.72, 0.72, 0.7))
    carpet = g.material("polished floor" if glossy else "carpet", (0.3, 0.32, 0.36), roughness=0.2 if glossy else 1.0)
    ceiling = g.material("ceiling", (0.8, 0.8, 0.8))
    desk = g.material("desk", (0.62, 0.48, 0.32), roughness=0.35 if glossy else 1.0)
    partition = g.material("partition", (0.35, 0.5, 0.62))
    cabinet = g.material("cabinet", (0.55, 0.55, 0.52))
    panel = g.material("ceiling panel", (0.8, 0.8, 0.8), emission=(1.0, 0.97, 0.92), strength=12.0)
    X, Y, Z = 8.0, 3.0, 6.0  # x in [-8, 8], z in [-6, 6]
    room(g, (-X, 0, -Z), (X, Y, Z), wall)
    # The room's floor and ceiling get their own materials: cover them.
    for name, corner, eu, ev, mat in (("carpet", [-X, 0.001, -Z], [0, 0, 2 * Z], [2 * X, 0, 0], carpet),
                                      ("ceiling tiles", [-X, Y - 0.001, -Z], [2 * X, 0, 0], [0, 0, 2 * Z], ceiling),
                                      ("front wall", [-X, 0, Z], [0, Y, 0], [2 * X, 0, 0], wall)):
        m = Mesh()
        m.quad(corner, eu, ev)
        g.mesh(name, m, mat, smooth=False)
    # 16 x 13 = 208 small panels, 0.3 m square, facing down: each its own area light.
    for j in range(13):
        for i in range(16):
            area_light(g, (-7.5 + i, Y - 0.01, -5.4 + 0.9 * j), 0.3, 0.3, panel)
    # Desks in rows with partitions between them; cabinets along the back wall.
    for row, z in enumerate((-3.6, -0.6, 2.4)):
        for col, x in enumerate((-5.6, -2.8, 0.0, 2.8, 5.6)):
            m = Mesh()
            m.box([x - 1.0, 0.72, z - 0.5], [x + 1.0, 0.76, z + 0.5])
            for lx in (x - 0.95, x + 0.91):
                m.box([lx, 0, z - 0.45], [lx + 0.04, 0.72, z + 0.45])
            g.mesh("desk %d.%d" % (row, col), m, desk, smooth=False)
        p = Mesh()
        p.box([-7.0, 0, z - 0.76], [7.0, 1.1, z - 0.7])  # behind the desks, seen from the entrance
        for x in (-4.2, -1.4, 1.4, 4.2):
            p.box([x - 0.03, 0, z - 0.7], [x + 0.03, 1.1, z + 0.6])
        g.mesh("partitions %d" % row, p, partition, smooth=False)
    for k in range(6):
        m = Mesh()
        m.box([-7.5 + 2.6 * k, 0, -Z + 0.05], [-6.1 + 2.6 * k, 1.9, -Z + 0.6])
        g.mesh("cabinet %d" % k, m, cabinet, smooth=False)
    # Four spots on the end walls and the cabinets.
    for k, (pos, target) in enumerate((([-7.6, 2.7, 4.5], [-8.0, 0.8, -2.0]), ([7.6, 2.7, -4.5], [8.0, 0.8, 2.0]),
                                       ([-3.0, 2.8, -3.0], [-3.5, 1.0, -5.9]), ([3.0, 2.8, -3.0], [3.5, 1.0, -5.9]))):
        g.punctual_light("spot %d" % k, pos, (1.0, 0.85, 0.65), 30.0, target=target, cone=(0.25, 0.45))
    g.camera("entrance", [-7.4, 2.55, 5.6], [0.5, 0.2, -2.0], 1.0)
    g.camera("cabinets", [6.5, 1.9, -0.9], [-1.0, 0.9, -5.8], 1.0)
    g.write(folder, "glossy_office" if glossy else "office", (160, 100) if glossy else (640, 400))


def sunroom(folder):
    """6 x 3 x 6 m, closed but for a 5 x 2.6 m window in the wall x = -3. The sun, 35 degrees up, lights a
    3.7 x 5 m patch of the floor and nothing the camera sees: a path tracer's one bounce must find the
    patch (about a third of a ceiling point's view), the sun's orthographic grid puts VPLs right on it."""
    g = Gltf()
    white = g.material("white", (0.75, 0.75, 0.75))
    floor = g.material("floor", (0.6, 0.55, 0.5))
    ceiling = g.material("ceiling", (0.85, 0.85, 0.85))
    blue = g.material("blue", (0.35, 0.45, 0.6))
    X, Y, Z = 3.0, 3.0, 3.0
    wy0, wy1, wz0, wz1 = 0.3, 2.9, -2.5, 2.5  # the window in the left wall (x = -X)
    for name, corner, eu, ev, mat in (("floor", [-X, 0, -Z], [0, 0, 2 * Z], [2 * X, 0, 0], floor),
                                      ("ceiling", [-X, Y, -Z], [2 * X, 0, 0], [0, 0, 2 * Z], ceiling),
                                      ("back", [-X, 0, -Z], [2 * X, 0, 0], [0, Y, 0], white),
                                      ("front", [-X, 0, Z], [0, Y, 0], [2 * X, 0, 0], white),
                                      ("right", [X, 0, -Z], [0, 0, 2 * Z], [0, Y, 0], white)):
        m = Mesh()
        m.quad(corner, eu, ev)
        g.mesh(name, m, mat, smooth=False)
    m = Mesh()  # the left wall around the window
    m.quad([-X, 0, -Z], [0, wy0, 0], [0, 0, 2 * Z])
    m.quad([-X, wy1, -Z], [0, Y - wy1, 0], [0, 0, 2 * Z])
    m.quad([-X, wy0, -Z], [0, wy1 - wy0, 0], [0, 0, wz0 + Z])
    m.quad([-X, wy0, wz1], [0, wy1 - wy0, 0], [0, 0, Z - wz1])
    g.mesh("left wall", m, white, smooth=False)
    b = Mesh()
    b.box([1.6, 0, -2.6], [2.8, 1.0, -1.6])
    g.mesh("cabinet", b, blue, smooth=False)
    elevation = math.radians(35.0)
    g.directional_light("sun", [math.cos(elevation), -math.sin(elevation), 0.0], (1.0, 0.93, 0.8), 6.0)
    g.camera("into the shade", [-2.6, 1.3, 2.6], [1.5, 2.9, -2.0], 0.9)
    g.write(folder, "sunroom", (320, 240))


# The roughness study's values (studies/glossy.json): every glossy surface of glossy_cornell_box at each.
ROUGHNESS_STUDY = (0.05, 0.1, 0.25, 0.5, 1.0)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", default=os.path.join(os.path.dirname(__file__), "..", "scenes"))
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    cornell_box(args.out)
    holed_wall(args.out)
    stress(args.out)
    atrium(args.out)
    sky(args.out)
    office(args.out)
    sunroom(args.out)
    glossy_cornell_box(args.out)
    for roughness in ROUGHNESS_STUDY:
        glossy_cornell_box(args.out, roughness)
    spheres(args.out)
    office(args.out, glossy=True)


if __name__ == "__main__":
    main()
