"""All curves of a scene in shared GL buffers: keys, patch indices and one record per curve.

A scene of thousands of curves is drawn with one draw per stroke, not one per curve:

- **keys** — one :data:`KEY_DTYPE` record per entry of each curve's ``key_points``,
  curve after curve, *relative to that curve's origin* (the centre of its keys' bounding
  box, kept here in float64), so that float32 never holds a large absolute coordinate.
- **patch indices** — four indices per segment into the shared key buffer.
- **records** — an RGBA32F texture with :data:`~viewer.gl.defines.RECORD_TEXELS` texels
  per curve (``shaders/records.glsl``): the curve's model-view-projection with its origin
  folded in on the CPU in float64, its colour, kind id, cardinal s, α, line width and
  dashes. What used to be per-curve uniforms is per-patch data now.

:meth:`CurveBatch.sync` writes only what differs from the previous frame: an edit that
moves one key writes that key's record (52 bytes). :meth:`CurveBatch.set_view` rewrites
the matrices only when the view changes. Consecutive curves with the same colour and
dashes form one :class:`StrokeRun`, drawn with one draw call per pass.

Example
-------
>>> import splines as sp
>>> from viewer.gl.context import create_offscreen_context
>>> ctx = create_offscreen_context()
>>> batch = CurveBatch(ctx)
>>> curves = [sp.CatmullRomSpline([[0, 0], [1, 2], [3, 2]]), sp.BSpline([[0, 0], [1, 1]])]
>>> written = batch.sync(curves, [CurveStyle((0, 0, 1, 1), 2.0)] * 2)
>>> batch.patches, [(run.first_patch, run.patches) for run in batch.runs]
(3, [(0, 3)])
>>> batch.release(); ctx.release()
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import moderngl
import numpy as np

from splines.registry import GPU_PATHS, REGISTRY, gpu_path
from viewer.camera import fold_origin
from viewer.gl.defines import RECORD_TEXELS
from viewer.layers import Style as CurveStyle
from viewer.scene.model import paused_collection

__all__ = [
    "KEY_DTYPE",
    "KEY_BYTES",
    "KEY_FORMAT",
    "CurveStyle",
    "StrokeRun",
    "CurveBatch",
    "kind_uniforms",
    "pack_keys",
    "curve_origin",
]

#: Kind name → GLSL ``KIND_*`` id of its evaluation path, from the one registry.
KIND_IDS: dict[str, int] = {name: info.gpu_id for name, info in REGISTRY.items()}
# NB: a batched curve is stroked with the layer model's Style (CurveStyle here): RGBA
# 0..1, width and dashes in pixels.
# Evaluation paths whose explicit keys carry their tangents in the buffer.
_TANGENTS_FROM_BUFFER = {GPU_PATHS[p] for p in ("HERMITE", "KOCHANEK_BARTELS", "CATMULL_ROM")}

KEY_DTYPE = np.dtype(
    [
        ("position", np.float32, 3),
        ("tangent_in", np.float32, 3),
        ("tangent_out", np.float32, 3),
        ("params", np.float32, 4),
    ]
)
KEY_BYTES = KEY_DTYPE.itemsize
KEY_FORMAT = ("3f 3f 3f 4f", "in_position", "in_tangent_in", "in_tangent_out", "in_params")
# NB: params.w packs (curve index << 1) | explicit flag; float32 holds integers exactly up
# to 2**24, so a batch holds at most 2**23 curves.
MAX_CURVES = 1 << 23
_RECORD_ROW_TEXELS = 4096


def kind_uniforms(curve: Any) -> tuple[int, float, float]:
    """(kind id, cardinal s, Catmull-Rom α) of a ``splines.Curve`` for the curve shaders.

    Examples
    --------
    >>> import splines as sp
    >>> kind_uniforms(sp.CatmullRomSpline([[0, 0], [1, 1], [2, 0]]))
    (2, 0.5, 0.0)
    """
    if curve.kind not in KIND_IDS:
        raise ValueError(
            f"curve.kind: unknown kind {curve.kind!r}, expected one of {sorted(KIND_IDS)}")
    path = gpu_path(curve)
    s = 0.0
    if path == "CARDINAL":
        s = float(curve.s) if REGISTRY[curve.kind].takes("tension") else 0.5  # else α = 0
    alpha = float(curve.alpha) if path == "CATMULL_ROM" else 0.0
    return GPU_PATHS[path], s, alpha


def curve_origin(points: np.ndarray) -> np.ndarray:
    """The float64 origin a curve's keys are uploaded relative to: the centre of the
    bounding box of its points (the user's keys: phantom keys may lie far out, e.g. at
    D/s for a cardinal spline near tension 1, and must not pull the origin away).

    Examples
    --------
    >>> curve_origin(np.array([[5e6, 4e6], [5e6 + 2, 4e6 + 4]]))
    array([5000001., 4000002.,       0.])
    """
    points = np.asarray(points, dtype=np.float64)
    origin = np.zeros(3)
    if len(points):
        origin[: points.shape[1]] = 0.5 * (points.min(axis=0) + points.max(axis=0))
    return origin


#: Key records at each end of a curve that depend on more than their own key: phantom
#: keys (made from the two end keys, or an end tangent) and the end tangents that
#: Kochanek-Bartels and non-uniform Catmull-Rom take from the buffer (from three keys).
_END_ROWS = 3


def _local_records(curve: Any) -> bool:
    """True when a moved key changes only its own key record and those of the
    :data:`_END_ROWS` keys at each end: every kind whose tangents are not the CPU's (a
    natural spline's solve moves every tangent; a Hermite curve's are the user's)."""
    info = REGISTRY.get(curve.kind)
    return info is not None and info.tangents != "cpu"


