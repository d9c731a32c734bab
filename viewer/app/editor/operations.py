"""Operations on curves: insert, append and delete keys, switch the kind, open or close,
set parameters, drag a key or a tangent handle.

Each operation takes a curve's spec (:class:`viewer.scene.CurveSpec`) and returns the
edited spec; the editor then builds it, records the undo step and shows the status. The
math comes from ``splines`` (:mod:`splines.surgery`: splitting, inserting a key without
changing the shape, Hermite and Bezier forms); what is left here is the bookkeeping of
the scene fields: per-key parameters that follow inserted and deleted keys, the Bezier
rule of 3k + 1 control points, and which fields a kind keeps.

An edit that cannot be made raises :class:`Refused`, whose message is for the user.
"""

from __future__ import annotations

import copy
from typing import Any

import numpy as np

import splines
from splines import surgery
from splines.registry import kind_info
from viewer.scene import CurveSpec

from .constants import INTERPOLATING_KINDS

__all__ = [
    "Refused", "PARAMETERS", "PARAMETER_RANGES", "kind_parameters", "parameter_value",
    "insert_key", "append_key", "delete_key", "with_kind", "toggled_closed",
    "with_parameter", "move_key", "with_handle",
]

#: The curve parameters a kind may take (which kinds take which: ``splines.registry``).
PARAMETERS = ("tension", "bias", "continuity", "alpha")
#: The range each parameter is clamped to, with the line width.
PARAMETER_RANGES = {"tension": (-1.0, 1.0), "bias": (-1.0, 1.0), "continuity": (-1.0, 1.0),
                    "alpha": (0.0, 1.0), "width": (0.5, 20.0)}
_INSERT_MARGIN = 1e-6   # a double-click this close to a joint (in u) inserts nothing


class Refused(ValueError):
    """An edit that cannot be made; the message says why (the editor shows it)."""


def kind_parameters(kind: str) -> tuple[str, ...]:
    """The parameters of :data:`PARAMETERS` that curves of ``kind`` take.

    Examples
    --------
    >>> kind_parameters("kochanek-bartels"), kind_parameters("bezier")
    (('tension', 'bias', 'continuity'), ())
    """
    fields = kind_info(kind).fields
    return tuple(name for name in PARAMETERS if name in fields)


def parameter_value(spec: CurveSpec, name: str, key: int = 0) -> float:
    """``spec``'s parameter ``name``; of key ``key`` where it has one value per key."""
    value = getattr(spec, name)
    if isinstance(value, np.ndarray):
        return float(value[min(key, len(value) - 1)])
    return float(value)


def _per_key_fields(spec: CurveSpec) -> list[str]:
    """Fields of ``spec`` that hold one entry per key (they follow inserts and deletes)."""
    n = len(spec.points)
    names = []
    for name in ("tension", "bias", "continuity"):
        value = getattr(spec, name)
        if isinstance(value, np.ndarray) and value.ndim == 1 and len(value) == n:
            names.append(name)
    for name in ("tangents", "tangents_in", "tangents_out"):
        if getattr(spec, name) is not None:
            names.append(name)
    return names


def _clean_spec(spec: CurveSpec, kind: str, points: np.ndarray, **fields: Any) -> CurveSpec:
    """A spec of ``kind`` keeping only the looks of ``spec``: no field the kind does not use."""
    return CurveSpec(kind, points, color=spec.color, width=spec.width, name=spec.name,
                     min_continuity=spec.min_continuity, **fields)


# -- keys ---------------------------------------------------------------------------------------


