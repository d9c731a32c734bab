"""Surfaces drawn by the tessellation stages: bicubic Bezier patches, crack-free, shaded.

Every surface arrives as Bezier patches (:class:`viewer.layers.SurfacePrimitive`: (N, 4, 4,
3) float64, weights (N, 4, 4) when rational). :meth:`SurfaceRenderer.upload` turns them
into one indexed net: the distinct control points (position and weight, equal as the GPU
sees them: :func:`indexed_net`) are stored once, as float32 relative to a float64 origin
(the centre of their box), with 16 indices per patch; :meth:`SurfaceRenderer.update`
rewrites an edited net's vertices in place. The programs are ``surface.vert`` →
``surface.tesc`` (levels from each edge's own points, walked in a canonical direction:
lower net index first; Wang's bound at ¼ px; culling of whole patches) →
``surface.tese`` (positions weights first, ``precise``; normals ``Su × Sv`` with a
fallback at collapsed edges; K and H) →
``surface.frag`` (the shading modes of :data:`viewer.layers.SHADING_MODES`) — or, for
read-back, ``surface_readback.geom`` / ``.frag``, which write each tessellated vertex into
float32 targets.

Shared edges are bit-identical: both patches index the same stored points, choose the
same level and evaluate each edge sample from its four points in the same order
(``tests/gpu/test_surfaces_readback.py`` reads them back equal).

Example
-------
>>> surfaces = SurfaceRenderer(ctx)                                # doctest: +SKIP
>>> mesh = surfaces.upload(patches)                                # doctest: +SKIP
>>> surfaces.draw(mesh, SurfaceStyle(), mvp, (800, 600))           # doctest: +SKIP
>>> surfaces.read_back(mesh, mvp, (800, 600))["position"].shape    # doctest: +SKIP
(32, 4485, 3)
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import moderngl
import numpy as np

from viewer.camera import fold_origin, gl_matrix
from viewer.gl.defines import spline_defines
from viewer.gl.glsl import build_program, set_uniforms
from viewer.layers import CURVATURE_COLORS, SHADING_MODES, SurfacePrimitive, SurfaceStyle

__all__ = ["SurfaceMesh", "SurfaceRenderer", "surface_defines", "EDGE_SLOTS", "SLOTS_PER_PATCH"]

#: Mesa's (and the GL minimum's) largest tessellation level is 64: samples per edge.
EDGE_SLOTS = 65
#: Read-back texels per patch: 4 edges, then the inner grid (surface_readback.geom).
SLOTS_PER_PATCH = 4 * EDGE_SLOTS + EDGE_SLOTS * EDGE_SLOTS
# NB: llvmpipe restarts gl_PrimitiveID within one draw every 1024 patch vertices (256
# curve patches, 64 surface patches): read-back draws 64 patches at a time.
_READBACK_PATCHES = 64
_READBACK_WIDTH = 4096


def surface_defines() -> dict[str, str]:
    """``spline_defines()`` and the shading mode ids ``SHADING_LIT`` ... (SHADING_MODES)."""
    defines = spline_defines()
    for number, mode in enumerate(SHADING_MODES):
        defines[f"SHADING_{mode.upper()}"] = str(number)
    return defines


def _validated(patches: Any, weights: Any) -> tuple[np.ndarray, np.ndarray]:
    """(N, 4, 4, 3) points and (N, 4, 4) weights, finite, weights > 0; ValueError naming
    the first bad entry."""
    points = np.asarray(patches, dtype=np.float64)
    if points.ndim != 4 or points.shape[1:] != (4, 4, 3):
        raise ValueError(f"patches: expected shape (N, 4, 4, 3), got {points.shape}")
    if weights is None:
        w = np.ones(points.shape[:3])
    else:
        w = np.asarray(weights, dtype=np.float64)
        if w.shape != points.shape[:3]:
            raise ValueError(f"weights: expected shape {points.shape[:3]}, got {w.shape}")
    bad = ~np.isfinite(points).all(axis=-1)
    if bad.any():
        n, i, j = np.argwhere(bad)[0]
        raise ValueError(f"patches[{n}][{i}][{j}]: expected finite numbers, "
                         f"got {points[n, i, j].tolist()}")
    bad = ~(np.isfinite(w) & (w > 0))
    if bad.any():
        n, i, j = np.argwhere(bad)[0]
        raise ValueError(f"weights[{n}][{i}][{j}]: expected a finite number > 0, "
                         f"got {w[n, i, j]!r}")
    return points, w


@dataclass
class SurfaceMesh:
    """One uploaded indexed Bezier net (:meth:`SurfaceRenderer.upload`).

    Attributes
    ----------
    origin : (3,) float64
        What the stored positions are relative to.
    patches : int
    points : int
        Distinct control points stored.
    key : bytes
        A digest of the patches and weights it was made from.
    """

    origin: np.ndarray
    patches: int
    points: int
    key: bytes
    vertices: Any
    indices: Any
    vaos: dict[int, Any]
    #: The buffers' contents: vertices (V, 4) float32, indices (16 N,) uint32; and the
    #: largest side of the points' box.
    vertex_data: np.ndarray | None = None
    index_data: np.ndarray | None = None
    extent: float = 0.0
    quantum: float = 0.0
    #: Patches using each stored point (SurfaceRenderer._uses), made when first needed.
    uses: np.ndarray | None = None

    def release(self) -> None:
        for vao in self.vaos.values():
            vao.release()
        self.vaos.clear()
        self.vertices.release()
        self.indices.release()


def _quantum(points: np.ndarray) -> float:
    """The grid points are snapped to before merging: 2⁻³⁰ of the extent."""
    return 2.0**-30 * max(_extent(points), 1e-300)


def _snapped_rows(points: np.ndarray, weights: np.ndarray, origin: np.ndarray,
                  quantum: float) -> np.ndarray:
    """(16 N, 4) float32: positions relative to ``origin`` snapped to ``quantum``, weights."""
    rows = np.empty((points.size // 3, 4), dtype=np.float32)
    rows[:, :3] = np.round((points.reshape(-1, 3) - origin) / quantum) * quantum
    rows[:, 3] = weights.reshape(-1)
    rows += np.float32(0.0)       # -0.0 and 0.0 are one point
    return rows


def _extent(points: np.ndarray) -> float:
    flat = points.reshape(-1, 3)
    return float((flat.max(axis=0) - flat.min(axis=0)).max())


def _digest(points: np.ndarray, weights: np.ndarray) -> bytes:
    h = hashlib.blake2b(digest_size=16)
    h.update(np.ascontiguousarray(points).tobytes())
    h.update(np.ascontiguousarray(weights).tobytes())
    return h.digest()


def indexed_net(points: np.ndarray, weights: np.ndarray, origin: np.ndarray | None = None
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The distinct control points of ``points`` (N, 4, 4, 3) with ``weights`` (N, 4, 4)
    as the GPU sees them: ``(origin (3,), vertices (V, 4) float32 = (position - origin,
    weight), indices (16 N,) uint32)``, index ``16 n + 4 i + j`` for point [i][j] of
    patch n. ``origin`` defaults to the centre of the points' box.

    NB: a conversion to Bezier form computes the two copies of a shared edge's points from
    different windows of the net, and they may differ by an ulp in float64 (near the
    origin, by 1e-16 where float32 still tells them apart). Equal float32 inputs are what
    makes two patches tessellate and evaluate their edge identically, so positions are
    first snapped to a grid 2⁻³⁰ of the extent apart (far below float32's 2⁻²⁴ of it) and
    points with equal float32 values are one.

    Examples
    --------
    >>> p = np.zeros((2, 4, 4, 3)); p[..., 0] = np.arange(4)[:, None]
    >>> p[1, ..., 0] += 3                      # patch 1 starts where patch 0 ends
    >>> indexed_net(p, np.ones((2, 4, 4)))[1].shape
    (7, 4)
    """
    flat = points.reshape(-1, 3)
    low, high = flat.min(axis=0), flat.max(axis=0)
    if origin is None:
        origin = 0.5 * (low + high)
    rows = _snapped_rows(points, weights, origin, _quantum(points))
    keys = np.ascontiguousarray(rows).view(np.dtype((np.void, 16))).ravel()
    _, first, inverse = np.unique(keys, return_index=True, return_inverse=True)
    # NB: numbered in order of first appearance, not of value: a moved point keeps its
    # number, so an edit that merges or splits no points leaves the indices as they were
    # (SurfaceRenderer.update rewrites the vertices only).
    order = np.argsort(first, kind="stable")
    number = np.empty(len(first), dtype=np.uint32)
    number[order] = np.arange(len(first), dtype=np.uint32)
    return origin, rows[first[order]], number[inverse.reshape(-1)]


