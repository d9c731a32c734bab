"""glTF 2.0 out: the .glb read back with pygltflib, its CUBICSPLINE translation evaluated
by the glTF specification's formula (written out here, independently of splines.timing),
reproduces the path to 1e-6; rotations are the orientation's quaternions at the stated
rate; the Khronos validator accepts the file; CSV and JSON tables hold the same rows."""

from __future__ import annotations

import csv
import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

from tests.conftest import ROOT, require
from viewer.export.animate import poses, scene_motion
from viewer.export.gltf import write_animation
from viewer.scene import Animation, Camera, CurveSpec, Scene

pygltflib = pytest.importorskip("pygltflib")

VALIDATOR = Path(os.environ.get("SPLINEVIEW_GLTF_VALIDATOR")
                 or ROOT / ".tools" / "gltf-validator") / "node_modules" / "gltf-validator"
COMPONENTS = {"SCALAR": 1, "VEC3": 3, "VEC4": 4}


def path_scene(**animation) -> Scene:
    return Scene(
        camera=Camera(mode="3d", eye=(0, 2, 8)),
        curves=[CurveSpec("kochanek-bartels", [[-2, 0, 0], [-1, 1.5, -1], [0.5, 1, 1],
                                                [2, -0.5, 0], [1, -1.5, -1]],
                          tension=0.2, bias=-0.3, continuity=0.4,
                          times=[0.0, 0.3, 1.6, 2.0, 3.5]),
                CurveSpec("b-spline", [[0, 0, 0], [0.3, 0, 0], [0.3, 0.3, 0], [0, 0.3, 0]],
                          closed=True)],
        animation=Animation(object={"curve": 1}, rate=20.0, **animation))


def read_accessor(gltf, blob: bytes, index: int) -> np.ndarray:
    accessor = gltf.accessors[index]
    view = gltf.bufferViews[accessor.bufferView]
    count, width = accessor.count, COMPONENTS[accessor.type]
    start = (view.byteOffset or 0) + (accessor.byteOffset or 0)
    data = np.frombuffer(blob, dtype=np.float32, count=count * width, offset=start)
    return data.reshape(count, width).astype(np.float64).squeeze()


def gltf_cubic_spline(times, output, t):
    """glTF 2.0 spec, Appendix C: p(t) = (2s³−3s²+1)v_k + t_d(s³−2s²+s)b_k
    + (−2s³+3s²)v_{k+1} + t_d(s³−s²)a_{k+1}; output holds (a_k, v_k, b_k) per key."""
    a, v, b = output.reshape(len(times), 3, -1).transpose(1, 0, 2)
    k = min(max(np.searchsorted(times, t, side="right") - 1, 0), len(times) - 2)
    td = times[k + 1] - times[k]
    s = (t - times[k]) / td
    return ((2 * s**3 - 3 * s**2 + 1) * v[k] + td * (s**3 - 2 * s**2 + s) * b[k]
            + (-2 * s**3 + 3 * s**2) * v[k + 1] + td * (s**3 - s**2) * a[k + 1])


def load(path: Path):
    gltf = pygltflib.GLTF2().load(str(path))
    return gltf, gltf.binary_blob()


def test_translation_is_the_path_in_the_gltf_formula(tmp_path):
    scene = path_scene()
    target = tmp_path / "path.glb"
    write_animation(scene, target)
    gltf, blob = load(target)
    animation = gltf.animations[0]
    by_path = {channel.target.path: animation.samplers[channel.sampler]
               for channel in animation.channels}
    translation = by_path["translation"]
    assert translation.interpolation == "CUBICSPLINE"
    times = read_accessor(gltf, blob, translation.input)
    output = read_accessor(gltf, blob, translation.output)
    np.testing.assert_allclose(times, [0.0, 0.3, 1.6, 2.0, 3.5], atol=1e-7)   # the key times
    motion = scene_motion(scene)
    for t in np.linspace(0, 3.5, 71):
        np.testing.assert_allclose(gltf_cubic_spline(times, output, t), motion.position(t)[0],
                                   atol=1e-6)
    rotation = by_path["rotation"]
    assert rotation.interpolation == "LINEAR"
    rotation_times = read_accessor(gltf, blob, rotation.input)
    np.testing.assert_allclose(rotation_times, np.linspace(0, 3.5, 71), atol=1e-6)  # 20 / s
    quaternions = read_accessor(gltf, blob, rotation.output)
    expected = poses(scene, np.linspace(0, 3.5, 71)).quaternions
    np.testing.assert_allclose(quaternions, expected, atol=1e-6)
    assert gltf.nodes[animation.channels[0].target.node].name == "object"