def insert_key(spec: CurveSpec, curve: Any, t: float) -> tuple[CurveSpec, int]:
    """A key at parameter ``t`` of ``curve`` (``spec.to_curve()``); returns the spec and the
    new key's index.

    Bezier and Hermite curves keep their shape exactly (``splines.surgery.insert_key``);
    other kinds get a key at ``curve(t)`` (``splines.surgery.insertion_index`` says where),
    their per-key parameters the mean of the neighbours'.
    """
    if not 0 <= t <= curve.segments:
        raise Refused("double-click between keys to insert")
    _, u = surgery.locate(curve, t)
    if not _INSERT_MARGIN < u < 1 - _INSERT_MARGIN:
        raise Refused("double-click between keys to insert")
    new = copy.deepcopy(spec)
    info = kind_info(spec.kind)
    # NB: kinds whose keys hold each segment's whole geometry (Bezier handles, Hermite
    # tangents) split exactly; the others take a key on the curve and re-fit around it.
    if info.handles or info.takes("tangents"):
        cut, position = surgery.insert_key(curve, t)
        new.points = cut.points.copy()
        if info.takes("tangents"):
            new.tangents = None
            new.tangents_in, new.tangents_out = cut.tangents_in.copy(), cut.tangents_out.copy()
    else:
        position = surgery.insertion_index(curve, t)
        new.points = np.insert(spec.points, position, curve.evaluate(t), axis=0)
    if not info.handles:
        n = len(spec.points)
        for name in _per_key_fields(spec):
            if name in ("tension", "bias", "continuity"):
                value = getattr(spec, name)
                neighbours = value[[position - 1, position % n]]
                setattr(new, name, np.insert(value, position, neighbours.mean()))
    return new, position


def append_key(spec: CurveSpec, point: np.ndarray, after: int) -> tuple[CurveSpec, int]:
    """A key at ``point`` after key ``after`` (-1: before the first key); returns the spec
    and the new key's index.

    A Bezier curve grows at its end (or, with ``after`` -1, its start) by a straight segment
    to ``point``; other kinds take the key after ``after``, repeating the per-key parameters
    of its neighbour (tangents: along the new piece).
    """
    n = len(spec.points)
    new = copy.deepcopy(spec)
    if kind_info(spec.kind).handles:
        if after < 0:
            added = surgery.straight_bezier(point, spec.points[0])[:-1]
            new.points = np.concatenate([added, spec.points])
            return new, 0
        added = surgery.straight_bezier(spec.points[-1], point)[1:]
        new.points = np.concatenate([spec.points, added])
        return new, n + 2
    position = after + 1
    neighbour = max(after, 0)
    new.points = np.insert(spec.points, position, point, axis=0)
    for name in _per_key_fields(spec):
        value = getattr(spec, name)
        fill = value[neighbour]
        if name.startswith("tangent"):
            fill = point - spec.points[after] if after >= 0 else spec.points[0] - point
        setattr(new, name, np.insert(value, position, fill, axis=0))
    return new, position


def delete_key(spec: CurveSpec, key: int) -> CurveSpec:
    """Without key ``key``; a Bezier joint goes with its two handles (a handle alone is
    refused)."""
    n = len(spec.points)
    handles = kind_info(spec.kind).handles
    if handles:
        if key % 3:
            raise Refused("a Bezier handle goes with its joint: select the joint")
        rows = np.arange(key - 1, key + 2) % n
        if not spec.closed:
            rows = np.arange(0, 3) if key == 0 else (
                np.arange(n - 3, n) if key == n - 1 else rows)
    else:
        rows = np.array([key])
    keep = np.setdiff1d(np.arange(n), rows)
    new = copy.deepcopy(spec)
    new.points = spec.points[keep]
    for name in _per_key_fields(spec):
        setattr(new, name, getattr(spec, name)[keep])
    if handles and spec.closed and key == 0 and len(keep):
        new.points = np.roll(new.points, -1, axis=0)  # the next joint becomes key 0
    return new


def move_key(spec: CurveSpec, key: int, position: np.ndarray) -> Any | None:
    """Move key ``key`` to ``position`` *in place* and return the new curve; None when it
    is already there. A curve that does not build is put back and refused.

    NB: in place, not on a copy: a drag moves one key of what may be a long curve many
    times a second.
    """
    old = spec.points[key].copy()
    if np.array_equal(old, position):
        return None
    spec.points[key] = position
    try:
        return spec.to_curve()
    except ValueError as error:  # e.g. coincident keys of a centripetal Catmull-Rom
        spec.points[key] = old
        raise Refused(f"refused: {error}") from None


