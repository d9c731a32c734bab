"""Triangle meshes of surfaces within a chordal tolerance (numpy only).

Each surface is tessellated on a parameter grid fine enough that the mesh stays within a
chordal ``tolerance`` of the surface (scene units), with the analytic unit normals of
:meth:`splines.Surface.normal` at the vertices. ``viewer.export.mesh`` writes the result as
``.glb``/``.obj``/``.stl``/``.ply``; an animation exporter takes it as it is.

The grid: inside one net every patch column i gets ``n_u[i]`` steps and every patch row j
``n_v[j]`` steps, so two patches sharing an edge sample it at the same parameters (no
cracks, no T-junctions); the patches of a patch set (independent 4×4 nets that share edges
by coordinates, as the teapot) all get one ``n``, so every shared edge is sampled alike from
both sides and its vertices are merged. The step count starts from the bound of Filip,
Magedson and Markot (1986) for a triangle of a C² surface, ``(h_u² M_uu + 2 h_u h_v M_uv
+ h_v² M_vv) / 8`` with the second-derivative bounds read off the Bezier control points,
and is then doubled until the error measured at the cell centres and edge midpoints is
within the tolerance (rational patches included, which the bound does not cover exactly).

Example
-------
>>> import splines as sp
>>> torus = sp.revolve(sp.circle((2, 0, 0), 0.5, normal=(0, 1, 0)))
>>> mesh = sp.surface_mesh(torus, tolerance=1e-3)
>>> mesh.vertices.shape[1], mesh.normals.shape == mesh.vertices.shape, mesh.error <= 1e-3
(3, True, True)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .surface import Surface

__all__ = ["CREASE_DEGREES", "MAX_STEPS", "Mesh", "surface_mesh"]

#: Most steps per patch side (a guard against a tolerance far below the model's rounding).
MAX_STEPS = 256


@dataclass
class Mesh:
    """A triangle mesh of surfaces.

    Attributes
    ----------
    vertices : (V, 3) float64
    normals : (V, 3) float64
        Unit normals of the surface at each vertex.
    faces : (F, 3) int64
        Counter-clockwise about the normal (``Su × Sv``).
    error : float
        The largest chordal distance measured (scene units).
    """

    vertices: np.ndarray
    normals: np.ndarray
    faces: np.ndarray
    error: float


def _second_difference_bounds(bezier: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per patch bounds of ``|Suu|``, ``|Suv|``, ``|Svv|`` over the patch (patch units)."""
    duu = bezier[:, :, 2:] - 2 * bezier[:, :, 1:-1] + bezier[:, :, :-2]
    dvv = bezier[:, :, :, 2:] - 2 * bezier[:, :, :, 1:-1] + bezier[:, :, :, :-2]
    duv = (bezier[:, :, 1:, 1:] - bezier[:, :, :-1, 1:]
           - bezier[:, :, 1:, :-1] + bezier[:, :, :-1, :-1])

    def most(d: np.ndarray) -> np.ndarray:
        return np.linalg.norm(d, axis=-1).reshape(d.shape[0], d.shape[1], -1).max(axis=-1)

    return 6.0 * most(duu), 9.0 * most(duv), 6.0 * most(dvv)


def _steps(bezier: np.ndarray, tolerance: float) -> tuple[np.ndarray, np.ndarray]:
    """Steps per patch column (u) and row (v) from the triangle error bound."""
    muu, muv, mvv = _second_difference_bounds(bezier)
    # With n steps both ways, the bound is (muu + 2 muv + mvv) / (8 n²) <= tolerance.
    need = np.sqrt((muu + 2 * muv + mvv) / (8.0 * tolerance))
    n = np.clip(np.ceil(need), 1, MAX_STEPS).astype(int)
    return n.max(axis=1), n.max(axis=0)


def _grid(surface: Surface, nu: np.ndarray, nv: np.ndarray):
    """Vertex parameters of the grid: u values, v values (closed directions: no duplicate)."""
    u = np.concatenate([i + np.arange(n) / n for i, n in enumerate(nu)] + [[len(nu)]])
    v = np.concatenate([j + np.arange(n) / n for j, n in enumerate(nv)] + [[len(nv)]])
    return u, v


def _measure(surface: Surface, u: np.ndarray, v: np.ndarray, points: np.ndarray) -> float:
    """Largest distance between the surface and the triangles of the grid, sampled at the
    cell centres (against the diagonal's midpoint) and the edge midpoints."""
    um, vm = (u[1:] + u[:-1]) / 2, (v[1:] + v[:-1]) / 2
    centre = surface.evaluate(um[:, None], vm[None, :])
    chord = (points[:-1, :-1] + points[1:, 1:]) / 2
    error = np.linalg.norm(centre - chord, axis=-1).max()
    along_u = surface.evaluate(um[:, None], v[None, :])
    error = max(error, np.linalg.norm(along_u - (points[:-1] + points[1:]) / 2, axis=-1).max())
    along_v = surface.evaluate(u[:, None], vm[None, :])
    error = max(error, np.linalg.norm(along_v - (points[:, :-1] + points[:, 1:]) / 2,
                                      axis=-1).max())
    return float(error)