def pack_keys(curve: Any, curve_index: int = 0, origin: np.ndarray | None = None,
              rows: np.ndarray | None = None) -> np.ndarray:
    """The key vertex records of a curve: one :data:`KEY_DTYPE` record per ``key_points`` row.

    Positions are written relative to ``origin`` (float64 subtraction first, then the
    float32 cast). Tangents are written only for keys whose tangent the GPU takes from the
    buffer (``explicit_tangents``); for the others it computes them from the neighbouring
    keys, so moving one key changes one record (plus an end key's, near an open end).

    ``rows``: only those rows of ``key_points`` (sorted indices), packed as they would be
    in the whole curve's records.

    Returns
    -------
    (m,) structured array of :data:`KEY_DTYPE`, m = ``len(curve.key_points)`` (or
    ``len(rows)``).

    Examples
    --------
    >>> import splines as sp
    >>> keys = pack_keys(sp.BezierSpline([[0, 0], [0, 1], [1, 1], [1, 0]]))
    >>> keys["position"][1], keys.itemsize
    (array([0., 1., 0.], dtype=float32), 52)
    """
    key_points = np.asarray(curve.key_points, dtype=np.float64)
    if key_points.ndim != 2 or key_points.shape[1] not in (2, 3):
        raise ValueError(
            f"curve.key_points: expected shape (m, 2) or (m, 3), got {key_points.shape}"
        )
    if not np.isfinite(key_points).all():
        row = int(np.flatnonzero(~np.isfinite(key_points).all(axis=1))[0])
        raise ValueError(f"points[{row}]: not finite: {key_points[row].tolist()}")
    if not 0 <= curve_index < MAX_CURVES:
        raise ValueError(f"curve_index: expected 0..{MAX_CURVES - 1}, got {curve_index}")
    m, dim = key_points.shape
    picked = slice(None) if rows is None else np.asarray(rows, dtype=np.int64)
    count = m if rows is None else len(picked)
    keys = np.zeros(count, dtype=KEY_DTYPE)
    relative = key_points[picked] if origin is None else key_points[picked] - origin[:dim]
    keys["position"][:, :dim] = relative
    kind_id, _, _ = kind_uniforms(curve)
    flags = np.full(count, 2 * curve_index, dtype=np.float64)
    if kind_id in _TANGENTS_FROM_BUFFER:
        explicit = np.asarray(curve.explicit_tangents, dtype=bool)
        if explicit.shape != (m,):
            raise ValueError(
                f"curve.explicit_tangents: expected shape ({m},), got {explicit.shape}"
            )
        mine = explicit[picked]
        keys["tangent_in"][mine, :dim] = np.asarray(curve.tangents_in)[picked][mine]
        keys["tangent_out"][mine, :dim] = np.asarray(curve.tangents_out)[picked][mine]
        flags += mine
        if REGISTRY[curve.kind].per_key:
            keys["params"][:, 0] = np.broadcast_to(curve.tension, (m,))[picked]
            keys["params"][:, 1] = np.broadcast_to(curve.bias, (m,))[picked]
            keys["params"][:, 2] = np.broadcast_to(curve.continuity_parameter, (m,))[picked]
    keys["params"][:, 3] = flags
    return keys


