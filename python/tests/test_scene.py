"""A Scene lists what it holds; a camera given as look-at + fov renders as the scene's own."""
import json
import math

import numpy as np
import pytest

import mrcs
from conftest import CORNELL, SMALL, run_cli


def rotate(q, v):
    """v turned by the unit quaternion q = [x, y, z, w] (glTF's order)."""
    x, y, z, w = q
    u = np.array([x, y, z])
    v = np.asarray(v, dtype=float)
    return 2 * u.dot(v) * u + (w * w - u.dot(u)) * v + 2 * w * np.cross(u, v)


@pytest.fixture(scope="module")
def cornell():
    with open(CORNELL) as f:
        return mrcs.load(CORNELL), json.load(f)


def test_cameras_are_the_gltfs_camera_nodes(cornell):
    scene, gltf = cornell
    nodes = [n for n in gltf["nodes"] if "camera" in n]
    assert [c.name for c in scene.cameras] == [n["name"] for n in nodes]
    width, height = gltf["scenes"][0]["extras"]["image_size"]
    for camera, node in zip(scene.cameras, nodes):
        lens = gltf["cameras"][node["camera"]]
        assert camera.projection == lens["type"] == "perspective"
        assert camera.position == pytest.approx(node["translation"], abs=1e-6)
        assert camera.direction == pytest.approx(rotate(node["rotation"], [0, 0, -1]), abs=1e-6)
        assert camera.up == pytest.approx(rotate(node["rotation"], [0, 1, 0]), abs=1e-6)
        assert camera.fov == pytest.approx(math.degrees(lens["perspective"]["yfov"]), rel=1e-6)
        assert camera.ymag is None and camera.aspect == width / height


def test_the_light_is_the_cornell_boxs_emissive_quad(cornell):
    scene, gltf = cornell
    (light,) = scene.lights
    # scripts/make_scenes.py: a 0.5 x 0.4 quad at height 1.98 facing down, Le = (1, 0.9, 0.75) x 40.
    (emitter,) = [m for m in gltf["materials"] if "emissiveFactor" in m]
    radiance = np.array(emitter["emissiveFactor"]) * emitter["extensions"]["KHR_materials_emissive_strength"]["emissiveStrength"]
    assert light.kind == "area"
    assert light.position == pytest.approx((0, 1.98, 0), abs=1e-6)
    assert light.direction == pytest.approx((0, -1, 0), abs=1e-6)
    assert light.area == pytest.approx(0.2, rel=1e-6)
    assert light.power == pytest.approx(tuple(math.pi * 0.2 * radiance), rel=1e-6)
    assert light.color == pytest.approx(tuple(radiance / radiance.max()), rel=1e-6)
    assert light.irradiance is None


def test_materials_and_bounds_are_the_gltfs(cornell):
    scene, gltf = cornell
    # The glTF's, then glTF's default material, for primitives that name none.
    assert [m.name for m in scene.materials] == [m["name"] for m in gltf["materials"]] + ["default"]
    for mine, theirs in zip(scene.materials, gltf["materials"]):
        assert mine.base_color == pytest.approx(theirs["pbrMetallicRoughness"]["baseColorFactor"][:3], rel=1e-6)
        assert mine.emissive == ("emissiveFactor" in theirs) and not mine.textured
    # The room of scripts/make_scenes.py: (-1, 0, -1) to (1, 2, 1), everything inside it.
    assert scene.bounds == mrcs.Scene.Bounds((-1.0, 0.0, -1.0), (1.0, 2.0, 1.0), pytest.approx(math.sqrt(12), rel=1e-6))
    assert scene.triangles > 0
    assert repr(scene) == ("mrcs.Scene(%r: %d triangles, 7 materials, 1 camera ('front'), 1 light (area), "
                           "bounds (-1, 0, -1) to (1, 2, 1))" % (CORNELL, scene.triangles))


def test_a_camera_is_its_look_at_text():
    camera = mrcs.Camera((0, 1, 3.4), np.array([0.0, 1.0, 0.0]), fov=40)
    assert str(camera) == "eye=0.0,1.0,3.4;target=0.0,1.0,0.0;up=0.0,1.0,0.0;fov=40.0"
    assert camera == mrcs.Camera(eye=[0, 1, 3.4], target=(0, 1, 0), up=(0, 1, 0), fov=40.0)
    with pytest.raises(mrcs.Error, match=r"^Camera: eye needs three numbers X, Y, Z, not \(0, 1\)$"):
        mrcs.Camera((0, 1), (0, 0, 0))


def test_a_look_at_camera_at_a_scene_cameras_pose_renders_its_image(cornell):
    scene, _ = cornell
    flags = dict(SMALL, width=32)
    by_index = mrcs.render(scene, camera=0, **flags)
    look_at = scene.cameras[0].look_at()
    by_pose = mrcs.render(scene, camera=look_at, **flags)
    assert by_pose.report["reused"] == ["scene", "vpls"], "the camera is part of the gather points' key"
    assert np.array_equal(by_pose.image, by_index.image)
    # Another pose renders another image.
    moved = mrcs.Camera(look_at.eye, (0.3, 1.0, 0.0), fov=look_at.fov)
    assert not np.array_equal(mrcs.render(scene, camera=moved, **flags).image, by_index.image)


def test_a_malformed_look_at_is_one_line_from_python_and_the_command_line():
    message = "--camera: 'eye=0,1;target=0,0,0': eye '0,1' is not three numbers X,Y,Z"
    with pytest.raises(mrcs.Error) as e:
        mrcs.render(CORNELL, camera="eye=0,1;target=0,0,0", **SMALL)
    assert message in str(e.value) and "\n" not in str(e.value).strip()
    r = run_cli("render", CORNELL, "--camera", "eye=0,1;target=0,0,0", "--width", "8")
    assert r.returncode != 0 and message in r.stderr
    with pytest.raises(mrcs.Error, match="eye and target are the same point"):
        mrcs.render(CORNELL, camera=mrcs.Camera((0, 1, 0), (0, 1, 0)), **SMALL)
