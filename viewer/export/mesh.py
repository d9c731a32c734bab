"""``splineview export SCENE -o out.glb | .obj | .stl | .ply``: surfaces as triangle meshes.

The tessellation is :func:`splines.surface_mesh` (within a chordal ``tolerance``, analytic
normals, crack-free); this module picks the tolerance, makes one mesh per surface of a
scene and writes them with trimesh (see ``docs/surfaces.md`` for why trimesh).

Example
-------
>>> import tempfile, pathlib
>>> from viewer.scene import Scene, SurfaceSpec
>>> x, y = np.mgrid[0:4, 0:4].astype(float)
>>> scene = Scene(surfaces=[SurfaceSpec("b-spline", np.dstack([x, y, x * y / 4]))])
>>> with tempfile.TemporaryDirectory() as folder:
...     written = write_mesh(scene, pathlib.Path(folder) / "s.obj", tolerance=0.01)
>>> written["surfaces"], written["error"] <= 0.01
(1, True)
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from splines.tessellate import Mesh, surface_mesh

__all__ = ["MESH_FORMATS", "Mesh", "default_tolerance", "scene_meshes", "surface_mesh",
           "write_mesh"]

#: Output suffixes and what trimesh calls them.
MESH_FORMATS = {".glb": "glb", ".obj": "obj", ".stl": "stl", ".ply": "ply"}
#: The default chordal tolerance, as a fraction of the scene's surfaces' size.
DEFAULT_RELATIVE_TOLERANCE = 1e-3


def default_tolerance(scene: Any) -> float:
    """:data:`DEFAULT_RELATIVE_TOLERANCE` of the size of the scene's surfaces' Bezier nets."""
    points = [spec.bezier_patches(scene)[0].reshape(-1, 3)
              for spec in getattr(scene, "surfaces", [])]
    size = float(np.ptp(np.concatenate(points), axis=0).max()) if points else 1.0
    return DEFAULT_RELATIVE_TOLERANCE * (size or 1.0)


def scene_meshes(scene: Any, tolerance: float | None = None) -> list[tuple[str, str, Mesh]]:
    """``(name, colour, Mesh)`` for every surface of ``scene``, within ``tolerance``
    (default :func:`default_tolerance`)."""
    specs = list(getattr(scene, "surfaces", []))
    if tolerance is None:
        tolerance = default_tolerance(scene)
    built = [spec.to_surfaces(scene) for spec in specs]
    result = []
    for index, (spec, group) in enumerate(zip(specs, built, strict=True)):
        mesh = surface_mesh(group[0] if spec.patches is None else group, tolerance)
        result.append((spec.name or f"surface {index}", spec.color, mesh))
    return result


def write_mesh(scene: Any, path: str | os.PathLike[str], tolerance: float | None = None) -> dict:
    """Write the scene's surfaces as one mesh file (``.glb``, ``.obj``, ``.stl``, ``.ply``).

    ``.glb``: one node per surface (its name), with normals and a material of its colour;
    the others: all surfaces in one mesh (``.stl`` has face normals only). The file is
    written whole to a temporary name and renamed, never half-written.

    Returns
    -------
    dict
        ``{"surfaces", "vertices", "faces", "tolerance", "error"}``.
    """
    import trimesh

    from viewer.scene.model import _atomic_write, parse_color

    name = os.fspath(path)
    suffix = os.path.splitext(name)[1].lower()
    if suffix not in MESH_FORMATS:
        raise ValueError(f"{name}: unknown mesh type '{suffix}'; expected "
                         f"{', '.join(MESH_FORMATS)}")
    if tolerance is None:
        tolerance = default_tolerance(scene)
    meshes = scene_meshes(scene, tolerance)
    if not meshes:
        raise ValueError(f"{name}: the scene has no surfaces to export as a mesh")
    tiny = float(np.finfo(np.float32).tiny)
    for _, _, mesh in meshes:
        # NB: the files are float32: values below its smallest normal number become zero
        # (a normal's 1e-40 component is rounding, not geometry).
        for array in (mesh.vertices, mesh.normals):
            array[np.abs(array) < tiny] = 0.0
    objects = []
    for label, color, mesh in meshes:
        rgba = [round(255 * c) for c in parse_color(color)]
        item = trimesh.Trimesh(mesh.vertices, mesh.faces, vertex_normals=mesh.normals,
                               process=False)
        item.visual = trimesh.visual.TextureVisuals(
            material=trimesh.visual.material.PBRMaterial(
                name=label, baseColorFactor=rgba, metallicFactor=0.0, roughnessFactor=0.6,
                doubleSided=True))
        objects.append((label, item))
    if suffix == ".glb":
        bundle = trimesh.Scene()
        for label, item in objects:
            bundle.add_geometry(item, node_name=label, geom_name=label)
        data = trimesh.exchange.gltf.export_glb(bundle, include_normals=True)
    else:
        whole = trimesh.util.concatenate([item for _, item in objects])
        whole.vertex_normals = np.concatenate([m.normals for _, _, m in meshes])
        if suffix == ".obj":
            text = trimesh.exchange.obj.export_obj(whole, include_normals=True,
                                                   include_texture=False)
            data = text.encode("utf-8")
        elif suffix == ".ply":
            data = trimesh.exchange.ply.export_ply(whole, encoding="binary",
                                                   vertex_normal=True)
        else:
            data = trimesh.exchange.stl.export_stl(whole)
    _atomic_write(name, data)
    return {
        "surfaces": len(meshes),
        "vertices": sum(len(m.vertices) for _, _, m in meshes),
        "faces": sum(len(m.faces) for _, _, m in meshes),
        "tolerance": tolerance,
        "error": max(m.error for _, _, m in meshes),
    }
