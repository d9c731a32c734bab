"""Mesh exports of surfaces (viewer.export.mesh, ``splineview export -o *.glb|obj|stl|ply``),
``splineview import model.bpt`` and ``splineview check`` on surfaces.

Oracles: closed forms (torus, paraboloid) for the chordal tolerance and the normals, a
count of open boundary loops made here with scipy, the Khronos glTF validator (npm
``gltf-validator``, installed by scripts/test.sh) for the .glb, trimesh reading the files
back."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

import splines as sp
from tests.conftest import require
from viewer.app.cli import main
from viewer.export.mesh import surface_mesh
from viewer.scene import Scene, SurfaceSpec

ROOT = Path(__file__).resolve().parent.parent
DATA = Path(__file__).parent / "data"
VALIDATOR = Path(os.environ.get("SPLINEVIEW_GLTF_VALIDATOR")
                 or ROOT / ".tools" / "gltf-validator") / "node_modules" / "gltf-validator"
VALIDATE_JS = """
const fs = require("fs");
const validator = require(process.argv[1]);
validator.validateBytes(new Uint8Array(fs.readFileSync(process.argv[2])))
  .then((report) => console.log(JSON.stringify(report.issues)))
  .catch((error) => { console.error(String(error)); process.exit(1); });
"""


def _triangle_samples(mesh, count: int = 7) -> np.ndarray:
    """Points inside every triangle (barycentric grid), for the chordal distance."""
    p = mesh.vertices[mesh.faces]
    a, b = np.meshgrid(np.linspace(0, 1, count), np.linspace(0, 1, count), indexing="ij")
    keep = a + b <= 1
    a, b = a[keep], b[keep]
    return (p[:, None, 0] * (1 - a - b)[None, :, None] + p[:, None, 1] * a[None, :, None]
            + p[:, None, 2] * b[None, :, None]).reshape(-1, 3)


@pytest.mark.parametrize("tolerance", [1e-2, 1e-3])
def test_torus_mesh_is_within_the_tolerance_with_the_closed_form_normals(tolerance):
    R, r = 2.0, 0.5
    mesh = surface_mesh(sp.revolve(sp.circle((R, 0, 0), r, normal=(0, 1, 0))), tolerance)
    rho = np.hypot(mesh.vertices[:, 0], mesh.vertices[:, 1])
    np.testing.assert_allclose(np.hypot(rho - R, mesh.vertices[:, 2]), r, atol=1e-13)
    inside = _triangle_samples(mesh)
    distance = np.abs(np.hypot(np.hypot(inside[:, 0], inside[:, 1]) - R, inside[:, 2]) - r)
    assert distance.max() <= tolerance
    assert distance.max() > tolerance / 20  # not wastefully fine either
    # closed-form normal: from the tube's centre circle to the point
    centre = np.column_stack([R * mesh.vertices[:, :2] / rho[:, None], np.zeros(len(rho))])
    expected = (mesh.vertices - centre) / r
    np.testing.assert_allclose(np.abs(np.einsum("ij,ij->i", mesh.normals, expected)), 1.0,
                               atol=1e-12)
    # a closed surface: every edge is shared by exactly two triangles, faces turn one way
    edges = np.sort(mesh.faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    assert set(counts) == {2}
    p = mesh.vertices[mesh.faces]
    face_normal = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    vertex_normal = mesh.normals[mesh.faces].sum(axis=1)
    signs = np.sign(np.einsum("ij,ij->i", face_normal, vertex_normal))
    assert abs(signs.sum()) == len(signs)


def test_paraboloid_mesh_vertical_distance_bounds_the_chordal_error():
    c = np.array([1.0, -1.0 / 3.0, -1.0 / 3.0, 1.0])
    x = -1.0 + 2.0 * np.arange(4) / 3.0
    xx, yy = np.meshgrid(x, x, indexing="ij")
    mesh = surface_mesh(sp.Surface("bezier", np.dstack([xx, yy, c[:, None] + c[None, :]])), 1e-3)
    np.testing.assert_allclose(mesh.vertices[:, 2], (mesh.vertices[:, :2] ** 2).sum(1), atol=1e-14)
    inside = _triangle_samples(mesh)
    assert (inside[:, 2] - (inside[:, :2] ** 2).sum(1)).max() <= 1e-3  # chords lie above


def _boundary_loops(faces: np.ndarray, vertices: np.ndarray | None = None) -> int:
    """Open boundary loops of a mesh; with ``vertices``, welded by position first (vertices
    kept apart for their normals, at a crease or a cone tip, are not holes)."""
    if vertices is not None:
        scale = np.ptp(vertices, axis=0).max()
        _, weld = np.unique(np.round(vertices / (1e-9 * scale)), axis=0, return_inverse=True)
        faces = weld.reshape(-1)[faces]
        faces = faces[(faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2])
                      & (faces[:, 2] != faces[:, 0])]
    edges = np.sort(faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
    unique, counts = np.unique(edges, axis=0, return_counts=True)
    open_edges = unique[counts == 1]
    if not len(open_edges):
        return 0
    nodes, index = np.unique(open_edges, return_inverse=True)
    index = index.reshape(-1, 2)
    graph = coo_matrix((np.ones(len(index)), (index[:, 0], index[:, 1])),
                       shape=(len(nodes), len(nodes)))
    return connected_components(graph, directed=False)[0]


def test_teapot_patch_set_mesh_is_crack_free_but_for_its_open_ends(shared_data):
    mesh = surface_mesh(sp.read_bpt(shared_data / "teapot.bpt"), 0.02)
    assert np.all(np.isfinite(mesh.normals))
    np.testing.assert_allclose(np.linalg.norm(mesh.normals, axis=1), 1.0, atol=1e-12)
    # the spout's tip and base and the handle's two ends; any crack would add loops.
    # NB: the lid's rim and the body's are separate loops too in Newell's data.
    assert _boundary_loops(mesh.faces, mesh.vertices) == 6


def _run(argv: list[str], capsys) -> tuple[int, str, str]:
    code = main(argv)
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_import_bpt_then_export_every_mesh_format(shared_data, tmp_path, capsys):
    scene_file = tmp_path / "teapot.json"
    code, out, err = _run(["import", str(shared_data / "teapot.bpt"), "-o", str(scene_file)],
                          capsys)
    assert code == 0, err
    assert "1 surface of 32 Bezier patches" in out
    scene = Scene.load(scene_file)
    assert scene.camera.mode == "3d" and scene.camera.up == (0.0, 0.0, 1.0)
    patches, weights = scene.surfaces[0].bezier_patches(scene)
    assert weights is None and patches.shape == (32, 4, 4, 3)
    raw = [line.split() for line in (shared_data / "teapot.bpt").read_text().splitlines()]
    points = np.array([row for row in raw if len(row) == 3], dtype=float)
    np.testing.assert_array_equal(patches.reshape(-1, 3), points)
    import trimesh

    for suffix in (".glb", ".obj", ".stl", ".ply"):
        target = tmp_path / f"teapot{suffix}"
        code, out, err = _run(["export", str(scene_file), "-o", str(target), "--tolerance",
                               "0.02"], capsys)
        assert code == 0, err
        assert target.stat().st_size > 1000
        loaded = trimesh.load(target, force="mesh", process=False)
        assert len(loaded.faces) > 1000
        box = np.array([loaded.vertices.min(0), loaded.vertices.max(0)])
        np.testing.assert_allclose(box, [[-3.0, -2.0, 0.0], [3.434, 2.0, 3.15]], atol=0.02)
        if suffix in (".obj", ".ply", ".glb"):
            normals = np.asarray(loaded.vertex_normals)
            np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0, atol=1e-5)


def test_glb_is_accepted_by_the_khronos_validator(tmp_path, capsys):
    node = shutil.which("node")
    require(node is not None and VALIDATOR.is_dir(),
            f"no Khronos glTF validator at {VALIDATOR} (npm gltf-validator) or no node")
    target = tmp_path / "surfaces.glb"
    code, _, err = _run(["export", str(DATA / "surfaces.json"), "-o", str(target)], capsys)
    assert code == 0, err
    result = subprocess.run([node, "-e", VALIDATE_JS, str(VALIDATOR), str(target)],
                            capture_output=True, text=True, timeout=120, check=False)
    assert result.returncode == 0, result.stderr
    issues = json.loads(result.stdout)
    assert issues["numErrors"] == 0, issues["messages"]
    assert issues["numWarnings"] == 0, issues["messages"]


def test_export_refusals_and_the_svg_note(tmp_path, capsys):
    scene_file = tmp_path / "curves.json"
    Scene.demo().save(scene_file)
    code, _, err = _run(["export", str(scene_file), "-o", str(tmp_path / "x.glb")], capsys)
    assert code == 2 and "the scene has no surfaces to export as a mesh" in err
    code, _, err = _run(["export", str(scene_file), "-o", str(tmp_path / "x.svg"),
                         "--tolerance", "0.1"], capsys)
    assert code == 2 and "--tolerance: used by the mesh exports" in err
    code, _, err = _run(["export", str(scene_file), "-o", str(tmp_path / "x.dxf")], capsys)
    assert code == 2 and "name the output file .svg (or .glb, .obj, .stl, .ply" in err
    code, out, _ = _run(["export", str(DATA / "surfaces.json"), "-o", str(tmp_path / "s.svg")],
                        capsys)
    assert code == 0 and "the SVG export draws only the curves" in out


def test_check_reports_seams_and_fails_below_min_continuity(tmp_path, capsys):
    x, y = np.meshgrid(np.arange(7.0) / 3, np.arange(4.0) / 3, indexing="ij")
    kinked = np.dstack([x, y, np.where(x > 1, 2 * (x - 1), 0.0)])
    scene = Scene(surfaces=[SurfaceSpec("bezier", kinked, name="kink", min_continuity="G1")])
    scene_file = tmp_path / "kink.json"
    scene.save(scene_file)
    code, out, _ = _run(["check", str(scene_file)], capsys)
    assert code == 1
    assert "kink" in out and "BELOW" in out
    assert "surfaces[0] (kink): G1 required, below at u = 1 (0,0)|(1,0)" in out
    assert f"angle {np.degrees(np.arctan(2)):.3g}°" in out
    scene.surfaces[0].min_continuity = "G0"
    scene.save(scene_file)
    code, out, _ = _run(["check", str(scene_file)], capsys)
    assert code == 0 and "ok: 1 surface(s) with a minimum continuity, all met" in out


def test_check_finds_the_seams_of_a_patch_set(shared_data, tmp_path, capsys):
    scene_file = tmp_path / "teapot.json"
    assert _run(["import", str(shared_data / "teapot.bpt"), "-o", str(scene_file)], capsys)[0] == 0
    scene = Scene.load(scene_file)
    scene.surfaces[0].min_continuity = "G2"  # Newell's teapot is only G1 across its seams
    scene.save(scene_file)
    code, out, _ = _run(["check", str(scene_file)], capsys)
    assert code == 1 and "surfaces[0] (teapot): G2 required, below at patches" in out
    row = next(line for line in out.splitlines() if line.startswith("0 "))
    assert row.split()[2] == "52"  # seams found by shared coordinates