def pack_many(curves: Sequence[Any], curve_indices: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`pack_keys` of curves of one topology and kind (:func:`_group_key`) at once,
    each relative to its :func:`curve_origin`.

    Returns
    -------
    keys : (m, k) structured array of :data:`KEY_DTYPE`
        Row i is ``pack_keys(curves[i], curve_indices[i], origins[i])``.
    origins : (m, 3) float64

    Examples
    --------
    >>> import splines as sp
    >>> curves = [sp.BSpline([[0, 0], [2, 2]]), sp.BSpline([[4, 0], [6, 2]])]
    >>> keys, origins = pack_many(curves, np.arange(2))
    >>> bool((keys[1] == pack_keys(curves[1], 1, origins[1])).all()), origins[1].tolist()
    (True, [5.0, 1.0, 0.0])
    """
    first = curves[0]
    key_points = np.stack([np.asarray(c.key_points, dtype=np.float64) for c in curves])
    count, m, dim = key_points.shape
    if dim not in (2, 3) or not np.isfinite(key_points).all():
        raise ValueError("curve.key_points: not finite or not of dimension 2 or 3")
    indices = np.asarray(curve_indices, dtype=np.int64)
    if indices.size and not (0 <= indices.min() and indices.max() < MAX_CURVES):
        raise ValueError(f"curve_index: expected 0..{MAX_CURVES - 1}")
    points = np.stack([np.asarray(c.points, dtype=np.float64) for c in curves])
    origins = np.zeros((count, 3))
    if points.shape[1]:
        origins[:, :dim] = 0.5 * (points.min(axis=1) + points.max(axis=1))
    keys = np.zeros((count, m), dtype=KEY_DTYPE)
    keys["position"][..., :dim] = key_points - origins[:, None, :dim]
    kind_id, _, _ = kind_uniforms(first)
    flags = np.repeat((2 * indices).astype(np.float64)[:, None], m, axis=1)
    if kind_id in _TANGENTS_FROM_BUFFER:
        explicit = np.stack([np.asarray(c.explicit_tangents, dtype=bool) for c in curves])
        if explicit.shape != (count, m):
            raise ValueError(f"curve.explicit_tangents: expected shape ({m},)")
        if explicit.any():
            tangents_in = np.stack([np.asarray(c.tangents_in) for c in curves])
            tangents_out = np.stack([np.asarray(c.tangents_out) for c in curves])
            keys["tangent_in"][..., :dim][explicit] = tangents_in[explicit]
            keys["tangent_out"][..., :dim][explicit] = tangents_out[explicit]
        flags += explicit
        if REGISTRY[first.kind].per_key:
            for column, name in enumerate(("tension", "bias", "continuity_parameter")):
                keys["params"][..., column] = np.stack(
                    [np.broadcast_to(getattr(c, name), (m,)) for c in curves])
    keys["params"][..., 3] = flags
    return keys, origins


def _group_key(curve: Any) -> tuple:
    """Curves with equal keys pack alike (:func:`pack_many`): one topology (so one patch
    index pattern), one evaluation path, one dimension."""
    return (_topology(curve), kind_uniforms(curve)[0], curve.points.shape[1:])


#: Fewer curves than this of one group are packed one by one (:func:`pack_keys`).
_GROUP_MIN = 16


def _patch_indices(curve: Any) -> np.ndarray:
    indices = np.asarray(curve.patch_indices())
    m = len(curve.key_points)
    if indices.shape != (curve.segments, 4):
        raise ValueError(
            f"curve.patch_indices(): expected shape ({curve.segments}, 4), got {indices.shape}"
        )
    if indices.size and (indices.min() < 0 or indices.max() >= m):
        raise ValueError(f"curve.patch_indices(): indices outside 0..{m - 1}")
    return indices


def _topology(curve: Any) -> tuple:
    """What patch_indices() depends on: equal topologies give equal index buffers."""
    return (curve.kind, bool(curve.closed), len(curve.key_points), int(curve.segments),
            int(curve.key_offset))


def _changed_runs(old: np.ndarray, new: np.ndarray, max_runs: int = 32) -> list[tuple[int, int]]:
    """Half-open row ranges where two equal-length record arrays differ.

    NB: more than ``max_runs`` scattered runs are merged into one span: one large write is
    cheaper than many small ones.
    """
    # NB: compared as 32-bit words (every field is float32): a quarter of the byte
    # compares, on 10⁴ keys every frame of a drag.
    word = np.uint32 if old.dtype.itemsize % 4 == 0 else np.uint8
    changed = old.view(word).reshape(len(old), -1) != new.view(word).reshape(len(new), -1)
    rows = np.flatnonzero(changed.any(axis=1))
    if rows.size == 0:
        return []
    breaks = np.flatnonzero(np.diff(rows) > 1)
    starts = np.concatenate([rows[:1], rows[breaks + 1]])
    stops = np.concatenate([rows[breaks], rows[-1:]]) + 1
    if len(starts) > max_runs:
        return [(int(starts[0]), int(stops[-1]))]
    return [(int(a), int(b)) for a, b in zip(starts, stops, strict=True)]


def _far_from(origin: np.ndarray, old_origin: np.ndarray, points: np.ndarray) -> bool:
    """True when a curve's points are no longer near its upload origin (farther from it
    than the curve's own size): a single dragged key never triggers it."""
    points = np.asarray(points, dtype=np.float64)
    extent = float(np.ptp(points, axis=0).max()) if len(points) else 0.0
    return bool(np.abs(origin - old_origin).max() > max(extent, 1e-300))


@dataclass(frozen=True)
class StrokeRun:
    """Consecutive curves with the same colour and dashes: one stroke, one draw per pass.

    NB: a run is composited as one stroke (viewer.gl.lines.StrokeCompositor), so where
    two of its curves cross, a translucent colour is blended once; painter's order
    between runs is the scene's order.
    """

    color: tuple[float, float, float, float]
    dash: tuple[float, float] | None
    first_curve: int
    curves: int
    first_patch: int
    patches: int


def _style_rows(curves: Sequence[Any], styles: Sequence[CurveStyle]
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Texels 4, 5 and 6 of every curve's record (colour; kind id, s, α, width; dashes)."""
    colors = np.array([style.color for style in styles], dtype=np.float32)
    shapes = np.array([(*kind_uniforms(curve), float(style.width))
                       for curve, style in zip(curves, styles, strict=True)], dtype=np.float32)
    dashes = np.zeros((len(styles), 4), dtype=np.float32)
    dashed = [i for i, style in enumerate(styles) if style.dash is not None]
    if dashed:
        dashes[dashed, :2] = [tuple(float(d) for d in styles[i].dash) for i in dashed]
    return colors, shapes, dashes


def _stroke_runs(styles: Sequence[CurveStyle], slots: Sequence[_Slot]) -> list[StrokeRun]:
    """The stroke runs of curves with ``styles`` laid out in ``slots``, from arrays: a run
    starts where (colour, dash) changes."""
    looks: dict[tuple, int] = {}
    ids = np.fromiter((looks.setdefault((style.color, style.dash), len(looks))
                       for style in styles), np.int64, len(styles))
    segments = np.fromiter((slot.segments for slot in slots), np.int64, len(slots))
    starts = np.flatnonzero(np.r_[True, ids[1:] != ids[:-1]])
    stops = np.r_[starts[1:], len(ids)]
    patch_starts = np.r_[0, np.cumsum(segments)]
    first_patch = slots[0].patch_start if slots else 0
    return [StrokeRun(styles[a].color, styles[a].dash, a, b - a,
                      first_patch + int(patch_starts[a]), int(patch_starts[b] - patch_starts[a]))
            for a, b in zip(starts.tolist(), stops.tolist(), strict=True)]


@dataclass
class _Slot:
    key_start: int
    key_count: int
    patch_start: int
    segments: int
    topology: tuple
    origin: np.ndarray


class CurveBatch:
    """The GL buffers of a list of curves, kept in step with it by :meth:`sync`.

    Attributes
    ----------
    keys, indices : moderngl.Buffer
        Shared key records and patch indices (int32, four per segment).
    records : moderngl.Texture
        The per-curve records (``shaders/records.glsl``).
    patches : int
        Segments of all curves.
    runs : list of StrokeRun
    bytes_uploaded : int
        Key and index bytes written since creation (records are counted in
        :attr:`record_bytes_uploaded`).
    patch_stamps : (patches,) int64
        For each patch, a stamp that grows whenever anything the GPU reads to draw it
        changes (its keys, its index entries, its curve's record with the view folded in):
        what was computed from a patch (its captured quads) is stale once its stamp moved.
    pieces : viewer.gl.pieces.PieceBuffer or None
        The quads the pipeline captured from it (made on first draw).
    """

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        self.keys: moderngl.Buffer | None = None
        self.indices: moderngl.Buffer | None = None
        self.records: moderngl.Texture | None = None
        self._vaos: dict[int, moderngl.VertexArray] = {}
        self._slots: list[_Slot] = []
        self._keys = np.zeros(0, dtype=KEY_DTYPE)
        self._indices = np.zeros((0, 4), dtype=np.int32)
        self._records = np.zeros((0, RECORD_TEXELS, 4), dtype=np.float32)
        self._records_dirty = False
        self._mvp: np.ndarray | None = None
        self._styles: list[CurveStyle] = []
        self.patches = 0
        self.runs: list[StrokeRun] = []
        self.bytes_uploaded = 0
        self.record_bytes_uploaded = 0
        self.patch_stamps = np.zeros(0, dtype=np.int64)
        self._stamp = 0
        self.pieces: Any = None

    # ------------------------------------------------------------------ contents

    @property
    def origins(self) -> list[np.ndarray]:
        """Each curve's float64 origin (its keys are uploaded relative to it)."""
        return [slot.origin for slot in self._slots]

    def slot(self, index: int) -> tuple[int, int]:
        """(first patch, segments) of curve ``index`` in the shared index buffer."""
        slot = self._slots[index]
        return slot.patch_start, slot.segments

    def sync(
        self,
        curves: Sequence[Any],
        styles: Sequence[CurveStyle],
        changed: Iterable[int] | None = None,
    ) -> int:
        """Make the buffers hold ``curves`` drawn with ``styles``; return key+index bytes written.

        Parameters
        ----------
        curves : sequence of splines.Curve
        styles : sequence of CurveStyle, one per curve
        changed : iterable of int, or dict, optional
            Indices of the curves that may differ from the last sync (an editor knows);
            None compares every curve. Ignored when the number of curves changed. A dict
            maps each index to the keys (indices into ``curve.points``) that are all that
            moved, or to None: those keys' records are repacked and written without
            comparing anything (:class:`viewer.document.Document` knows them).
        """
        if len(styles) != len(curves):
            raise ValueError(f"styles: expected {len(curves)}, got {len(styles)}")
        if len(curves) > MAX_CURVES:
            raise ValueError(f"curves: at most {MAX_CURVES} in one batch, got {len(curves)}")
        same_count = len(curves) == len(self._slots)
        candidates = range(len(curves)) if changed is None or not same_count else sorted(
            {int(i) for i in changed if 0 <= int(i) < len(curves)})
        written = 0
        first_moved = None if same_count and self.keys is not None else 0
        if same_count:
            for index in candidates:
                if _topology(curves[index]) != self._slots[index].topology:
                    first_moved = index
                    break
        # Curves before the first one whose layout changed keep their place: compare and
        # rewrite their changed records; from that one on, everything is packed anew.
        in_place = candidates if first_moved is None else [
            index for index in candidates if index < first_moved and same_count]
        moved = changed if isinstance(changed, dict) else {}
        for index in in_place:
            keys = moved.get(index)
            if keys is not None and _local_records(curves[index]):
                written += self._write_keys(index, curves[index], keys)
            else:
                written += self._update_in_place(index, curves[index])
        if first_moved is not None:
            written += self._relayout(curves, first_moved)
        self._set_styles(curves, styles, candidates if first_moved is None else None)
        self.bytes_uploaded += written
        return written

    def _touch(self, patches: slice | np.ndarray) -> None:
        """Mark ``patches`` (a slice or indices of them) as changed."""
        self._stamp += 1
        self.patch_stamps[patches] = self._stamp

    def _curve_patches(self, index: int) -> slice:
        start, count = self.slot(index)
        return slice(start, start + count)

    def _update_in_place(self, index: int, curve: Any) -> int:
        """Rewrite the changed key records of a curve whose layout is unchanged."""
        slot = self._slots[index]
        origin = curve_origin(curve.points)
        if _far_from(origin, slot.origin, curve.points):
            # The curve moved away from its origin (a pasted or translated curve): keys
            # relative to the old one would lose float32 precision.
            slot.origin = origin
            self._mvp = None
        packed = pack_keys(curve, index, slot.origin)
        old = self._keys[slot.key_start: slot.key_start + slot.key_count]
        written = 0
        changed = np.zeros(slot.key_count + 1, dtype=np.int32)
        for start, stop in _changed_runs(old, packed):
            self._keys[slot.key_start + start: slot.key_start + stop] = packed[start:stop]
            self.keys.write(packed[start:stop].tobytes(),
                            offset=(slot.key_start + start) * KEY_BYTES)
            written += (stop - start) * KEY_BYTES
            changed[start] += 1
            changed[stop] -= 1
        if written:
            # The patches that read a changed key (a moved key of a local kind: four).
            keys = self._indices[self._curve_patches(index)] - slot.key_start
            touched = (np.cumsum(changed)[:-1] > 0)[keys].any(axis=1)
            self._touch(slot.patch_start + np.flatnonzero(touched))
        return written

    def _write_keys(self, index: int, curve: Any, keys: Sequence[int]) -> int:
        """Repack and write the records of keys ``keys`` of a curve whose layout is
        unchanged, and those near its ends (phantom keys, end tangents): nothing else of a
        curve with :func:`_local_records` can have changed."""
        slot = self._slots[index]
        origin = curve_origin(curve.points)
        if _far_from(origin, slot.origin, curve.points):
            return self._update_in_place(index, curve)
        m = slot.key_count
        offset = int(curve.key_offset)
        rows = np.asarray(keys, dtype=np.int64) + offset
        ends = np.r_[0:min(_END_ROWS, m), max(m - _END_ROWS, 0):m]
        rows = np.unique(np.concatenate([rows[(rows >= 0) & (rows < m)], ends]))
        packed = pack_keys(curve, index, slot.origin, rows=rows)
        breaks = np.flatnonzero(np.diff(rows) > 1)
        starts = np.concatenate([[0], breaks + 1])
        stops = np.concatenate([breaks + 1, [len(rows)]])
        written = 0
        for a, b in zip(starts.tolist(), stops.tolist(), strict=True):
            first = slot.key_start + int(rows[a])
            self._keys[first: first + b - a] = packed[a:b]
            self.keys.write(packed[a:b].tobytes(), offset=first * KEY_BYTES)
            written += (b - a) * KEY_BYTES
        touched = np.zeros(m, dtype=bool)
        touched[rows] = True
        keys_of = self._indices[self._curve_patches(index)] - slot.key_start
        self._touch(slot.patch_start + np.flatnonzero(touched[keys_of].any(axis=1)))
        return written

    def _relayout(self, curves: Sequence[Any], first: int) -> int:
        """Repack curves ``first..`` (their keys and indices shift); rewrite from there on."""
        slots = self._slots[:first]
        key_start = slots[-1].key_start + slots[-1].key_count if slots else 0
        patch_start = slots[-1].patch_start + slots[-1].segments if slots else 0
        tail = curves[first:]
        counts = np.fromiter((len(c.key_points) for c in tail), np.int64, len(tail))
        segments = np.fromiter((int(c.segments) for c in tail), np.int64, len(tail))
        key_starts = key_start + np.concatenate([[0], np.cumsum(counts)])
        patch_starts = patch_start + np.concatenate([[0], np.cumsum(segments)])
        keys = np.zeros(int(key_starts[-1]), dtype=KEY_DTYPE)
        keys[:key_start] = self._keys[:key_start]
        indices = np.empty((int(patch_starts[-1]), 4), dtype=np.int32)
        indices[:patch_start] = self._indices[:patch_start]
        origins = np.zeros((len(tail), 3))
        with paused_collection():
            topologies = [_topology(c) for c in tail]
            self._pack_tail(tail, first, key_starts, patch_starts, keys, indices, origins)
            slots += [_Slot(int(a), int(n), int(b), int(g), t, o) for a, n, b, g, t, o in zip(
                key_starts[:-1].tolist(), counts.tolist(), patch_starts[:-1].tolist(),
                segments.tolist(), topologies, origins, strict=True)]
        key_start, patch_start = int(key_starts[-1]), int(patch_starts[-1])
        old_key_count, old_patch_count = len(self._keys), len(self._indices)
        first_key = slots[first].key_start if first < len(slots) else key_start
        first_patch = slots[first].patch_start if first < len(slots) else patch_start
        self._slots = slots
        self._mvp = None  # new origins: every matrix must be folded again
        self._keys, self._indices = keys, indices
        self.patches = patch_start
        stamps = np.zeros(patch_start, dtype=np.int64)
        kept = min(first_patch, len(self.patch_stamps))
        stamps[:kept] = self.patch_stamps[:kept]
        self.patch_stamps = stamps
        self._touch(slice(first_patch, None))
        written = 0
        # Buffers only grow in place when the new contents fit; otherwise they are made anew.
        if self.keys is None or self.keys.size < max(self._keys.nbytes, 1) \
                or old_key_count != len(self._keys):
            written += self._replace_buffer("keys", self._keys.tobytes())
        else:
            data = self._keys[first_key:].tobytes()
            self.keys.write(data, offset=first_key * KEY_BYTES)
            written += len(data)
        if self.indices is None or old_patch_count != len(self._indices):
            written += self._replace_buffer("indices", self._indices.tobytes())
        else:
            data = self._indices[first_patch:].tobytes()
            self.indices.write(data, offset=first_patch * 16)
            written += len(data)
        return written

    def _pack_tail(self, tail: Sequence[Any], first: int, key_starts: np.ndarray,
                   patch_starts: np.ndarray, keys: np.ndarray, indices: np.ndarray,
                   origins: np.ndarray) -> None:
        """Pack curves ``first..`` (``tail``) into ``keys`` and ``indices`` at their
        starts, their origins into ``origins``: curves of one :func:`_group_key` together
        (:func:`pack_many`, one patch index pattern), a small group's one by one."""
        groups: dict[tuple, list[int]] = {}
        for position, curve in enumerate(tail):
            groups.setdefault(_group_key(curve), []).append(position)
        for members in groups.values():
            chosen = np.asarray(members)
            try:
                packed, group_origins = pack_many([tail[p] for p in members], first + chosen) \
                    if len(members) >= _GROUP_MIN else (None, None)
            except ValueError:      # the curve at fault named by its own packing, below
                packed = None
            if packed is None:
                for position in members:
                    self._pack_one(tail[position], first + position, key_starts[position],
                                   patch_starts[position], keys, indices, origins[position])
                continue
            origins[chosen] = group_origins
            width = packed.shape[1]
            keys[(key_starts[chosen][:, None] + np.arange(width)).reshape(-1)] = \
                packed.reshape(-1)
            pattern = _patch_indices(tail[members[0]])
            rows = (patch_starts[chosen][:, None] + np.arange(len(pattern))).reshape(-1)
            indices[rows] = (pattern[None] + key_starts[chosen][:, None, None]).reshape(-1, 4)

    def _pack_one(self, curve: Any, index: int, key_start: int, patch_start: int,
                  keys: np.ndarray, indices: np.ndarray, origin: np.ndarray) -> None:
        """Pack one curve into ``keys`` and ``indices`` at its place (its origin into
        ``origin``)."""
        origin[:] = curve_origin(curve.points)
        packed = pack_keys(curve, index, origin)
        keys[key_start: key_start + len(packed)] = packed
        own = _patch_indices(curve)
        indices[patch_start: patch_start + len(own)] = own + key_start

    def _replace_buffer(self, name: str, data: bytes) -> int:
        for vao in self._vaos.values():
            vao.release()
        self._vaos.clear()
        old = getattr(self, name)
        if old is not None:
            old.release()
        # NB: a zero-size buffer is an error in GL; an empty batch keeps 16 bytes.
        setattr(self, name, self.ctx.buffer(data if data else bytes(16)))
        return len(data)

    def _set_styles(self, curves: Sequence[Any], styles: Sequence[CurveStyle],
                    candidates: Iterable[int] | None) -> None:
        count = len(curves)
        if len(self._records) != count:
            records = np.zeros((count, RECORD_TEXELS, 4), dtype=np.float32)
            keep = min(count, len(self._records))
            records[:keep] = self._records[:keep]
            self._records = records
            self._mvp = None  # the new records need their matrices
            candidates = None
        if candidates is None and count >= _GROUP_MIN:
            self._set_every_style(curves, styles)
            indices: Iterable[int] = ()
        else:
            indices = range(count) if candidates is None else candidates
        for index in indices:
            style = styles[index]
            kind_id, s, alpha = kind_uniforms(curves[index])
            record = self._records[index]
            shape = (kind_id, s, alpha, float(style.width))
            dash = (0.0, 0.0) if style.dash is None else tuple(float(d) for d in style.dash)
            if tuple(record[4]) != tuple(np.float32(style.color)) or \
                    tuple(record[5]) != tuple(np.float32(shape)) or \
                    tuple(record[6][:2]) != tuple(np.float32(dash)):
                record[4] = style.color
                record[5] = shape
                record[6] = (*dash, 0.0, 0.0)
                self._records_dirty = True
                self._touch(self._curve_patches(index))
        if candidates is None or self._styles != list(styles):
            self._styles = list(styles)
            self.runs = self._stroke_runs()

    def _set_every_style(self, curves: Sequence[Any], styles: Sequence[CurveStyle]) -> None:
        """:meth:`_set_styles` of every curve, compared and written as arrays."""
        colors, shapes, dashes = _style_rows(curves, styles)
        records = self._records
        changed = (records[:, 4] != colors).any(axis=1) | (records[:, 5] != shapes).any(
            axis=1) | (records[:, 6, :2] != dashes[:, :2]).any(axis=1)
        if changed.any():
            records[changed, 4], records[changed, 5] = colors[changed], shapes[changed]
            records[changed, 6] = dashes[changed]
            self._records_dirty = True
            segments = np.fromiter((slot.segments for slot in self._slots), np.int64,
                                   len(self._slots))
            self._touch(np.flatnonzero(np.repeat(changed, segments)))

    def _stroke_runs(self) -> list[StrokeRun]:
        if len(self._styles) >= _GROUP_MIN:
            return _stroke_runs(self._styles, self._slots)
        runs: list[StrokeRun] = []
        for index, (style, slot) in enumerate(zip(self._styles, self._slots, strict=True)):
            last = runs[-1] if runs else None
            if last is not None and last.color == style.color and last.dash == style.dash:
                runs[-1] = StrokeRun(last.color, last.dash, last.first_curve, last.curves + 1,
                                     last.first_patch, last.patches + slot.segments)
            else:
                runs.append(StrokeRun(style.color, style.dash, index, 1, slot.patch_start,
                                      slot.segments))
        return runs

    def set_view(self, mvp: np.ndarray) -> None:
        """Write every curve's matrix for the view ``mvp`` (float64), if it changed."""
        m = np.asarray(mvp, dtype=np.float64)
        if self._mvp is None or not np.array_equal(self._mvp, m):
            origins = np.array([slot.origin for slot in self._slots]).reshape(-1, 3)
            with np.errstate(over="ignore", invalid="ignore"):
                # Every curve's matrix at once, in float64; columns to GL.
                folded = fold_origin(m, origins)
                self._records[:, 0:4, :] = np.transpose(folded, (0, 2, 1))
            self._mvp = m.copy()
            self._records_dirty = True
            self._touch(slice(None))
        self._upload_records()

    def _upload_records(self) -> None:
        if not self._records_dirty and self.records is not None:
            return
        texels = max(len(self._records) * RECORD_TEXELS, 1)
        width = min(texels, _RECORD_ROW_TEXELS)
        height = -(-texels // width)
        data = np.zeros((height * width, 4), dtype=np.float32)
        data[: len(self._records) * RECORD_TEXELS] = self._records.reshape(-1, 4)
        if self.records is None or self.records.size != (width, height):
            if self.records is not None:
                self.records.release()
            self.records = self.ctx.texture((width, height), 4, dtype="f4")
            self.records.filter = moderngl.NEAREST, moderngl.NEAREST
        self.records.write(data.tobytes())
        self.record_bytes_uploaded += data.nbytes
        self._records_dirty = False

    # ------------------------------------------------------------------ drawing

    def vertex_array(self, program: moderngl.Program) -> moderngl.VertexArray:
        """The patch vertex array of the batch for ``program`` (cached)."""
        vao = self._vaos.get(program.glo)
        if vao is None:
            vao = self.ctx.vertex_array(program, [(self.keys, *KEY_FORMAT)],
                                        index_buffer=self.indices, index_element_size=4)
            self._vaos[program.glo] = vao
        return vao

    def release(self) -> None:
        """Free the GL objects (idempotent)."""
        for vao in self._vaos.values():
            vao.release()
        self._vaos.clear()
        if self.pieces is not None:
            self.pieces.release()
            self.pieces = None
        for name in ("keys", "indices", "records"):
            obj = getattr(self, name)
            if obj is not None:
                obj.release()
            setattr(self, name, None)
        self._slots = []
        self._keys = self._keys[:0]
        self._indices = self._indices[:0]
        self._records = self._records[:0]
        self._styles = []
        self.runs = []
        self.patches = 0
        self.patch_stamps = self.patch_stamps[:0]
        self._mvp = None