def view_directions(mvp: np.ndarray, origin: np.ndarray) -> dict[str, tuple[float, ...]]:
    """The eye (w = 1, relative to ``origin``) or the direction toward it (w = 0) and the
    picture's right and up directions in the scene, from the inverse of ``mvp``."""
    inverse = np.linalg.inv(np.asarray(mvp, dtype=np.float64))
    eye = inverse @ np.array([0.0, 0.0, -1.0, 0.0])
    if abs(eye[3]) > 1e-12 * np.abs(eye[:3]).max():
        eye_value = (*(eye[:3] / eye[3] - origin), 1.0)
    else:
        eye_value = (*(eye[:3] / np.linalg.norm(eye[:3])), 0.0)
    right = inverse @ np.array([1.0, 0.0, 0.0, 0.0])
    up = inverse @ np.array([0.0, 1.0, 0.0, 0.0])
    return {"eye": tuple(float(v) for v in eye_value),
            "view_right": tuple(float(v) for v in right[:3] / np.linalg.norm(right[:3])),
            "view_up": tuple(float(v) for v in up[:3] / np.linalg.norm(up[:3]))}


class SurfaceRenderer:
    """Uploads, draws and reads back Bezier patch surfaces.

    Parameters
    ----------
    ctx : moderngl.Context
        OpenGL 4.1+ (tessellation and geometry stages).
    tolerance_px : float
        Wang's bound: the allowed distance of the triangles from the surface, in pixels.

    Examples
    --------
    >>> surfaces = SurfaceRenderer(ctx)                                  # doctest: +SKIP
    >>> surfaces.draw_primitive(primitive, mvp, (800, 600))              # doctest: +SKIP
    """

    def __init__(self, ctx: moderngl.Context, tolerance_px: float = 0.25) -> None:
        if not tolerance_px > 0:
            raise ValueError(f"tolerance_px: expected > 0, got {tolerance_px!r}")
        self.ctx = ctx
        self.tolerance_px = float(tolerance_px)
        self._programs: dict[str, moderngl.Program] = {}
        # digest -> mesh, kept while drawn: a frame uploads only surfaces it has not seen.
        self._meshes: dict[bytes, SurfaceMesh] = {}
        self._drawn: set[bytes] = set()
        # Scene surface index -> its mesh last drawn: an edit updates it in place.
        self._last: dict[int, SurfaceMesh] = {}

    # ------------------------------------------------------------------ programs

    def program(self, name: str) -> moderngl.Program:
        """``"draw"``, ``"curvature"`` (drawing with K and H per fragment) or
        ``"readback"``, compiled on first use."""
        if name not in self._programs:
            stages = {"vertex": "surface.vert", "tess_control": "surface.tesc",
                      "tess_evaluation": "surface.tese"}
            defines = surface_defines()
            if name in ("draw", "curvature"):
                stages["fragment"] = "surface.frag"
                if name == "curvature":
                    defines["SURFACE_FRAGMENT_CURVATURE"] = "1"
            else:
                stages.update(geometry="surface_readback.geom", fragment="surface_readback.frag")
                defines["SURFACE_READBACK"] = "1"
            self._programs[name] = build_program(self.ctx, **stages, defines=defines)
        return self._programs[name]

    def _vao(self, mesh: SurfaceMesh, name: str) -> Any:
        program = self.program(name)
        key = id(program)
        if key not in mesh.vaos:
            mesh.vaos[key] = self.ctx.vertex_array(
                program, [(mesh.vertices, "4f", "in_point")], index_buffer=mesh.indices,
                index_element_size=4)
        return mesh.vaos[key]

    # ------------------------------------------------------------------ data

    def upload(self, patches: Any, weights: Any = None) -> SurfaceMesh:
        """Store ``patches`` (N, 4, 4, 3) (and ``weights`` (N, 4, 4)) as an indexed net.

        Raises
        ------
        ValueError
            A wrong shape, a non-finite point or a weight that is not > 0, named by index.
        """
        points, w = _validated(patches, weights)
        return self._upload(points, w, _digest(points, w))

    def _upload(self, points: np.ndarray, w: np.ndarray, key: bytes) -> SurfaceMesh:
        origin, vertices, indices = indexed_net(points, w)
        return SurfaceMesh(origin, len(points), len(vertices), key,
                           self.ctx.buffer(vertices.tobytes()), self.ctx.buffer(indices.tobytes()),
                           {}, vertices, indices, _extent(points), _quantum(points))

    def update(self, mesh: SurfaceMesh, patches: Any, weights: Any = None) -> bool:
        """Rewrite ``mesh`` in place with new patches of the same layout, keeping its origin
        and index buffer (and its vertex arrays): True when that was possible, False (mesh
        unchanged) when a point's copies differ now, the patches are more or fewer, or they
        have moved far from the origin; then :meth:`upload` them instead.

        A point dragged in a net is such an edit: the copies of each stored point are
        still equal to each other (none split off; two points that come to coincide stay
        two, and their patches still share what they shared), one vertex record written.

        Examples
        --------
        >>> surfaces.update(mesh, moved_patches)                  # doctest: +SKIP
        True
        """
        points, w = _validated(patches, weights)
        if len(points) != mesh.patches or mesh.index_data is None:
            return False
        extent = _extent(points)
        reach = float(np.abs(points.reshape(-1, 3) - mesh.origin).max())
        # NB: relative coordinates must stay small (float32) and the merging grid fine.
        if not (0.5 * mesh.extent <= extent <= 2.0 * mesh.extent and reach <= 2.0 * extent):
            return False
        rows = _snapped_rows(points, w, mesh.origin, mesh.quantum)
        vertices = np.empty_like(mesh.vertex_data)
        vertices[mesh.index_data] = rows
        if not (vertices[mesh.index_data] == rows).all():
            return False
        changed = np.flatnonzero((mesh.vertex_data != vertices).any(axis=1))
        if len(changed):
            low, high = int(changed[0]), int(changed[-1]) + 1
            mesh.vertices.write(vertices[low:high].tobytes(), offset=16 * low)
        mesh.vertex_data = vertices
        mesh.key = _digest(points, w)
        return True

    def update_patches(self, mesh: SurfaceMesh, which: Any, patches: Any,
                       weights: Any = None) -> bool:
        """Rewrite in place the vertex records of patches ``which`` (flat indices) of
        ``mesh`` from their new ``patches`` (len(which), 4, 4, 3) (and ``weights``), the
        rest of the mesh untouched: True when that was possible, False (mesh unchanged)
        when the copies of a point disagree now (a changed point that a patch outside
        ``which`` shares, or two copies inside it that differ) or the points moved far from
        the origin; then :meth:`update` or :meth:`upload` instead.

        A point dragged in a 32 × 32 b-spline net touches 4 × 4 patches: their 256
        records are snapped and compared, about 50 distinct points written.

        Examples
        --------
        >>> surfaces.update_patches(mesh, [5, 6], moved_patches[[5, 6]])   # doctest: +SKIP
        True
        """
        points, w = _validated(patches, weights)
        which = np.asarray(which, dtype=np.intp).reshape(-1)
        if (mesh.index_data is None or len(points) != len(which) or not len(which)
                or which.min() < 0 or which.max() >= mesh.patches):
            return False
        if float(np.abs(points.reshape(-1, 3) - mesh.origin).max()) > 2.0 * mesh.extent:
            return False            # NB: relative coordinates must stay small (float32)
        rows = _snapped_rows(points, w, mesh.origin, mesh.quantum)
        indices = mesh.index_data.reshape(-1, 16)[which].reshape(-1)
        vertex, first, inverse = np.unique(indices, return_index=True, return_inverse=True)
        values = rows[first]
        if not (values[inverse.reshape(-1)] == rows).all():
            return False
        moved = (values != mesh.vertex_data[vertex]).any(axis=1)
        if not moved.any():
            return True
        # A moved point that a patch outside ``which`` uses too would split from its copy.
        owners = np.repeat(np.arange(len(which)), 16)
        inside = np.bincount(np.unique(owners * mesh.points + indices) % mesh.points,
                             minlength=mesh.points)
        if (self._uses(mesh)[vertex[moved]] > inside[vertex[moved]]).any():
            return False
        mesh.vertex_data[vertex[moved]] = values[moved]
        ids = vertex[moved]
        breaks = np.flatnonzero(np.diff(ids) > 1) + 1
        starts, ends = ids[np.r_[0, breaks]], ids[np.r_[breaks - 1, len(ids) - 1]] + 1
        if len(starts) > 16:
            starts, ends = starts[:1], ends[-1:]
        for low, high in zip(starts.tolist(), ends.tolist(), strict=True):
            mesh.vertices.write(mesh.vertex_data[low:high].tobytes(), offset=16 * low)
        return True

    @staticmethod
    def _uses(mesh: SurfaceMesh) -> np.ndarray:
        """How many patches of ``mesh`` use each stored point (made once per layout)."""
        if mesh.uses is None:
            owners = np.repeat(np.arange(mesh.patches), 16)
            pairs = np.unique(owners * mesh.points + mesh.index_data.astype(np.int64))
            mesh.uses = np.bincount(pairs % mesh.points, minlength=mesh.points)
        return mesh.uses

    def mesh_for(self, primitive: SurfacePrimitive) -> SurfaceMesh:
        """The uploaded mesh of ``primitive``'s patches, made once per content (its
        ``key``, else a digest of the patches). A surface edited since the last frame has
        its mesh edited in place: the ``changed`` patches' records only when the
        primitive says which (:meth:`update_patches`), else every vertex record
        (:meth:`update`) where the layout holds."""
        key = primitive.key
        if key is None:
            points, w = _validated(primitive.patches, primitive.weights)
            key = _digest(points, w)
        mesh = self._meshes.get(key)
        if mesh is None:
            old = self._last.get(primitive.index)
            if old is not None and old.key in self._meshes and old.key not in self._drawn:
                del self._meshes[old.key]
                changed = primitive.changed
                if changed is not None and primitive.base == old.key and self.update_patches(
                        old, changed, primitive.patches[changed],
                        None if primitive.weights is None else primitive.weights[changed]):
                    mesh = old
                elif self.update(old, *_validated(primitive.patches, primitive.weights)):
                    mesh = old
                else:
                    self._meshes[old.key] = old
            if mesh is None:
                mesh = self._upload(*_validated(primitive.patches, primitive.weights), key)
            mesh.key = key
            self._meshes[key] = mesh
        self._drawn.add(key)
        self._last[primitive.index] = mesh
        return mesh

    def end_frame(self) -> None:
        """Release the meshes not drawn since the last call."""
        for key in [k for k in self._meshes if k not in self._drawn]:
            self._meshes.pop(key).release()
        self._drawn.clear()
        self._last = {i: m for i, m in self._last.items() if m.key in self._meshes}

    # ------------------------------------------------------------------ drawing

    def _common(self, program: moderngl.Program, mesh: SurfaceMesh, mvp: np.ndarray,
                viewport: Sequence[int]) -> None:
        program["mvp"].write(gl_matrix(fold_origin(mvp, mesh.origin)))
        set_uniforms(program, {"viewport_size": (float(viewport[0]), float(viewport[1])),
                               "tolerance_px": self.tolerance_px})

    def draw(self, mesh: SurfaceMesh, style: SurfaceStyle, mvp: np.ndarray,
             viewport: Sequence[int], *, cull: bool = True) -> None:
        """Draw ``mesh`` into the bound framebuffer (it needs a depth buffer): opaque,
        depth-tested and depth-writing, two-sided, alpha left 0.

        Parameters
        ----------
        style : SurfaceStyle
        mvp : (4, 4) array
            Scene to clip space (float64); the mesh's origin is folded in here.
        viewport : (width, height)
        cull : bool
            Drop patches whose control points all lie outside one clip plane.
        """
        name = "curvature" if style.shading in ("gaussian", "mean") else "draw"
        program = self.program(name)
        self._common(program, mesh, mvp, viewport)
        low, high = style.curvature_range
        set_uniforms(program, {
            "fixed_level": 0, "cull": int(bool(cull)),
            "shading": SHADING_MODES.index(style.shading),
            "color": tuple(float(c) for c in style.color),
            "stripes": float(style.stripes),
            "curvature_range": (float(low), float(high)),
            "isocurves": tuple(float(n) for n in style.isocurves),
            "iso_u_color": tuple(float(c) for c in style.iso_u_color),
            "iso_v_color": tuple(float(c) for c in style.iso_v_color),
            **view_directions(mvp, mesh.origin),
        })
        program["colormap"].write(np.asarray(CURVATURE_COLORS, dtype=np.float32).tobytes())
        ctx = self.ctx
        vao = self._vao(mesh, name)
        ctx.patch_vertices = 16
        ctx.enable(moderngl.DEPTH_TEST)
        ctx.depth_func = "<"
        ctx.disable(moderngl.BLEND | moderngl.CULL_FACE)
        try:
            vao.render(moderngl.PATCHES, vertices=16 * mesh.patches)
        finally:
            ctx.disable(moderngl.DEPTH_TEST)
            ctx.enable(moderngl.BLEND)
            ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA

    def draw_primitive(self, primitive: SurfacePrimitive, mvp: np.ndarray,
                       viewport: Sequence[int]) -> None:
        """Draw a layer's surface (uploaded once while its patches stay the same)."""
        self.draw(self.mesh_for(primitive), primitive.style, mvp, viewport)

    # ------------------------------------------------------------------ read-back

    def read_back(self, mesh: SurfaceMesh, mvp: np.ndarray, viewport: Sequence[int], *,
                  fixed_level: int = 0, cull: bool = False) -> dict[str, np.ndarray]:
        """What the evaluation stage computed at every tessellated vertex.

        Each vertex is rendered as one point into float32 targets poisoned with NaN first,
        at its slot: ``e * 65 + k`` for sample k (in the patch's own direction) of edge e
        (0: u = 0, 1: v = 0, 2: u = 1, 3: v = 1), ``260 + 65 j + i`` for the inner grid's
        (i, j). A corner is written on both its edges.

        Parameters
        ----------
        fixed_level : int
            > 0: every level exactly this (1..64); 0: the adaptive levels.
        cull : bool
            With adaptive levels: cull as drawing does (a culled patch writes nothing).

        Returns
        -------
        dict of arrays, each (patches, SLOTS_PER_PATCH, ...) float64, NaN where unwritten:
            ``"relative"`` (3): positions as float32 computed them, relative to the origin;
            ``"position"`` (3): the same plus ``mesh.origin`` (float64); ``"normal"`` (3);
            ``"K"``, ``"H"``; ``"uv"`` (2): the sample's (u, v).
        """
        level = int(fixed_level)
        if not 0 <= level <= 64:
            raise ValueError(f"fixed_level: expected 0..64, got {fixed_level!r}")
        total = mesh.patches * SLOTS_PER_PATCH
        width = min(total, _READBACK_WIDTH)
        height = math.ceil(total / width)
        if height > self.ctx.info["GL_MAX_TEXTURE_SIZE"]:
            raise ValueError(f"read_back: {mesh.patches} patches exceed the read-back target")
        ctx = self.ctx
        targets = [ctx.texture((width, height), 4, dtype="f4") for _ in range(3)]
        poison = np.full((height, width, 4), np.nan, dtype=np.float32).tobytes()
        for target in targets:
            target.write(poison)
        framebuffer = ctx.framebuffer(color_attachments=targets)
        program = self.program("readback")
        try:
            self._common(program, mesh, mvp, viewport)
            set_uniforms(program, {"fixed_level": level, "cull": int(bool(cull)),
                                   "slots_per_patch": SLOTS_PER_PATCH,
                                   "edge_slots": EDGE_SLOTS, "target_size": (width, height)})
            vao = self._vao(mesh, "readback")
            ctx.patch_vertices = 16
            with ctx.scope(framebuffer=framebuffer, enable_only=0):
                framebuffer.viewport = (0, 0, width, height)
                for first in range(0, mesh.patches, _READBACK_PATCHES):
                    count = min(_READBACK_PATCHES, mesh.patches - first)
                    program["patch_base"].value = first
                    vao.render(moderngl.PATCHES, vertices=16 * count, first=16 * first)
            raw = [np.frombuffer(t.read(), dtype=np.float32).reshape(-1, 4)[:total]
                   .reshape(mesh.patches, SLOTS_PER_PATCH, 4).astype(np.float64)
                   for t in targets]
        finally:
            framebuffer.release()
            for target in targets:
                target.release()
        position, normal, uv = raw
        return {"relative": position[..., :3], "position": position[..., :3] + mesh.origin,
                "normal": normal[..., :3], "K": position[..., 3], "H": normal[..., 3],
                "uv": uv[..., :2]}

    def release(self) -> None:
        """Free the programs and every mesh this renderer keeps (idempotent)."""
        for mesh in self._meshes.values():
            mesh.release()
        self._meshes.clear()
        self._last.clear()
        for program in self._programs.values():
            program.release()
        self._programs.clear()