def test_eased_path_is_sampled_with_exact_velocities(tmp_path):
    scene = path_scene(easing="ease-in-out")
    write_animation(scene, tmp_path / "eased.glb")
    gltf, blob = load(tmp_path / "eased.glb")
    sampler = gltf.animations[0].samplers[0]
    times = read_accessor(gltf, blob, sampler.input)
    output = read_accessor(gltf, blob, sampler.output)
    assert "sampled" in gltf.asset.extras["translation"]
    motion = scene_motion(scene)
    # The 71 samples at 20 per second, and the moment the object passes each inner key
    # (where the KB continuity makes a corner in time).
    t, _ = motion.parameter(times)
    assert len(times) == 71 + 3
    np.testing.assert_allclose(t[np.abs(t - np.round(t)) < 1e-6], [0, 1, 2, 3, 4], atol=1e-6)
    middle = (times[:-1] + times[1:]) / 2
    error = max(np.abs(gltf_cubic_spline(times, output, t) - motion.position(t)[0]).max()
                for t in middle)
    assert error < 3e-4          # O(h⁴), h = 1/20 s; 9e-3 without the keys' own samples


def test_mesh_of_a_curve_object_is_a_line_around_its_origin(tmp_path):
    scene = path_scene()
    write_animation(scene, tmp_path / "m.glb")
    gltf, blob = load(tmp_path / "m.glb")
    primitive = gltf.meshes[gltf.nodes[0].mesh].primitives[0]
    assert primitive.mode == 3          # LINE_STRIP
    points = read_accessor(gltf, blob, primitive.attributes.POSITION)
    np.testing.assert_allclose((points.min(axis=0) + points.max(axis=0)) / 2, 0, atol=1e-6)


@pytest.mark.parametrize("animation", [{}, {"easing": "ease-in", "orientation": "up",
                                            "max_bank": 30.0}], ids=["exact", "sampled"])
def test_khronos_validator_accepts_the_file(tmp_path, animation):
    require(VALIDATOR.exists(), "the glTF validator (scripts/setup_validator.sh) is missing")
    target = tmp_path / "valid.glb"
    write_animation(path_scene(**animation), target)
    completed = subprocess.run(["node", str(ROOT / "scripts" / "validate_gltf.js"),
                                str(target)], capture_output=True, text=True, check=True)
    report = json.loads(completed.stdout)
    issues = report["issues"]
    assert issues["numErrors"] == 0 and issues["numWarnings"] == 0, issues["messages"]
    assert report["info"]["animationCount"] == 1


def test_csv_and_json_rows(tmp_path):
    scene = path_scene()
    write_animation(scene, tmp_path / "p.csv")
    write_animation(scene, tmp_path / "p.json")
    with open(tmp_path / "p.csv", newline="") as stream:
        rows = list(csv.reader(stream))
    assert rows[0] == ["time", "x", "y", "z", "qx", "qy", "qz", "qw"]
    table = np.array(rows[1:], dtype=np.float64)
    times = np.linspace(0, 3.5, 71)
    np.testing.assert_allclose(table[:, 0], times, atol=1e-12)
    np.testing.assert_allclose(table[:, 1:4], scene_motion(scene).position(times), atol=1e-12)
    np.testing.assert_allclose(table[:, 4:], poses(scene, times).quaternions, atol=1e-12)
    document = json.loads((tmp_path / "p.json").read_text())
    assert document["rate"] == 20.0
    np.testing.assert_allclose([row["position"] for row in document["rows"]], table[:, 1:4],
                               atol=0)
    np.testing.assert_allclose([row["quaternion"] for row in document["rows"]], table[:, 4:],
                               atol=0)