def with_handle(spec: CurveSpec, curve: Any, key: int, handle: str, tip: np.ndarray
                ) -> tuple[CurveSpec, bool]:
    """The tangent handle ``handle`` ("in" or "out") of key ``key`` moved to ``tip``.

    A curve of an automatic kind first becomes the Hermite curve of the same shape
    (``splines.surgery.to_hermite``: a ghost handle's drag). Returns the spec and whether it
    was converted. One shared tangent per key moves both of the key's handles.
    """
    converted = not kind_info(spec.kind).takes("tangents")
    if converted:
        hermite = surgery.to_hermite(curve)
        new = _clean_spec(spec, "hermite", hermite.points.copy(), closed=spec.closed,
                          tangents_in=hermite.tangents_in.copy(),
                          tangents_out=hermite.tangents_out.copy())
    else:
        new = copy.deepcopy(spec)
    tangent = surgery.tangent_from_handle(new.points[key], tip, handle)
    if new.tangents is not None:
        new.tangents[key] = tangent   # one tangent per key: both handles move
    elif handle == "out":
        new.tangents_out[key] = tangent
    else:
        new.tangents_in[key] = tangent
    return new, converted


# -- the whole curve ----------------------------------------------------------------------------


def with_kind(spec: CurveSpec, curve: Any, kind: str) -> CurveSpec:
    """``spec`` as a curve of ``kind`` (another kind than its own).

    To Bezier the curve keeps its exact shape (``splines.surgery.to_bezier_spline``); to
    Hermite from an interpolating kind too (``splines.surgery.to_hermite``; from Bezier and
    B-spline the control points become the keys, with Catmull-Rom tangents). Other
    switches keep the keys, and the parameters both kinds take, and re-fit them.
    """
    closed = spec.closed
    try:
        target = kind_info(kind)
        if target.handles:
            bezier = surgery.to_bezier_spline(curve)
            return _clean_spec(spec, kind, bezier.points.copy(), closed=closed)
        if target.takes("tangents"):
            source = curve if spec.kind in INTERPOLATING_KINDS else \
                splines.CatmullRomSpline(spec.points, closed=closed)
            hermite = surgery.to_hermite(source)
            return _clean_spec(spec, kind, hermite.points.copy(), closed=closed,
                               tangents_in=hermite.tangents_in.copy(),
                               tangents_out=hermite.tangents_out.copy())
    except ValueError as error:
        raise Refused(f"refused: {error}") from None
    fields: dict[str, Any] = {"closed": closed}
    shared = set(kind_parameters(kind)) & set(kind_parameters(spec.kind))
    for name in PARAMETERS:
        if name in shared:
            fields[name] = getattr(spec, name)
    return _clean_spec(spec, kind, spec.points.copy(), **fields)


def toggled_closed(spec: CurveSpec) -> CurveSpec:
    """``spec`` opened or closed. A Bezier curve drops or repeats its first point at the end
    to keep 3k (closed) or 3k + 1 (open) control points."""
    new = copy.deepcopy(spec)
    new.closed = not spec.closed
    if new.closed:
        new.ends, new.start_tangent, new.end_tangent = "natural", None, None
    if kind_info(spec.kind).handles:
        new.points = spec.points[:-1] if new.closed else np.concatenate(
            [spec.points, spec.points[:1]])
    return new


def with_parameter(spec: CurveSpec, name: str, value: float, key: int | None = None
                   ) -> tuple[CurveSpec, float, bool]:
    """``spec`` with ``tension``, ``bias``, ``continuity``, ``alpha`` or ``width`` set to
    ``value``, clamped to :data:`PARAMETER_RANGES`.

    A Kochanek-Bartels parameter with a ``key`` is set for that key only (one value per
    key; back to a scalar when all agree). Returns the spec, the clamped value and whether
    it was set per key.
    """
    if name != "width" and name not in kind_parameters(spec.kind):
        raise Refused(f"{spec.kind} has no {name}")
    low, high = PARAMETER_RANGES[name]
    value = float(np.clip(value, low, high))
    new = copy.deepcopy(spec)
    per_key = name in kind_info(spec.kind).per_key and key is not None
    if per_key:
        values = np.broadcast_to(np.asarray(getattr(spec, name), float),
                                 (len(spec.points),)).copy()
        values[key] = value
        setattr(new, name, float(values[0]) if (values == values[0]).all() else values)
    else:
        setattr(new, name, value)
    return new, value, per_key