def _grid_mesh(surface: Surface, nu: np.ndarray, nv: np.ndarray, tolerance: float):
    """Points, normals, faces and error of one surface's grid, refined to the tolerance."""
    while True:
        u, v = _grid(surface, nu, nv)
        points = surface.evaluate(u[:, None], v[None, :])
        error = _measure(surface, u, v, points)
        if error <= tolerance or (nu.max() >= MAX_STEPS and nv.max() >= MAX_STEPS):
            break
        nu, nv = np.minimum(2 * nu, MAX_STEPS), np.minimum(2 * nv, MAX_STEPS)
    normals = surface.normal(u[:, None], v[None, :])
    rows, cols = len(u), len(v)
    index = np.arange(rows * cols).reshape(rows, cols)
    if surface.closed[0]:  # the last row is the first: reuse its vertices
        index[-1] = index[0]
    if surface.closed[1]:
        index[:, -1] = index[:, 0]
    a, b = index[:-1, :-1].ravel(), index[1:, :-1].ravel()
    c, d = index[1:, 1:].ravel(), index[:-1, 1:].ravel()
    faces = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    return points.reshape(-1, 3), normals.reshape(-1, 3), faces, error, (nu, nv)


def _drop_degenerate(vertices: np.ndarray, faces: np.ndarray, scale: float) -> np.ndarray:
    """Faces of non-zero area (a collapsed edge leaves triangles with two equal corners)."""
    p = vertices[faces]
    area = np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
    return faces[area > 1e-14 * scale * scale]


def surface_mesh(surfaces: Surface | list[Surface], tolerance: float) -> Mesh:
    """A triangle mesh within ``tolerance`` (scene units) of one surface or a patch set.

    Parameters
    ----------
    surfaces : Surface or list of Surface
        One surface (its own grid), or the surfaces of a patch set (one step count for all,
        so shared edges match; their coincident vertices are merged).
    tolerance : float > 0
        Chordal tolerance in scene units.

    Returns
    -------
    Mesh
    """
    tolerance = float(tolerance)
    if not (np.isfinite(tolerance) and tolerance > 0):
        raise ValueError(f"tolerance: must be a finite number > 0, got {tolerance!r}")
    single = isinstance(surfaces, Surface)
    group = [surfaces] if single else list(surfaces)
    if not group:
        return Mesh(np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64), 0.0)
    if single:
        nu, nv = _steps(group[0].to_bezier(), tolerance)
        steps = [(nu, nv)]
    else:
        worst = max(int(max(_steps(s.to_bezier(), tolerance)[0].max(),
                            _steps(s.to_bezier(), tolerance)[1].max())) for s in group)
        steps = [(np.full(s.patches[0], worst), np.full(s.patches[1], worst)) for s in group]
    while True:
        parts = [_grid_mesh(s, nu, nv, tolerance) for s, (nu, nv) in zip(group, steps,
                                                                         strict=True)]
        refined = [part[4] for part in parts]
        if single or len({int(max(n.max(), m.max())) for n, m in refined}) == 1:
            break
        # NB: a patch set keeps one step count: when one patch needed more, all get it.
        worst = max(int(max(n.max(), m.max())) for n, m in refined)
        steps = [(np.full(s.patches[0], worst), np.full(s.patches[1], worst)) for s in group]
    vertices, normals, faces, offset = [], [], [], 0
    for points, point_normals, point_faces, _, _ in parts:
        vertices.append(points)
        normals.append(point_normals)
        faces.append(point_faces + offset)
        offset += len(points)
    vertices_all = np.concatenate(vertices)
    normals_all = np.concatenate(normals)
    faces_all = np.concatenate(faces)
    scale = float(np.ptp(vertices_all, axis=0).max()) or 1.0
    if not single:
        vertices_all, normals_all, faces_all = _merge(vertices_all, normals_all, faces_all,
                                                      1e-9 * scale)
    faces_all = _drop_degenerate(vertices_all, faces_all, scale)
    used = np.unique(faces_all)
    remap = np.full(len(vertices_all), -1, dtype=np.int64)
    remap[used] = np.arange(len(used))
    return Mesh(vertices_all[used], normals_all[used], remap[faces_all],
                max(part[3] for part in parts))


#: Coincident vertices whose normals differ by more than this stay apart (a crease).
CREASE_DEGREES = 20.0


def _merge(vertices: np.ndarray, normals: np.ndarray, faces: np.ndarray, distance: float):
    """Vertices within ``distance`` merged (a patch set's shared edges), their normals
    averaged; where the sides' normals differ by more than :data:`CREASE_DEGREES` (a
    crease) the vertices stay apart, each with its own normal."""
    key = np.round(vertices / distance).astype(np.int64)
    _, first, group = np.unique(key, axis=0, return_index=True, return_inverse=True)
    group = group.reshape(-1)
    mean = np.zeros((len(first), 3))
    np.add.at(mean, group, normals)
    length = np.linalg.norm(mean, axis=1, keepdims=True)
    mean = np.divide(mean, length, out=np.zeros_like(mean), where=length > 0)
    agree = np.einsum("ij,ij->i", normals, mean[group]) >= np.cos(np.radians(CREASE_DEGREES))
    crease = np.zeros(len(first), dtype=bool)
    np.logical_or.at(crease, group, ~agree)
    # Vertices of a crease group keep an index of their own, after the merged ones.
    apart = crease[group]
    index = group.copy()
    index[apart] = len(first) + np.arange(int(apart.sum()))
    merged_vertices = np.concatenate([vertices[first], vertices[apart]])
    merged_normals = np.concatenate([mean, normals[apart]])
    return merged_vertices, merged_normals, index[faces]