def test_unknown_suffix_and_unwritable_folder(tmp_path):
    with pytest.raises(ValueError, match=r"expected a \.glb, \.csv or \.json"):
        write_animation(path_scene(), tmp_path / "p.obj")
    with pytest.raises(OSError):
        write_animation(path_scene(), tmp_path / "missing" / "p.glb")
    assert not any((tmp_path).iterdir())       # nothing half-written left behind


def surface_scene():
    from viewer import scene as scene_module

    if not hasattr(scene_module, "SurfaceSpec"):
        pytest.skip("this checkout's scenes have no surfaces yet")
    # A Bezier net of evenly spaced points of the plane z = 0.2 x + 0.1 y is that plane.
    x, y = np.meshgrid(np.linspace(-0.3, 0.3, 4), np.linspace(-0.2, 0.2, 4), indexing="ij")
    net = np.stack([x, y, 0.2 * x + 0.1 * y + 0.05], axis=-1)
    scene = path_scene()
    scene.curves = scene.curves[:1]
    scene.surfaces = [scene_module.SurfaceSpec(kind="bezier", net=net)]
    scene.animation.object = {"surface": 0}
    return scene


def test_a_moving_surface_is_a_mesh_around_its_origin(tmp_path):
    scene = surface_scene()
    write_animation(scene, tmp_path / "s.glb")
    gltf, blob = load(tmp_path / "s.glb")
    primitive = gltf.meshes[gltf.nodes[0].mesh].primitives[0]
    assert primitive.mode == 4          # TRIANGLES
    points = read_accessor(gltf, blob, primitive.attributes.POSITION)
    normals = read_accessor(gltf, blob, primitive.attributes.NORMAL)
    # About the origin, the centre of the net's box (0, 0, 0.05): the plane z = 0.2x + 0.1y.
    np.testing.assert_allclose(points[:, 2], 0.2 * points[:, 0] + 0.1 * points[:, 1],
                               atol=1e-6)
    np.testing.assert_allclose((points.min(axis=0) + points.max(axis=0))[:2] / 2, 0, atol=1e-6)
    assert np.ptp(points[:, 0]) == pytest.approx(0.6, abs=1e-6)
    plane = np.array([-0.2, -0.1, 1.0]) / np.linalg.norm([-0.2, -0.1, 1.0])
    np.testing.assert_allclose(np.abs(normals @ plane), 1.0, atol=1e-6)
    assert len(read_accessor(gltf, blob, primitive.indices)) % 3 == 0
    if VALIDATOR.exists():
        completed = subprocess.run(["node", str(ROOT / "scripts" / "validate_gltf.js"),
                                    str(tmp_path / "s.glb")], capture_output=True, text=True,
                                   check=True)
        issues = json.loads(completed.stdout)["issues"]
        assert issues["numErrors"] == 0 and issues["numWarnings"] == 0, issues["messages"]


def test_a_moving_surface_is_placed_rigidly(tmp_path):
    from viewer.export.animate import object_origin, scene_at

    scene = surface_scene()
    posed = poses(scene, [0.0, 1.7])
    origin = object_origin(scene)
    patches, _ = scene.surfaces[0].bezier_patches(scene)
    for index in range(2):
        moved, _ = scene_at(scene, index, posed).surfaces[0].bezier_patches(scene)
        np.testing.assert_allclose(moved, (patches - origin) @ posed.rotations[index].T
                                   + posed.positions[index], atol=1e-12)
