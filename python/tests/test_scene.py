"""raylab.load: the figures of `raylab info`."""
import re

import pytest

import raylab


def test_load_matches_raylab_info(cli):
    scene = raylab.load("smallvcm:1", size=(64, 32))
    info = cli("info", "smallvcm:1", "--size", "64x32")
    triangles = int(re.search(r"^triangles\s+(\d+)", info, re.M).group(1))
    lights = int(re.search(r"^lights\s+(\d+)", info, re.M).group(1))
    materials = int(re.search(r"^materials\s+(\d+)", info, re.M).group(1))
    assert (scene.triangles, scene.lights, scene.materials) == (triangles, lights, materials)
    assert scene.triangles > 0 and scene.lights >= 1
    camera = scene.camera
    assert (camera["width"], camera["height"]) == (64, 32)
    lo, hi = scene.bounds
    assert all(a < b for a, b in zip(lo, hi)) and scene.scene_radius > 0
    assert scene.max_depth == 10  # SmallVCM's path length
    assert len(scene.material_names) == scene.materials
    assert "smallvcm:1" in repr(scene)


def test_load_applies_the_camera_options():
    scene = raylab.load("furnace:0.5", lookat=(0, 0, 0, 1, 0, 0), fov=90)
    assert scene.camera["forward"] == pytest.approx((1, 0, 0), abs=1e-6)
    assert scene.camera["fov"] == pytest.approx(90, rel=1e-5)
    assert scene.spheres == 0 and scene.instances >= 0


def test_load_errors(tmp_path):
    with pytest.raises(FileNotFoundError):
        raylab.load(tmp_path / "nothing.ply")
    with pytest.raises(ValueError, match="--size"):
        raylab.load("furnace:0.5", size=(8,))
    with pytest.raises(ValueError, match="unknown keyword 'spp'"):
        raylab.load("furnace:0.5", spp=4)
