"""The scene model: plain data (curves, camera, overlays, animation) and its JSON file format.

A :class:`Scene` holds no GL objects; the renderer reads it. It round-trips exactly (every
float64 value) through a versioned JSON file whose format ``docs/scene-format.md``
documents field by field; the format itself is declared once, as msgspec Structs, in
:mod:`viewer.scene.schema` (which also gives ``docs/scene.schema.json``). Loading decodes
and validates through those Structs and raises :class:`SceneError` for the *first*
problem, naming its place::

    scene.json: curves[2].points[7]: expected 3 numbers, got "abc"
    scene.json:4:17: invalid JSON: Expecting ',' delimiter

Checks that need the spline math (enough points for the kind, 3k+1 Bezier points, per-key
array lengths) come from the kind constructors in ``splines``; their ``ValueError`` is
reported under the curve's path (``curves[1]: ...``).

Example
-------
>>> scene = Scene.loads('{"version": 1, "curves": [{"kind": "bezier",'
...                     ' "points": [[0, 0], [1, 2], [3, 2], [4, 0]]}]}')
>>> scene.curves[0].points.shape
(4, 2)
>>> Scene.loads(scene.dumps()) == scene
True
"""

from __future__ import annotations

import codecs
import contextlib
import gc
import json
import math
import operator
import os
import re
import stat
import sys
import tempfile
import uuid
import weakref
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, fields
from typing import TYPE_CHECKING, Any

import msgspec
import numpy as np

import viewer.scene.schema as _schema

# NB: only the registry (a table, no math runs on import); the curves themselves are
# built lazily by CurveSpec.to_curve.
from splines.registry import BEZIER_KIND, REGISTRY

from .schema import (  # the file format's names, part of the model's API too
    ANIMATION_SHAPES,
    COLOR_NAMES,
    CONTINUITY_ORDERS,
    CURRENT_VERSION,
    KINDS,
    MAX_IMAGE_SIDE,
    MAX_WIDTH_PX,
    SHADINGS,
    SURFACE_KINDS,
    SURFACE_OPS,
    Problem,
    SceneError,
    is_number,
    parse_color,
    show,
)

if TYPE_CHECKING:
    import splines

__all__ = [
    "ANIMATION_SHAPES",
    "COLOR_NAMES",
    "CONTINUITY_ORDERS",
    "CURRENT_VERSION",
    "KINDS",
    "LIMITS",
    "MAX_IMAGE_SIDE",
    "MAX_POINTS_PER_CURVE",
    "MAX_WIDTH_PX",
    "Limit",
    "LimitError",
    "Animation",
    "Camera",
    "CurveSpec",
    "Overlays",
    "SHADINGS",
    "SURFACE_KINDS",
    "Scene",
    "SceneError",
    "SurfaceSpec",
    "check_limit",
    "limit",
    "parse_color",
    "read_limited",
    "read_source",
]

#: Limits on input and work (see ``LIMITS``: each can be raised by an environment variable).
#: A curve with more points is refused before any conversion.
MAX_POINTS_PER_CURVE = 10_000_000
#: All curves of a scene together.
MAX_SCENE_POINTS = 20_000_000
#: A file larger than this is refused before it is read (a pipe or device: after this many
#: bytes).
MAX_FILE_BYTES = 2**28
#: Pixels in one picture (``MAX_IMAGE_SIDE``, ``MAX_WIDTH_PX``: the file format's own).
MAX_IMAGE_PIXELS = 100_000_000
#: ``splineview animate``: frames of one pass, and pixels of all frames together (they are
#: held in memory until written).
MAX_FRAMES = 10_000
MAX_ANIMATION_PIXELS = 1_000_000_000
#: ``splineview export``: the SVG text, estimated before it is made.
MAX_SVG_BYTES = 2**28
#: Bicubic patches of one surface (its Bezier form), and of all surfaces of a scene.
MAX_PATCHES_PER_SURFACE = 1_000_000
MAX_SCENE_PATCHES = 4_000_000

#: Functions ``scene -> PNG bytes`` for notebooks; :mod:`viewer.export.notebook` adds its own.
PNG_RENDERERS: list = []

#: The per-kind fields a curve may carry, beside the ones every curve has.
KIND_FIELDS: dict[str, tuple[str, ...]] = {name: info.fields for name, info in REGISTRY.items()}
#: The end conditions of an open curve, per kind ("open": a B-spline without phantom keys).
END_CONDITIONS: dict[str, tuple[str, ...]] = {
    name: info.ends for name, info in REGISTRY.items() if info.ends
}


@contextlib.contextmanager
def paused_collection() -> Any:
    """The cyclic garbage collector paused (if it ran) while many objects are made that
    all live on: the specs, curves and records of 10⁵ curves made no cycle, yet the
    collections their allocations set off traversed every object made before (half of a
    10⁵-curve load)."""
    running = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if running:
            gc.enable()


def _scene_error(source: str, problem: Problem) -> SceneError:
    error = SceneError(source, problem.place, problem.problem)
    error.hint = problem.hint or (LIMITS[problem.limit].hint if problem.limit else None)
    return error


# --------------------------------------------------------------------------- limits


@dataclass(frozen=True)
class Limit:
    """One bound on input or work: its default is a constant of this module, and an
    environment variable overrides it (``SPLINEVIEW_MAX_POINTS=20000000 splineview ...``).

    Attributes
    ----------
    name : str
        Key of :data:`LIMITS`.
    constant : str
        The module constant that holds the default (``"MAX_POINTS_PER_CURVE"``).
    variable : str
        The environment variable that raises (or lowers) it.
    unit : str
        What is counted, for messages (``"points"``).
    """

    name: str
    constant: str
    variable: str
    unit: str

    @property
    def hint(self) -> str:
        """How to raise it, as a refusal says."""
        return f"raise the limit with {self.variable}=N"


#: Every limit, by name. ``docs/limits.md`` lists them with their defaults.
LIMITS: dict[str, Limit] = {
    limit.name: limit
    for limit in (
        Limit("file_bytes", "MAX_FILE_BYTES", "SPLINEVIEW_MAX_FILE_BYTES", "bytes"),
        Limit("points", "MAX_POINTS_PER_CURVE", "SPLINEVIEW_MAX_POINTS", "points"),
        Limit("scene_points", "MAX_SCENE_POINTS", "SPLINEVIEW_MAX_SCENE_POINTS", "points"),
        Limit("image_pixels", "MAX_IMAGE_PIXELS", "SPLINEVIEW_MAX_IMAGE_PIXELS", "pixels"),
        Limit("frames", "MAX_FRAMES", "SPLINEVIEW_MAX_FRAMES", "frames"),
        Limit("animation_pixels", "MAX_ANIMATION_PIXELS", "SPLINEVIEW_MAX_ANIMATION_PIXELS",
              "pixels"),
        Limit("svg_bytes", "MAX_SVG_BYTES", "SPLINEVIEW_MAX_SVG_BYTES", "bytes"),
        Limit("surface_patches", "MAX_PATCHES_PER_SURFACE", "SPLINEVIEW_MAX_SURFACE_PATCHES",
              "patches"),
        Limit("scene_patches", "MAX_SCENE_PATCHES", "SPLINEVIEW_MAX_SCENE_PATCHES", "patches"),
    )
}


class LimitError(ValueError):
    """Input or work over one of :data:`LIMITS`, refused before the work is done.

    ``str(error)`` names the amount and the limit; ``error.hint`` says how to raise it
    (the command line prints both on one line).

    Examples
    --------
    >>> try:
    ...     check_limit("frames", 10**8, "--frames 100000000")
    ... except LimitError as error:
    ...     print(error)
    ...     print(error.hint)
    --frames 100000000: 100000000 frames is more than the limit of 10000
    raise the limit with SPLINEVIEW_MAX_FRAMES=N
    """

    def __init__(self, message: str, name: str) -> None:
        super().__init__(message)
        self.limit = LIMITS[name]
        self.hint = self.limit.hint


def limit(name: str, default: int | None = None) -> int:
    """The value of limit ``name``: its environment variable if set, else ``default``,
    else the module constant.

    Raises
    ------
    ValueError
        The environment variable is not a positive whole number.

    Examples
    --------
    >>> limit("points") == MAX_POINTS_PER_CURVE
    True
    """
    spec = LIMITS[name]
    text = os.environ.get(spec.variable, "").strip()
    if not text:
        return int(default if default is not None else globals()[spec.constant])
    try:
        value = float(text.replace("_", ""))
    except ValueError:
        value = math.nan
    if not (value >= 1 and value.is_integer()):
        raise ValueError(f"{spec.variable}: expected a positive whole number, got {text!r}")
    return int(value)


def check_limit(name: str, amount: int, what: str, default: int | None = None) -> None:
    """Raise :class:`LimitError` when ``amount`` is over limit ``name``.

    ``what`` names the request (``"--frames 100000000"``, ``"scene.svg"``); the message reads
    ``"<what>: <amount> <unit> is more than the limit of <limit>"``.
    """
    most = limit(name, default)
    if amount > most:
        raise LimitError(
            f"{what}: {amount} {LIMITS[name].unit} is more than the limit of {most}", name
        )


def _limit_problem(place: str, problem: str, name: str) -> Problem:
    """A scene problem that is a limit: it carries the limit's hint."""
    found = Problem(place, problem)
    found.hint = LIMITS[name].hint
    return found


def read_limited(path: str | os.PathLike[str], *, text: bool = True) -> bytes:
    """The bytes of a file, refused before reading when larger than limit ``file_bytes``.

    A regular file's size is checked before anything is read; a pipe or device (no size
    to check) is read up to one byte past the limit and refused when it gets there. With
    ``text=True`` a NUL byte (which no text file has) stops a pipe or device early: the
    caller's decoder then names it, so ``/dev/zero`` is refused at once.

    Raises
    ------
    LimitError
        Over the limit (message ``"file of N bytes is over the limit of M"``, without the
        path: the caller adds it).
    OSError
        The file cannot be read.
    """
    most = limit("file_bytes")
    with open(os.fspath(path), "rb") as file:
        info = os.fstat(file.fileno())
        if stat.S_ISREG(info.st_mode):
            if info.st_size > most:
                raise LimitError(
                    f"file of {info.st_size} bytes is over the limit of {most}", "file_bytes"
                )
            data = file.read(most + 1)
        else:
            chunks: list[bytes] = []
            read = 0
            while read <= most:
                chunk = file.read(min(1 << 20, most + 1 - read))
                if not chunk:
                    break
                chunks.append(chunk)
                read += len(chunk)
                if text and b"\0" in chunk:
                    break
            data = b"".join(chunks)
    if len(data) > most:
        raise LimitError(
            f"more than {most} bytes (not a regular file; the limit is {most})", "file_bytes"
        )
    return data


def read_source(path: str | os.PathLike[str], *, text: bool = True) -> bytes:
    """The bytes of an input file, its failures worded once for every reader.

    :func:`read_limited` with what can go wrong as a :class:`SceneError` naming the file:
    over the ``file_bytes`` limit (``error.hint`` says how to raise it) or unreadable
    (``"scene.json: cannot read: No such file or directory"``). Scene files, points files,
    drawings and images all read through here.

    Examples
    --------
    >>> try:
    ...     read_source("missing.json")
    ... except SceneError as error:
    ...     print(error)
    missing.json: cannot read: No such file or directory
    """
    source = os.fspath(path)
    try:
        return read_limited(source, text=text)
    except LimitError as error:
        found = SceneError(source, "", str(error))
        found.hint = error.hint
        raise found from None
    except OSError as error:
        raise SceneError(source, "", f"cannot read: {error.strerror}") from None


# --------------------------------------------------------------------------- data classes


def _equal(a: Any, b: Any) -> bool:
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return (
            isinstance(a, np.ndarray)
            and isinstance(b, np.ndarray)
            and a.shape == b.shape
            and bool(np.array_equal(a, b))
        )
    return bool(a == b)


def _as_float_array(value: Any, ndim: int) -> Any:
    """Array-likes become float64 arrays; scalars and None stay as they are."""
    if value is None or (ndim == 1 and isinstance(value, int | float)):
        return value
    return np.array(value, dtype=np.float64)


@dataclass(eq=False)
class CurveSpec:
    """One curve as the user wrote it: kind, keys, per-key parameters and looks.

    Plain data: :meth:`to_curve` builds the ``splines`` object when the math is needed.
    Which fields a kind uses is in ``KIND_FIELDS``; ``docs/scene-format.md`` gives ranges.

    Parameters
    ----------
    kind : str
        One of :data:`KINDS`.
    points : array_like, shape (n, dim)
        The keys (dim 2 or 3), in scene units; stored as float64.
    closed : bool
        Periodic curve.
    ends : {"natural", "clamped", "open"}
        End condition of an open curve: Hermite-family kinds take ``"natural"`` or
        ``"clamped"`` (with ``start_tangent`` and ``end_tangent``, shape (dim,)); a
        B-spline takes ``"natural"`` (phantom end keys) or ``"open"`` (none).
    tension, bias, continuity : float or array_like of shape (n,)
        Kochanek-Bartels parameters (one per key allowed); ``tension`` also for cardinal.
    alpha : float
        Catmull-Rom parametrization in [0, 1]: 0 uniform, 0.5 centripetal, 1 chordal.
    tangents, tangents_in, tangents_out : array_like, shape (n, dim), optional
        Hermite tangents: one per key, or incoming and outgoing ones.
    color : str
        ``"#rrggbb"``, ``"#rrggbbaa"`` or a name from ``COLOR_NAMES``.
    width : float
        Line width in pixels, in (0, 1000].
    name : str
        A label.
    min_continuity : {"C0", "C1", "C2", "G0", "G1", "G2"}, optional
        What ``splineview check`` demands at every joint.
    times : array_like, shape (segments + 1,), optional
        As a path of ``animation``: seconds at each joint (one per key for interpolating
        kinds, plus one for a closed curve's return to its first key), strictly
        increasing (``splines.timing``, ``docs/animation.md``).
    ease_to, ease_from : float or array_like of shape (segments + 1,)
        As a path: per joint, the fraction in [0, 1] of the interval arriving at
        (``ease_to``) or leaving (``ease_from``) it spent slowing down or speeding up.

    Examples
    --------
    >>> spec = CurveSpec("cardinal", [[0, 0], [1, 1], [2, 0]], tension=0.5)
    >>> spec.points.dtype
    dtype('float64')
    """

    kind: str
    points: np.ndarray
    closed: bool = False
    ends: str = "natural"
    start_tangent: np.ndarray | None = None
    end_tangent: np.ndarray | None = None
    tension: float | np.ndarray = 0.0
    bias: float | np.ndarray = 0.0
    continuity: float | np.ndarray = 0.0
    alpha: float = 0.0
    tangents: np.ndarray | None = None
    tangents_in: np.ndarray | None = None
    tangents_out: np.ndarray | None = None
    color: str = "#1f77b4"
    width: float = 3.0
    name: str = ""
    min_continuity: str | None = None
    times: np.ndarray | None = None
    ease_to: float | np.ndarray = 0.0
    ease_from: float | np.ndarray = 0.0

    def __post_init__(self) -> None:
        self.points = _as_float_array(self.points, 2)
        for name in ("start_tangent", "end_tangent", "tangents", "tangents_in", "tangents_out"):
            setattr(self, name, _as_float_array(getattr(self, name), 2))
        self.times = _as_float_array(self.times, 2)
        for name in ("tension", "bias", "continuity", "ease_to", "ease_from"):
            setattr(self, name, _as_float_array(getattr(self, name), 1))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, CurveSpec):
            return NotImplemented
        return all(_equal(getattr(self, f.name), getattr(other, f.name)) for f in fields(self))

    def to_curve(self) -> splines.Curve:
        """Build the ``splines`` curve of this spec.

        Returns
        -------
        splines.Curve
            An instance of ``splines.KINDS[self.kind]``.

        Raises
        ------
        ValueError
            From the kind's constructor (too few points, 3k+1 Bezier points, per-key
            lengths), naming the offending field or index.

        Examples
        --------
        >>> CurveSpec("bezier", [[0, 0], [1, 2], [3, 2], [4, 0]]).to_curve().segments
        1
        """
        import splines

        if self.kind not in KIND_FIELDS:
            raise ValueError(f"kind: unknown kind {self.kind!r}")
        keywords = {name: getattr(self, name) for name in KIND_FIELDS[self.kind]}
        # NB: coordinates near float64's limit overflow inside the spline's arithmetic;
        # the curve then holds non-finite values that viewer.layers.check_representable
        # reports with the scene path, instead of a RuntimeWarning here.
        with np.errstate(over="ignore", invalid="ignore"):
            return splines.KINDS[self.kind](self.points, **keywords)


#: Fields of a surface object in files, in :class:`SurfaceSpec`'s order.
SURFACE_FIELDS = (
    "kind", "net", "patches", "closed", "weights", "tension", "bias", "continuity", "ends",
    "color", "name", "shading", "min_continuity", "source", "show_net", "isocurves",
    "curvature_range", "show_normals",
)  # fmt: skip
#: The kind parameters a surface may carry (each goes to the direction(s) whose kind takes it).
_SURFACE_PARAMETERS = ("tension", "bias", "continuity", "ends")


@dataclass(eq=False)
class SurfaceSpec:
    """One surface as the user wrote it: plain data, like :class:`CurveSpec`.

    Exactly one of three forms:

    - a control net: ``net`` (rows, cols, 3), ``kind`` (one name or ``[kind_u, kind_v]``),
      ``closed`` ``(u, v)``, ``weights`` (rows, cols) > 0 for a rational surface;
    - a patch set: ``patches`` (N, 4, 4, 3) of independent bicubic Bezier patches (kind
      ``"bezier"``) that share edges by coordinates, as the teapot; ``weights`` (N, 4, 4);
    - built from the scene's curves: ``source = {"op": "revolve" | "extrude" | "sweep" |
      "loft", "curves": [i, ...], ...}`` (revolve: ``axis``, ``angle``; extrude:
      ``vector``; sweep: the profile then the path, ``twist``; loft: ``kind``,
      ``closed``), rebuilt from those curves whenever it is asked for.

    The kind parameters ``tension``, ``bias``, ``continuity`` and ``ends`` go to the
    direction(s) whose kind takes them; a pair ``(u, v)`` gives each direction its own.

    How it is drawn: ``color``, ``shading``, ``show_net`` (its control net as an overlay),
    ``isocurves`` ``(nu, nv)`` (isoparametric lines per patch; 0 none) and
    ``curvature_range`` ``(low, high)`` of the curvature modes' colour map (None:
    automatic, :func:`viewer.layers.surface_style`), ``show_normals`` (unit normals as
    short segments, :func:`viewer.layers.surface_normals_layer`).

    :meth:`bezier_patches` gives every form as the GPU's input, :meth:`to_surfaces` as
    :class:`splines.Surface` objects.

    Examples
    --------
    >>> import numpy as np
    >>> x, y = np.mgrid[0:4, 0:4].astype(float)
    >>> patches, weights = SurfaceSpec(net=np.dstack([x, y, x * y])).bezier_patches()
    >>> patches.shape, weights is None
    ((1, 4, 4, 3), True)
    """

    kind: str | tuple[str, str] = "bezier"
    net: np.ndarray | None = None
    patches: np.ndarray | None = None
    closed: tuple[bool, bool] = (False, False)
    weights: np.ndarray | None = None
    tension: float | tuple[float, float] = 0.0
    bias: float | tuple[float, float] = 0.0
    continuity: float | tuple[float, float] = 0.0
    ends: str | tuple[str, str] = "natural"
    color: str = "#c9a66b"
    name: str = ""
    shading: str = "lit"
    min_continuity: str | None = None
    source: dict[str, Any] | None = None
    show_net: bool = False
    isocurves: tuple[int, int] = (0, 0)
    curvature_range: tuple[float, float] | None = None
    show_normals: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.kind, str):
            self.kind = tuple(self.kind)
        self.closed = tuple(bool(c) for c in self.closed)
        self.isocurves = tuple(self.isocurves)
        for name in _SURFACE_PARAMETERS:
            value = getattr(self, name)
            if isinstance(value, (list, tuple, np.ndarray)):
                # NB: a pair (u, v) whose halves agree is the one value files had before.
                pair = tuple(value.tolist() if isinstance(value, np.ndarray) else value)
                setattr(self, name, pair[0] if len(pair) == 2 and pair[0] == pair[1] else pair)
        if self.curvature_range is not None:
            self.curvature_range = tuple(self.curvature_range)
        for name in ("net", "patches", "weights"):
            value = getattr(self, name)
            if value is not None:
                setattr(self, name, np.array(value, dtype=np.float64))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, SurfaceSpec):
            return NotImplemented
        return all(_equal(getattr(self, f.name), getattr(other, f.name)) for f in fields(self))

    @property
    def kinds(self) -> tuple[str, str]:
        """``(kind_u, kind_v)``."""
        return (self.kind, self.kind) if isinstance(self.kind, str) else tuple(self.kind)

    def _parameters(self) -> dict[str, Any]:
        defaults = {"tension": 0.0, "bias": 0.0, "continuity": 0.0, "ends": "natural"}
        used = {f for k in self.kinds for f in REGISTRY[k].fields} if all(
            k in REGISTRY for k in self.kinds) else set()
        return {name: getattr(self, name) for name in _SURFACE_PARAMETERS
                if name in used and getattr(self, name) != defaults[name]}

    def to_surfaces(self, scene: Scene | None = None) -> list[splines.Surface]:
        """The ``splines.Surface`` objects of this spec: one, or one per patch of a set.

        ``scene`` gives the curves of a built-from-curves surface.

        Raises
        ------
        ValueError
            From ``splines`` (net shape, 3m+1 Bezier rows, weights, curves that cannot be
            revolved ...), naming the field (``net[3][1]: ...``, ``source.curves[1]: ...``).

        Examples
        --------
        >>> import numpy as np
        >>> spec = SurfaceSpec("b-spline", np.random.default_rng(0).random((5, 6, 3)))
        >>> [s.patches for s in spec.to_surfaces()]
        [(4, 5)]
        """
        import splines

        if self.source is not None:
            return [_built_surface(self.source, scene)]
        if self.patches is not None:
            weights = self.weights
            if weights is not None and weights.shape != self.patches.shape[:3]:
                raise ValueError(f"weights: expected shape {self.patches.shape[:3]} (one per "
                                 f"patch point), got {weights.shape}")
            return [splines.Surface("bezier", patch,
                                    weights=None if weights is None else weights[n])
                    for n, patch in enumerate(self.patches)]
        if self.net is None:
            raise ValueError("net: missing; a surface needs a net, patches or a source")
        return [splines.Surface(self.kind, self.net, closed=self.closed, weights=self.weights,
                                **self._parameters())]

    def bezier_patches(self, scene: Scene | None = None) -> tuple[np.ndarray, np.ndarray | None]:
        """Every patch as exact bicubic Bezier control points: what the GPU draws.

        Returns
        -------
        patches : (N, 4, 4, 3) float64
            ``[n, a, b]``: point a along u, b along v.
        weights : (N, 4, 4) float64, or None when no patch is rational

        Examples
        --------
        >>> import numpy as np
        >>> spec = SurfaceSpec("catmull-rom", np.random.default_rng(0).random((4, 5, 3)))
        >>> spec.bezier_patches()[0].shape
        (12, 4, 4, 3)
        """
        if self.patches is not None and self.source is None:
            self.to_surfaces(scene)  # NB: the checks only; the patches are already Bezier
            return self.patches.copy(), None if self.weights is None else self.weights.copy()
        surfaces = self.to_surfaces(scene)
        patches = np.concatenate([s.to_bezier().reshape(-1, 4, 4, 3) for s in surfaces])
        if not any(s.weights is not None for s in surfaces):
            return patches, None
        weights = np.concatenate([s.bezier_weights().reshape(-1, 4, 4) for s in surfaces])
        return patches, weights


def _source_curve(scene: Scene | None, source: dict[str, Any], position: int) -> Any:
    indices = source.get("curves", [])
    if position >= len(indices):
        raise ValueError(f"source.curves: {source['op']} needs {position + 1} curves, "
                         f"got {len(indices)}")
    index = int(indices[position])
    if scene is None or index >= len(scene.curves):
        count = 0 if scene is None else len(scene.curves)
        raise ValueError(f"source.curves[{position}]: curve {index} does not exist (the scene "
                         f"has {count})")
    return scene.curves[index].to_curve()


def _built_surface(source: dict[str, Any], scene: Scene | None) -> splines.Surface:
    """A surface made from the scene's curves by ``source["op"]`` (see :class:`SurfaceSpec`)."""
    import splines

    op = source.get("op")
    if op not in SURFACE_OPS:
        raise ValueError(f"source.op: expected one of {', '.join(SURFACE_OPS)}, got {op!r}")
    if op == "revolve":
        axis = source.get("axis", ((0.0, 0.0, 0.0), (0.0, 0.0, 1.0)))
        return splines.revolve(_source_curve(scene, source, 0), axis=axis,
                               angle=source.get("angle", 360.0))
    if op == "extrude":
        if "vector" not in source:
            raise ValueError("source.vector: missing; extrude needs a vector")
        return splines.extrude(_source_curve(scene, source, 0), source["vector"])
    if op == "sweep":
        return splines.sweep(_source_curve(scene, source, 0), _source_curve(scene, source, 1),
                             frames=source.get("frames", "rmf"), twist=source.get("twist", 0.0))
    curves = [_source_curve(scene, source, k) for k in range(len(source.get("curves", [])))]
    try:
        return splines.loft(curves, kind=source.get("kind", "catmull-rom"),
                            closed=source.get("closed", False))
    except ValueError as error:
        raise ValueError(f"source.{error}" if str(error).startswith("curves") else str(error)
                         ) from None


#: Each field of CurveSpec after kind and points, with its default (what files leave out).
_CURVE_DEFAULTS = tuple((f.name, getattr(CurveSpec("natural", np.zeros((1, 2))), f.name))
                        for f in fields(CurveSpec)[2:])


@dataclass
class Camera:
    """How the scene maps to the image.

    ``mode="2d"``: the image shows exactly ``bounds = (x0, y0, x1, y1)`` (x right, y up),
    widened and centred to keep the image's aspect ratio (``aspect="equal"``), or
    stretched to the image (``aspect="fill"``: x and y scaled apart, for data plots such
    as a price series). ``mode="3d"``: an OpenGL
    look-at from ``eye`` to ``target`` with ``up``, perspective with vertical ``fov``
    in degrees, in (0, 180).

    Examples
    --------
    >>> Camera(mode="3d", eye=(4.0, 3.0, 5.0)).target
    (0.0, 0.0, 0.0)
    """

    mode: str = "2d"
    bounds: tuple[float, float, float, float] = (0.0, 0.0, 800.0, 600.0)
    eye: tuple[float, float, float] = (0.0, 0.0, 5.0)
    target: tuple[float, float, float] = (0.0, 0.0, 0.0)
    up: tuple[float, float, float] = (0.0, 1.0, 0.0)
    fov: float = 45.0
    aspect: str = "equal"


@dataclass
class Overlays:
    """Which helpers are drawn with every curve.

    ``control_points``, ``control_graph``, ``legend``, ``grid``, ``axes``, ``halo`` and
    ``depth_fade`` may be None, "automatic": a curve's control points and control graph are
    shown while its keys are sparse on screen (their median spacing at least
    ``viewer.layers.OverlayStyle.auto_key_spacing`` pixels), so that dense data (a traced
    contour, a price series) reads as a curve; ``true`` shows them whatever the density.
    The legend is shown when a curve has a ``name``; the ground grid, the axis gizmo, the
    halos (a background-coloured gap around each stroke, so that a nearer stroke cuts a
    farther one where they cross) and the depth fade (farther strokes fainter) are shown
    in 3D and not in 2D. ``axes`` in 2D draws axes with ticks and labels along the left
    and bottom edges. ``tubes`` draws 3D curves as lit tubes, as wide as their strokes
    at the camera target's distance.

    Examples
    --------
    >>> Overlays(convex_hull=True).control_points is None   # automatic: sparse keys
    True
    >>> Overlays().grid is None     # automatic: on in 3D
    True
    """

    control_points: bool | None = None
    control_graph: bool | None = None
    convex_hull: bool = False
    tangents: bool = False
    curvature_comb: bool = False
    continuity_markers: bool = False
    legend: bool | None = None
    grid: bool | None = None
    axes: bool | None = None
    halo: bool | None = None
    depth_fade: bool | None = None
    tubes: bool = False


@dataclass
class Animation:
    """``splineview animate``: something travels the path ``curve``.

    Without ``object`` a marker ``shape`` of ``size`` pixels is drawn on the frames; with
    ``object`` (``{"curve": i}`` or ``{"surface": j}``) that scene item itself moves, its
    keys placed rigidly by ``R · (p − origin) + position`` and rendered in 3D with depth
    (``docs/animation.md``).

    Parameters
    ----------
    curve : int
        The path: a curve index. Its ``times`` (or, without them, ``duration`` and
        ``speed``) say when it is where; its ``ease_to``/``ease_from`` ease per key.
    duration : float
        Seconds of one pass when the path has no ``times``.
    shape, size : str, float
        The marker (pixels) when there is no ``object``.
    object : dict, optional
        ``{"curve": i}`` or ``{"surface": j}``: the item that moves.
    origin : (dim,) tuple, optional
        The point of the object that rides on the path (default: the centre of its
        keys' bounding box).
    orientation : {"rmf", "frenet", "up", "none"}
        How it turns (``splines.orientation``); "none": it keeps its own orientation.
    up, max_bank, gravity : tuple, float, float
        For ``"up"``: the world's up, the largest bank in degrees (0: none), and gravity in
        scene units per second² (bank = atan(lateral acceleration / gravity)).
    speed : {"keys", "constant"}, optional
        A path without times: keys evenly spaced in time, or constant speed (the default,
        as ``animate`` always did). A path with times runs by its times.
    easing : {"linear", "ease-in", "ease-out", "ease-in-out"}
        Over the whole pass.
    camera_path : int, optional
        A curve the camera flies along (eye on it, looking along its tangent), on its
        own times or this animation's duration.
    rate : float
        Samples per second of the rotation (and of a CSV/JSON table) in exports.

    Examples
    --------
    >>> Animation(shape="circle").duration
    4.0
    >>> Animation(object={"curve": 1}).orientation
    'rmf'
    """

    curve: int = 0
    duration: float = 4.0
    shape: str = "arrow"
    size: float = 16.0
    object: dict[str, int] | None = None
    origin: tuple[float, ...] | None = None
    orientation: str = "rmf"
    up: tuple[float, float, float] = (0.0, 1.0, 0.0)
    max_bank: float = 0.0
    gravity: float = 9.81
    speed: str | None = None
    easing: str = "linear"
    camera_path: int | None = None
    rate: float = 30.0


@dataclass
class Scene:
    """Everything one picture needs: image size, background, camera, overlays, curves.

    Examples
    --------
    >>> scene = Scene(curves=[CurveSpec("catmull-rom", [[0, 0], [100, 80], [200, 0]])])
    >>> scene.to_dict()["curves"][0]["kind"]
    'catmull-rom'
    >>> len(Scene.demo().curves) >= 6
    True
    """

    size: tuple[int, int] = (800, 600)
    background: str = "#ffffff"
    camera: Camera = field(default_factory=Camera)
    overlays: Overlays = field(default_factory=Overlays)
    curves: list[CurveSpec] = field(default_factory=list)
    animation: Animation = field(default_factory=Animation)
    #: Bicubic surfaces (:class:`SurfaceSpec`); drawn before the curves.
    surfaces: list[SurfaceSpec] = field(default_factory=list)

    # ------------------------------------------------------------------ reading

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> Scene:
        """Read and validate a scene file.

        Parameters
        ----------
        path : str or os.PathLike
            A JSON scene file, UTF-8 (a UTF-8 byte-order mark is accepted).

        Returns
        -------
        Scene

        Raises
        ------
        SceneError
            For the first problem, prefixed by ``path``; also when the file cannot be read.

        Examples
        --------
        >>> import tempfile, pathlib
        >>> folder = pathlib.Path(tempfile.mkdtemp())
        >>> Scene.demo().save(folder / "demo.json")
        >>> Scene.load(folder / "demo.json") == Scene.demo()
        True
        """
        source = os.fspath(path)
        return cls.loads(read_source(source), source)

    @classmethod
    def loads(cls, text: str | bytes, source: str = "<string>") -> Scene:
        """Parse and validate scene JSON.

        Parameters
        ----------
        text : str or bytes
            The JSON text; bytes must be UTF-8.
        source : str
            Named at the start of every error message (usually the file name).

        Returns
        -------
        Scene

        Raises
        ------
        SceneError
            Invalid encoding or JSON (with line and column), or invalid content.

        Examples
        --------
        >>> Scene.loads('{"version": 1, "curves": []}').size
        (800, 600)
        """
        if isinstance(text, str):
            try:
                data = text.encode("utf-8")
            except UnicodeEncodeError:  # a lone surrogate: only the careful path names it
                return cls._loads_carefully(text, source)
        else:
            data = bytes(text)
        document = _schema.decode(data, limit("points"))
        if document is None:
            return cls._loads_carefully(data, source)
        try:
            return _build(document)
        except Problem as problem:
            raise _scene_error(source, problem) from None

    @classmethod
    def _loads_carefully(cls, text: str | bytes, source: str) -> Scene:
        """The path of a file that did not decode at once: the standard library's parser
        (line and column of a syntax error, NaN read so that it can be named, keys given
        twice kept), then :meth:`from_dict`."""
        if isinstance(text, bytes | bytearray):
            text = _decode(bytes(text), source)
        text = text.removeprefix("\ufeff")
        try:
            document = json.loads(text, object_pairs_hook=_Object)
        except json.JSONDecodeError as error:
            problem = error.msg
            if not text.strip():
                problem = "the file is empty"
            elif not text[error.pos :].strip():
                problem += " (the text ends too early)"
            elif text.startswith(("//", "/*"), error.pos):
                problem += " (JSON has no comments)"
            elif text[: error.pos].rstrip().endswith(","):
                problem += " (a trailing comma?)"
            raise SceneError(
                f"{source}:{error.lineno}:{error.colno}", "", f"invalid JSON: {problem}"
            ) from None
        except RecursionError:
            raise SceneError(source, "", "invalid JSON: nested too deeply") from None
        except ValueError as error:
            problem = str(error)
            if "int_max_str_digits" in problem:  # Python's guard against huge integer literals
                problem = f"an integer of more than {sys.get_int_max_str_digits()} digits"
            raise SceneError(source, "", f"invalid JSON: {problem}") from None
        return cls.from_dict(document, source)

    @classmethod
    def from_dict(cls, data: Any, source: str = "<dict>") -> Scene:
        """Validate JSON-shaped data (dicts, lists, numbers, strings) and build a Scene.

        Files of an older version are upgraded first (see ``MIGRATIONS``).

        Parameters
        ----------
        data : dict
            As ``json.load`` returns it.
        source : str
            Named at the start of every error message.

        Returns
        -------
        Scene

        Raises
        ------
        SceneError

        Examples
        --------
        >>> Scene.from_dict({"version": 1, "size": [640, 480], "curves": []}).size
        (640, 480)
        """
        try:
            if not isinstance(data, dict):
                raise Problem("", f"expected a JSON object at the top level, got {show(data)}")
            version = _version(data)
            migrated = version < CURRENT_VERSION
            while version < CURRENT_VERSION:
                data, version = MIGRATIONS[version](data), version + 1
            try:
                return _build(_schema.convert(data, limit("points")))
            except Problem as problem:
                if migrated:
                    problem.problem += f" (in the file upgraded to version {CURRENT_VERSION})"
                raise
        except Problem as problem:
            raise _scene_error(source, problem) from None

    # ------------------------------------------------------------------ writing

    def to_dict(self) -> dict[str, Any]:
        """The scene as JSON-ready data of the current version.

        Curve fields at their default value are left out; everything else is written, so
        ``Scene.from_dict(scene.to_dict()) == scene`` exactly.

        Examples
        --------
        >>> Scene().to_dict()["version"]
        1
        """
        return self._file_dict(arrays=False)

    def _file_dict(self, arrays: bool, curves: Sequence[CurveSpec] | None = None
                   ) -> dict[str, Any]:
        """:meth:`to_dict`; with ``arrays=True`` the large float arrays of the curves stay
        numpy arrays (validation checks them in numpy instead of element by element);
        with ``curves``, those instead of all the scene's."""
        camera = {"mode": self.camera.mode}
        camera_defaults = Camera()
        mode_fields = ("bounds",) if self.camera.mode == "2d" else ("eye", "target", "up", "fov")
        for f in fields(Camera)[1:]:
            value = getattr(self.camera, f.name)
            if f.name in mode_fields or value != getattr(camera_defaults, f.name):
                camera[f.name] = _plain(value)
        document = {
            "version": CURRENT_VERSION,
            "size": _plain(self.size),
            "background": self.background,
            "camera": camera,
            # NB: automatic overlays (None) are left out, so files stay as they were.
            "overlays": {f.name: value for f in fields(Overlays)
                         if (value := getattr(self.overlays, f.name)) is not None},
            "curves": [_curve_dict(spec, arrays)
                       for spec in (self.curves if curves is None else curves)],
            # NB: the animation fields added for moving objects only when set, so files
            # without them stay as they were.
            "animation": {
                f.name: _plain(getattr(self.animation, f.name)) for f in fields(Animation)
                if f.name in _ANIMATION_ALWAYS
                or getattr(self.animation, f.name) != getattr(_ANIMATION_DEFAULTS, f.name)
            },
        }
        if self.surfaces:  # NB: absent when empty, so files without surfaces stay as they were
            document["surfaces"] = [_surface_dict(spec) for spec in self.surfaces]
        return document

    def validate(self, source: str = "<scene>") -> None:
        """Raise :class:`SceneError` (naming ``source``: the file the scene was made from,
        ``"<scene>"`` by default) if this scene could not be loaded back from its own file.

        Examples
        --------
        >>> try:
        ...     Scene(curves=[CurveSpec("natural", [[0, 0], [1, 1]], width=-1)]).validate()
        ... except SceneError as error:
        ...     print(error)
        <scene>: curves[0].width: expected a number > 0, got -1.0
        """
        Scene.from_dict(self._file_dict(arrays=True), source)

    def dumps(self, *, validated: bool = False,
              curve_texts: Callable[[int, CurveSpec], str] | None = None) -> str:
        """The scene as JSON text: indented, one point per line, floats exact (``repr``).

        ``validated=True``: the caller has just validated the scene as it is
        (:meth:`viewer.document.Document.dumps` does, per curve changed) and it is not
        checked again. ``curve_texts(index, spec)``: the text of a curve
        (:func:`curve_text` of it; a document keeps it per revision of the curve).

        Raises
        ------
        SceneError
            If the scene is invalid (it is validated first, so no unloadable file is made).

        Examples
        --------
        >>> print(Scene().dumps().splitlines()[1])
          "version": 1,
        """
        if not validated:
            self.validate()
        texts = [curve_text(spec) if curve_texts is None else curve_texts(index, spec)
                 for index, spec in enumerate(self.curves)]
        data = self._file_dict(arrays=False, curves=[])
        token = uuid.uuid4().hex
        data["curves"] = [f"@{token}-{index}@" for index in range(len(texts))]
        text = json.dumps(data, indent=2, allow_nan=False, ensure_ascii=False)
        text = re.sub(_NUMBER_LIST, _one_line, text)
        parts = re.split(f'"@{token}-([0-9]+)@"', text)
        parts[1::2] = [texts[int(index)] for index in parts[1::2]]
        return "".join(parts) + "\n"

    def save(self, path: str | os.PathLike[str], *, validated: bool = False) -> None:
        """Write the scene file atomically, keeping an existing file's permissions.

        The text goes to a temporary file in the same folder, is flushed to disk
        (``fsync``) and renamed over ``path`` (``os.replace``); if anything fails the
        previous file is untouched and the temporary file removed. A symbolic link is
        followed, so the link stays a link.

        Raises
        ------
        SceneError
            If the scene is invalid.
        OSError
            If the file cannot be written (the message names ``path``).

        Examples
        --------
        >>> import tempfile, pathlib
        >>> target = pathlib.Path(tempfile.mkdtemp()) / "scene.json"
        >>> Scene.demo().save(target)
        >>> target.read_text().startswith('{\\n  "version": 1')
        True
        """
        _atomic_write(os.fspath(path), self.dumps(validated=validated).encode("utf-8"))

    def _repr_png_(self) -> bytes | None:
        """Jupyter's image of the scene, from the renderer registered by ``import viewer``.

        NB: the scene model imports nothing that draws; :mod:`viewer.export.notebook`
        registers its offscreen ``repr_png`` here (:data:`PNG_RENDERERS`), so that the
        dependency points from the exports to the data and never back.
        """
        for renderer in PNG_RENDERERS:
            return renderer(self)
        return None

    # ------------------------------------------------------------------ building

    @classmethod
    def from_points(
        cls,
        points: Any,
        kind: str = "catmull-rom",
        size: tuple[int, int] = (800, 600),
        *,
        source: str = "<points>",
        **curve_fields: Any,
    ) -> Scene:
        """A scene of one curve through ``points`` with a camera that frames them.

        Parameters
        ----------
        points : array_like, shape (n, 2) or (n, 3)
            The keys, e.g. from :func:`viewer.scene.points.load_points`.
        kind : str
            One of :data:`KINDS`.
        size : (int, int)
            Image size in pixels.
        source : str
            Named in errors (the points file's name, say).
        **curve_fields
            Further :class:`CurveSpec` fields (``closed=True``, ``tension=0.5`` ...).

        Raises
        ------
        SceneError
            If the resulting scene is invalid (prefixed by ``source``).

        Examples
        --------
        >>> scene = Scene.from_points([[0, 0], [10, 5], [20, 0]], kind="natural")
        >>> scene.camera.bounds[0] < 0 < 20 < scene.camera.bounds[2]
        True
        """
        spec = CurveSpec(kind, points, **curve_fields)
        scene = cls(size=tuple(size), curves=[spec], camera=_framing_camera(spec.points, size))
        return Scene.from_dict(scene._file_dict(arrays=True), source)

    @classmethod
    def demo(cls) -> Scene:
        """The built-in demo: the same seven keys under six kinds, side by side.

        A 3 × 2 grid in one 2D view (1200 × 800 pixels): natural, Catmull-Rom, cardinal
        with tension 0.5 (top row), Kochanek-Bartels with continuity -0.6, Bezier and
        uniform B-spline (bottom row), with control points and control graph shown. The
        middle key is the midpoint of its neighbours, so the two Bezier segments meet C1.

        Examples
        --------
        >>> [curve.kind for curve in Scene.demo().curves][:3]
        ['natural', 'catmull-rom', 'cardinal']
        """
        keys = np.array(
            [[40, 70], [90, 290], [165, 330], [207.5, 190], [250, 50], [320, 110], [350, 320]],
            dtype=np.float64,
        )
        looks = [
            ("natural", "natural", "#1f77b4", {}),
            ("catmull-rom", "catmull-rom", "#ff7f0e", {}),
            ("cardinal", "cardinal t=0.5", "#2ca02c", {"tension": 0.5}),
            ("kochanek-bartels", "kochanek-bartels c=-0.6", "#d62728", {"continuity": -0.6}),
            ("bezier", "bezier", "#9467bd", {}),
            ("b-spline", "b-spline", "#8c564b", {}),
        ]
        curves = []
        for index, (kind, name, color, parameters) in enumerate(looks):
            offset = np.array([400.0 * (index % 3), 400.0 * (1 - index // 3)])
            curves.append(
                CurveSpec(kind, keys + offset, color=color, width=4.0, name=name, **parameters)
            )
        return cls(
            size=(1200, 800),
            background="#fbfbf8",
            camera=Camera(mode="2d", bounds=(0.0, 0.0, 1200.0, 800.0)),
            overlays=Overlays(control_points=True, control_graph=True),
            curves=curves,
            animation=Animation(curve=0, duration=4.0, shape="arrow", size=18.0),
        )


# --------------------------------------------------------------------------- validation


class _Object(dict):
    """A JSON object that remembers keys it saw twice (``json`` keeps only the last)."""

    duplicates: tuple[str, ...] = ()

    def __init__(self, pairs: list[tuple[str, Any]]) -> None:
        super().__init__(pairs)
        if len(self) != len(pairs):
            seen: set[str] = set()
            self.duplicates = tuple(k for k, _ in pairs if k in seen or seen.add(k))


def _decode(data: bytes, source: str) -> str:
    if data.startswith((codecs.BOM_UTF16_LE, codecs.BOM_UTF16_BE)):
        raise SceneError(source, "", "the file is UTF-16 or UTF-32 encoded; save it as UTF-8")
    nul = data.find(b"\x00")
    if nul >= 0:
        line, column = _line_column(data, nul)
        raise SceneError(
            f"{source}:{line}:{column}", "",
            "NUL byte: the file is binary or UTF-16 without a byte-order mark; save it as UTF-8",
        )  # fmt: skip
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as error:
        line, column = _line_column(data, error.start)
        raise SceneError(
            f"{source}:{line}:{column}", "",
            f"not valid UTF-8 (byte 0x{data[error.start]:02x}); save the file as UTF-8",
        ) from None  # fmt: skip


def _line_column(data: bytes, offset: int) -> tuple[int, int]:
    line_start = data.rfind(b"\n", 0, offset) + 1
    return data.count(b"\n", 0, offset) + 1, offset - line_start + 1


def _version(data: dict[str, Any]) -> int:
    if "version" not in data:
        raise Problem("version", f'missing; a scene file starts with "version": {CURRENT_VERSION}')
    version = data["version"]
    if not isinstance(version, int) or isinstance(version, bool):
        raise Problem("version", f"expected an integer, got {show(version)}")
    if version > CURRENT_VERSION:
        raise Problem(
            "version",
            f"version {version} is newer than this splineview reads (0 to {CURRENT_VERSION});"
            " upgrade splineview",
        )
    if version < 0:
        raise Problem("version", f"expected 0 to {CURRENT_VERSION}, got {version}")
    return version


_ANIMATION_ALWAYS = ("curve", "duration", "shape", "size")
_ANIMATION_DEFAULTS = Animation()


def _plain(value: Any) -> Any:
    """numpy arrays, tuples and numpy scalars as JSON-ready Python values."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, tuple | list):
        return [_plain(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value


def _surface_dict(spec: SurfaceSpec) -> dict[str, Any]:
    defaults = SurfaceSpec()
    data: dict[str, Any] = {"kind": _plain(spec.kind)}
    for f in fields(SurfaceSpec)[1:]:
        value = getattr(spec, f.name)
        if value is not None and (f.name in ("color",) or not _equal(value, getattr(defaults,
                                                                                      f.name))):
            data[f.name] = _plain(value)
    return data


def _curve_dict(spec: CurveSpec, arrays: bool = False) -> dict[str, Any]:
    def plain(value: Any) -> Any:
        if arrays and _schema.is_bulk_array(value):
            return value
        return _plain(value)

    data: dict[str, Any] = {"kind": spec.kind, "points": plain(spec.points)}
    for name, default in _CURVE_DEFAULTS:
        value = getattr(spec, name)
        if name in ("closed", "color", "width") or not _equal(value, default):
            data[name] = plain(value)
    return data


#: A list of numbers that json's indenting encoder spread over several lines.
_NUMBER_LIST = re.compile(r"\[\s+([-+.0-9eE,\s]*?)\s+\]")


def curve_text(spec: CurveSpec) -> str:
    """The text of one curve in a scene file (:meth:`Scene.dumps` joins them), indented
    for its place in the file's ``curves`` list.

    Examples
    --------
    >>> print(curve_text(CurveSpec("bezier", [[0, 0], [1, 2], [3, 2], [4, 0]])))
    {
          "kind": "bezier",
          "points": [
            [0.0, 0.0],
            [1.0, 2.0],
            [3.0, 2.0],
            [4.0, 0.0]
          ],
          "closed": false,
          "color": "#1f77b4",
          "width": 3.0
        }
    """
    curve = _curve_dict(spec)
    # NB: json's indenting encoder is pure Python; the point arrays, which can hold
    # millions of rows, are encoded by msgspec instead (floats exact, as repr) and
    # spliced in.
    token = uuid.uuid4().hex
    arrays: list[str] = []
    for name, value in curve.items():
        if isinstance(value, list) and value and (isinstance(value[0], list) or len(value) > 8):
            text = msgspec.json.encode(value).decode().replace(",", ", ")
            if isinstance(value[0], list):
                text = text.replace("], [", "],\n        [")
                text = "[\n        " + text[1:-1] + "\n      ]"
            curve[name] = f"@{token}-{len(arrays)}@"
            arrays.append(text)
    text = json.dumps(curve, indent=2, allow_nan=False, ensure_ascii=False)
    # Its place in the file: two levels down (the scene, its curves).
    text = re.sub(_NUMBER_LIST, _one_line, text.replace("\n", "\n    "))
    parts = re.split(f'"@{token}-([0-9]+)@"', text)
    parts[1::2] = [arrays[int(index)] for index in parts[1::2]]
    return "".join(parts)


def _one_line(match: re.Match[str]) -> str:
    return "[" + re.sub(r",\s+", ", ", match.group(1)) + "]"


def _framing_camera(points: np.ndarray, size: tuple[int, int]) -> Camera:
    """A camera that shows ``points`` with a margin: 2D keys in a 2D view, 3D ones in a
    3D view from above and to the side (:func:`viewer.camera.frame_bounds`,
    :func:`viewer.camera.frame_eye`, the framing of the window's ``f`` too).

    The default for a scene file without a camera, and for :meth:`Scene.from_points`.
    """
    from viewer.camera import frame_bounds, frame_eye

    points = np.asarray(points, dtype=np.float64)
    try:
        if points.shape[1] == 2:
            return Camera(mode="2d", bounds=frame_bounds(points, size))
        eye, target = frame_eye(points, size)
    except (ValueError, IndexError):   # no finite key, or not (n, 2) / (n, 3)
        return Camera()
    return Camera(mode="3d", eye=eye, target=target, up=(0.0, 1.0, 0.0), fov=45.0)


def _keys_of(scene: Scene) -> np.ndarray:
    """Every key of the scene's curves and every control point of its surfaces, (n, 3)
    when any is 3D, else (n, 2)."""
    arrays = [np.asarray(spec.points, dtype=np.float64) for spec in scene.curves]
    for spec in getattr(scene, "surfaces", None) or ():
        net = spec.net if spec.net is not None else spec.patches
        if net is None:
            try:   # built from the scene's curves: its Bezier form
                net = spec.bezier_patches(scene)[0]
            except (ValueError, TypeError):
                continue
        arrays.append(np.asarray(net, dtype=np.float64).reshape(-1, 3))
    dim = max(a.shape[1] for a in arrays)
    return np.concatenate([np.pad(a, ((0, 0), (0, dim - a.shape[1]))) for a in arrays])


# --------------------------------------------------------------------------- from the file types


def _build(document: Any, built: Mapping[int, Any] | None = None) -> Scene:
    """The Scene of a decoded file, after the checks that span fields (``built``: curve
    index → its curve, known to build, checked without building it again).

    Raises
    ------
    Problem
    """
    scene = Scene()
    given = _schema.given(document)
    if "size" in given:
        scene.size = given["size"]
    if "background" in given:
        scene.background = _color(given["background"], "background")
    if "camera" in given:
        scene.camera = _camera(Camera(**_schema.given(given["camera"])))
    if "overlays" in given:
        scene.overlays = Overlays(**_schema.given(given["overlays"]))
    scene.curves = _curves(document.curves, built)
    total, most = sum(len(spec.points) for spec in scene.curves), limit("scene_points")
    if total > most:
        raise _limit_problem("curves", f"{total} points in all is more than the limit of "
                                   f"{most} for one scene", "scene_points")
    if "animation" in given:
        scene.animation = _animation(_schema.given(given["animation"]))
    if "surfaces" in given:
        scene.surfaces = _surfaces(given["surfaces"], scene)
    if "camera" not in given and (scene.curves or getattr(scene, "surfaces", None)):
        # NB: the default camera shows (0, 0)-(800, 600): keys elsewhere, or a few units
        # across, were a dot in a corner. A file without a camera shows its keys framed
        # (and its surfaces' control points).
        scene.camera = _framing_camera(_keys_of(scene), scene.size)
    if scene.curves and scene.animation.curve >= len(scene.curves):
        raise Problem(
            "animation.curve",
            f"curve {scene.animation.curve} does not exist (the scene has {len(scene.curves)})",
        )
    _animation_consistency(scene)
    return scene


def _animation(given: dict[str, Any]) -> Animation:
    if given.get("object") is not None:
        chosen = _schema.given(given["object"])
        if len(chosen) != 1:
            raise Problem("animation.object",
                           'expected {"curve": index} or {"surface": index}, one of them')
        given["object"] = chosen
    for key in ("origin",):
        if given.get(key) is not None:
            given[key] = tuple(given[key])
    return Animation(**given)


def _animation_consistency(scene: Scene) -> None:
    """Indices and timing of the animation against the scene's curves (and surfaces)."""
    animation = scene.animation
    moving = animation.object or {}
    for kind, items in (("curve", scene.curves), ("surface", getattr(scene, "surfaces", []))):
        if kind in moving and moving[kind] >= len(items):
            raise Problem(f"animation.object.{kind}",
                           f"{kind} {moving[kind]} does not exist (the scene has "
                           f"{len(items)} {kind}{'s' * (len(items) != 1)})")
    if animation.orientation == "up" and not any(animation.up):
        raise Problem("animation.up", "expected a direction, got [0, 0, 0]")
    if animation.camera_path is not None and animation.camera_path >= len(scene.curves):
        raise Problem("animation.camera_path",
                       f"curve {animation.camera_path} does not exist (the scene has "
                       f"{len(scene.curves)})")
    if (scene.curves and animation.speed == "constant"
            and scene.curves[animation.curve].times is not None):
        raise Problem("animation.speed",
                       f'"constant" is for a path without times, and curves[{animation.curve}] '
                       "has times (they say how fast it goes)")


def _camera(camera: Camera) -> Camera:
    x0, y0, x1, y1 = camera.bounds
    if not (x0 < x1 and y0 < y1):
        raise Problem("camera.bounds", f"expected x0 < x1 and y0 < y1, got {list(camera.bounds)}")
    if camera.mode == "3d":
        view = np.subtract(camera.target, camera.eye)
        if not np.any(view):
            raise Problem("camera.target", "coincides with camera.eye")
        if not np.any(camera.up) or np.linalg.norm(np.cross(view, camera.up)) <= 1e-12 * (
            np.linalg.norm(view) * np.linalg.norm(camera.up)
        ):
            raise Problem("camera.up", f"parallel to the view direction, got {list(camera.up)}")
    return camera


def _color(value: str, where: str) -> str:
    try:
        parse_color(value)
    except ValueError as error:
        raise Problem(where, str(error)) from None
    return value


def _finite(array: np.ndarray, where: str) -> None:
    finite = np.isfinite(array)
    if not finite.all():
        index = np.argwhere(~finite)[0]
        raise Problem(where + "".join(f"[{i}]" for i in index),
                       f"expected a finite number, got {show(float(array[tuple(index)]))}")


def _same_length(rows: Any, where: str, dim: int) -> None:
    if isinstance(rows, np.ndarray):  # a bulk array: one shape, values checked here
        if rows.shape[1:] != (dim,):
            raise Problem(f"{where}[0]", f"expected {dim} numbers, got {show(rows[0].tolist())}")
        _finite(rows, where)
    elif set(map(len, rows)) != {dim}:
        index = next(i for i, row in enumerate(rows) if len(row) != dim)
        raise Problem(f"{where}[{index}]", f"expected {dim} numbers, got {show(rows[index])}")


def _curve(curve: Any, where: str, built: Any = None) -> CurveSpec:
    kind = curve.__struct_config__.tag
    given = _schema.given(curve)
    rows = given.pop("points")
    dim = len(rows[0])
    _same_length(rows, f"{where}.points", dim)
    for key in ("tension", "bias", "continuity", "times", "ease_to", "ease_from"):
        if isinstance(given.get(key), np.ndarray):
            _finite(given[key], f"{where}.{key}")
    most = limit("points")
    if len(rows) > most:
        raise _limit_problem(f"{where}.points",
                                   f"{len(rows)} points is more than the limit of {most}", "points")
    for key in ("start_tangent", "end_tangent"):
        if given.get(key) is not None and len(given[key]) != dim:
            raise Problem(f"{where}.{key}",
                           f"expected {dim} numbers, got {show(given[key])}")
    for key in ("tangents", "tangents_in", "tangents_out"):
        if given.get(key) is not None:
            _same_length(given[key], f"{where}.{key}", dim)
    if "name" in given:
        _unicode(given["name"], f"{where}.name")
    if "color" in given:
        _color(given["color"], f"{where}.color")
    spec = CurveSpec(kind, np.asarray(rows, dtype=np.float64),
                     **{k: v for k, v in given.items() if v is not None})
    _curve_consistency(spec, given, where)
    try:
        curve = spec.to_curve() if built is None else built
        _timing_consistency(spec, curve)
    except (ValueError, ArithmeticError) as error:
        raise Problem(*_place_kind_error(where, str(error))) from None
    if built is None:
        _keep_build(spec, curve)
    return spec


def _curves(documents: list[Any], built: Mapping[int, Any] | None) -> list[CurveSpec]:
    """The curves of a decoded file. Curves of one kind, key count and scalar parameters
    are checked and built together (:func:`_stacked_curves`); on any problem every curve
    is read again on its own (:func:`_curve`), so the error is the first one in the file's
    order, worded and located as one curve's check words it (``curves[8123].points[3]``)."""
    if not built:
        try:
            with paused_collection():
                specs = _stacked_curves(documents)
        except (Problem, ValueError, ArithmeticError, TypeError):
            specs = None
        if specs is not None:
            return specs
    built = built or {}
    return [_curve(curve, f"curves[{i}]", built.get(i)) for i, curve in enumerate(documents)]


#: Kind fields a stacked group shares (part of the group's key, scalars only).
#: (Eases: a number here; per joint, a list, the curve is read on its own.)
_GROUP_FIELDS = ("closed", "ends", "tension", "bias", "continuity", "alpha", "ease_to",
                 "ease_from")
#: Fields of each curve of a stacked group, checked once per distinct value.
_LOOK_FIELDS = ("color", "width", "name", "min_continuity")
#: The CurveSpec of a curve that gives no field but its kind and points.
_SPEC_DEFAULTS = {f.name: f.default for f in fields(CurveSpec)}
#: Per file Struct type: the position of points, the names of the group fields and a
#: getter of their values (a tuple), the positions and names of the look fields, and a
#: getter of the fields the stacked path does not take (tangents, times: a curve giving
#: one is read on its own) with their number.
_STRUCT_LAYOUTS: dict[type, tuple] = {}


def _getter(positions: Sequence[int]) -> Callable[[tuple], tuple]:
    """A function of a tuple giving the tuple of its items at ``positions``."""
    if len(positions) > 1:
        return operator.itemgetter(*positions)
    return lambda values: tuple(values[i] for i in positions)


def _struct_layout(struct_type: type) -> tuple:
    layout = _STRUCT_LAYOUTS.get(struct_type)
    if layout is None:
        names = struct_type.__struct_fields__
        group = [i for i, n in enumerate(names) if n in _GROUP_FIELDS]
        others = [i for i, n in enumerate(names)
                  if n not in _GROUP_FIELDS + _LOOK_FIELDS + ("points",)]
        layout = (names.index("points"), tuple(names[i] for i in group), _getter(group),
                  tuple((i, n) for i, n in enumerate(names) if n in _LOOK_FIELDS),
                  _getter(others), len(others))
        _STRUCT_LAYOUTS[struct_type] = layout
    return layout


def _stacked_curves(documents: list[Any]) -> list[CurveSpec] | None:
    """:func:`_curve` of every curve, with the work done once per group of curves of one
    kind, key count, dimension and scalar kind parameters: their keys stacked and checked
    in one array, built by :func:`splines.batched.build_many`, each distinct colour
    and name checked once. A curve that gives a field this path does not check (tangents,
    times, per-key parameters) is read on its own (:func:`_curve`); None when the file's
    curves should all be (a key count over the limit, a value not finite).

    Raises
    ------
    Problem, ValueError, ArithmeticError, TypeError
        Anything wrong; the caller reads the curves one by one to word it.
    """
    from splines.batched import build_many

    unset = msgspec.UNSET
    astuple = msgspec.structs.astuple
    groups: dict[tuple, list[int]] = {}
    values = [astuple(curve) for curve in documents]
    specs: list[Any] = [None] * len(documents)
    for index, curve in enumerate(documents):
        points_at, _, group_of, _, others_of, others = _struct_layout(type(curve))
        given = values[index]
        try:
            if others_of(given).count(unset) != others:
                raise TypeError
            points = given[points_at]
            # NB: a per-key parameter (a list) is no dict key: TypeError too.
            groups.setdefault((type(curve), len(points), len(points[0]), group_of(given)),
                              []).append(index)
        except TypeError:
            # Tangents, times, per-key parameters: this curve's own checks.
            specs[index] = _curve(curve, f"curves[{index}]")
    most = limit("points")
    for (struct_type, count, _, group_values), members in groups.items():
        points_at, group_names, _, look_fields, _, _ = _struct_layout(struct_type)
        if count > most:
            return None
        kind = struct_type.__struct_config__.tag
        keys = np.array([values[i][points_at] for i in members], dtype=np.float64)
        if keys.ndim != 3 or not np.isfinite(keys).all():
            return None
        shared = {name: value for name, value in zip(group_names, group_values, strict=True)
                  if value is not unset}
        template = {**_SPEC_DEFAULTS, "kind": kind, **shared}
        _curve_consistency(CurveSpec(kind, keys[0], **shared), shared, f"curves[{members[0]}]")
        # NB: as CurveSpec.to_curve: an overflow is check_representable's to report.
        with np.errstate(over="ignore", invalid="ignore"):
            curves = build_many(kind, keys, **{name: shared[name]
                                               for name in KIND_FIELDS[kind] if name in shared})
        for i, name in look_fields:
            if name in ("color", "name"):   # each distinct value once
                check = _color if name == "color" else _unicode
                for value in {values[index][i] for index in members} - {unset, None}:
                    check(value, f"curves[{members[0]}].{name}")
        for position, index in enumerate(members):
            given = values[index]
            looks = {name: given[i] for i, name in look_fields
                     if given[i] is not unset and given[i] is not None}
            spec = CurveSpec.__new__(CurveSpec)
            vars(spec).update(template, points=keys[position], **looks)
            specs[index] = spec
            _keep_build(spec, curves[position])
    return specs


def _keep_build(spec: CurveSpec, curve: Any) -> None:
    """Keep the curve built to validate ``spec`` for the first Document that reads the
    spec (:func:`kept_build`), which would otherwise build it again."""
    key = id(spec)
    _KEPT_BUILDS[key] = (weakref.ref(spec, lambda _, key=key: _KEPT_BUILDS.pop(key, None)),
                         dict(vars(spec)), curve)


def _surfaces(documents: list[Any], scene: Scene) -> list[SurfaceSpec]:
    """The surfaces of a decoded file, each built once to check it (errors located)."""
    specs, total = [], 0
    most, most_total = limit("surface_patches"), limit("scene_patches")
    for index, document in enumerate(documents):
        where = f"surfaces[{index}]"
        given = _schema.given(document)
        forms = [name for name in ("net", "patches", "source") if name in given]
        if len(forms) != 1:
            raise Problem(where, "give exactly one of net, patches or source, got "
                           + (", ".join(forms) if forms else "none"))
        if "source" in given:
            source = {k: _plain(v) for k, v in _schema.given(given["source"]).items()}
            given["source"] = source
        if "patches" in given and given.get("kind", BEZIER_KIND) != BEZIER_KIND:
            raise Problem(f"{where}.kind", "a patch set is bicubic Bezier: kind \"bezier\"")
        if "net" in given:
            columns = len(given["net"][0])
            for i, row in enumerate(given["net"]):
                if len(row) != columns:
                    raise Problem(f"{where}.net[{i}]", f"expected {columns} points (as row 0 "
                                   f"has), got {len(row)}")
        if "name" in given:
            _unicode(given["name"], f"{where}.name")
        if "color" in given:
            _color(given["color"], f"{where}.color")
        if "weights" in given:
            _weight_shape(given, where)
        if given.get("curvature_range") is not None:
            low, high = given["curvature_range"]
            if not low < high:
                raise Problem(f"{where}.curvature_range", f"expected [low, high] with low < "
                              f"high, got [{float(low)!r}, {float(high)!r}]")
        kind = given.pop("kind", "bezier")
        spec = SurfaceSpec(kind, **{k: v for k, v in given.items() if v is not None})
        try:
            surfaces = spec.to_surfaces(scene)
        except (ValueError, ArithmeticError) as error:
            raise Problem(*_place_surface_error(where, str(error))) from None
        count = sum(s.patches[0] * s.patches[1] for s in surfaces)
        if count > most:
            raise _limit_problem(where, f"{count} patches is more than the limit of {most}",
                                 "surface_patches")
        total += count
        if total > most_total:
            raise _limit_problem("surfaces", f"{total} patches in all is more than the limit of "
                                 f"{most_total} for one scene", "scene_patches")
        specs.append(spec)
    return specs


def _weight_shape(given: dict[str, Any], where: str) -> None:
    """``weights`` shaped like the net (rows × cols numbers) or the patches (N × 4 × 4)."""
    weights = given["weights"]
    if "net" in given:
        net = given["net"]
        if len(weights) != len(net):
            raise Problem(f"{where}.weights", f"expected {len(net)} rows (one per net row), "
                           f"got {len(weights)}")
        for i, (row, net_row) in enumerate(zip(weights, net, strict=True)):
            if len(row) != len(net_row) or not all(is_number(w) for w in row):
                raise Problem(f"{where}.weights[{i}]",
                               f"expected {len(net_row)} numbers, got {show(row)}")
    elif "patches" in given:
        if len(weights) != len(given["patches"]):
            raise Problem(f"{where}.weights", f"expected {len(given['patches'])} 4 x 4 lists "
                           f"(one per patch), got {len(weights)}")
        for n, patch in enumerate(weights):
            if len(patch) != 4 or any(is_number(row) for row in patch):
                raise Problem(f"{where}.weights[{n}]", "expected 4 rows of 4 numbers")
    else:
        raise Problem(f"{where}.weights", "a surface built from curves takes their weights")


def _place_surface_error(where: str, message: str) -> tuple[str, str]:
    """Move a leading ``"net[3][1]: "`` (any surface field, with indices) into the path."""
    match = re.match(r"([a-z_]+)((?:\[\d+\])*(?:\.[a-z_]+(?:\[\d+\])*)?)(?: \([uv]\))?: (.*)",
                     message, re.DOTALL)
    if match and match.group(1) in SURFACE_FIELDS:
        return f"{where}.{match.group(1)}{match.group(2)}", match.group(3)
    return where, message


def _timing_consistency(spec: CurveSpec, curve: splines.Curve) -> None:
    """A path's times and per-key eases against its joints (ValueError naming the field)."""
    from splines import timing

    count = timing.joint_count(curve)
    if spec.times is not None:
        timing.check_times(spec.times, count)
    for name in ("ease_to", "ease_from"):
        value = getattr(spec, name)
        if isinstance(value, np.ndarray) and value.shape != (count,):
            raise ValueError(f"{name}: expected a number or {count} numbers (one per time of "
                             f"the path: its segments + 1), got {value.size}")


#: id(spec) -> (a weak reference to the spec, its fields when built, the curve the loader
#: built to validate it). NB: specs are unhashable (they compare by value); an entry goes
#: when its spec does, before the id can be another's.
_KEPT_BUILDS: dict[int, tuple[Any, dict[str, Any], Any]] = {}


def kept_build(spec: CurveSpec) -> Any:
    """The curve the loader built while validating ``spec`` (given once: it is let go
    here), or None if there is none or a field of ``spec`` was set since. Keys written in
    place are the caller's to compare (:class:`viewer.document.Document` does, for all
    curves at once)."""
    kept = _KEPT_BUILDS.pop(id(spec), None)
    if kept is None or kept[0]() is not spec:
        return None
    _, fields_then, curve = kept
    now = vars(spec)
    # NB: every value by identity (the kept dict holds them, so no id is reused), in C.
    if fields_then.keys() != now.keys() or not all(
            map(operator.is_, fields_then.values(), now.values())):
        return None
    return curve


def validate_scene(scene: Scene, source: str, *, built: Mapping[int, Any] | None = None
                   ) -> None:
    """:meth:`Scene.validate` of ``scene`` building none of the curves in ``built`` (curve
    index → its curve, built from the spec as it is: a curve that builds passes the kind's
    own checks, and the others are made with it).

    Raises
    ------
    SceneError
        As :meth:`Scene.validate` raises it.
    """
    try:
        _build(_schema.convert(scene._file_dict(arrays=True), limit("points")), built)
    except Problem as problem:
        raise _scene_error(source, problem) from None


def _unicode(value: str, where: str) -> None:
    try:
        value.encode("utf-8")
    except UnicodeEncodeError:  # "\ud800" is valid JSON but no Unicode text
        raise Problem(where, f"not valid Unicode (a lone surrogate), got {show(value)}") from None


_END_FIELDS = ("ends", "start_tangent", "end_tangent")


def _place_kind_error(where: str, message: str) -> tuple[str, str]:
    """Move a leading ``"field[3]: "`` of a kind constructor's message into the JSON path."""
    match = re.match(r"([a-z_]+)((?:\[\d+\])*): (.*)", message, re.DOTALL)
    if match and match.group(1) in _schema.CURVE_FIELDS:
        return f"{where}.{match.group(1)}{match.group(2)}", match.group(3)
    return where, message


def _curve_consistency(spec: CurveSpec, given: dict[str, Any], where: str) -> None:
    """Checks across fields that do not need the spline math."""
    if spec.closed:
        for key in _END_FIELDS:
            if given.get(key) not in (None, "natural"):
                raise Problem(f"{where}.{key}", "a closed curve has no ends; remove this field")
    clamped = spec.ends == "clamped"
    for key in ("start_tangent", "end_tangent"):
        present = getattr(spec, key) is not None
        if present and not clamped:
            raise Problem(f"{where}.{key}", 'only used with "ends": "clamped"')
        if clamped and not present:
            raise Problem(f"{where}.{key}", 'missing; "ends": "clamped" needs both end tangents')
    if spec.tangents is not None and (
        spec.tangents_in is not None or spec.tangents_out is not None
    ):
        key = "tangents_in" if spec.tangents_in is not None else "tangents_out"
        raise Problem(f"{where}.{key}", "give either tangents or tangents_in and tangents_out")
    if (
        REGISTRY[spec.kind].takes("tangents")
        and spec.tangents is None
        and spec.tangents_in is None is spec.tangents_out
    ):
        raise Problem(
            f"{where}.tangents", "missing; hermite needs tangents, or tangents_in and tangents_out"
        )
    if (spec.tangents_in is None) != (spec.tangents_out is None):
        missing = "tangents_in" if spec.tangents_in is None else "tangents_out"
        raise Problem(f"{where}.{missing}", "missing; tangents_in and tangents_out go together")


# --------------------------------------------------------------------------- migrations


_V0_KINDS = {
    "natural": "natural", "hermite": "hermite", "cardinal": "cardinal",
    "catmull_rom": "catmull-rom", "kochanek_bartels": "kochanek-bartels",
    "bezier": "bezier", "b_spline": "b-spline",
}  # fmt: skip
_V0_RENAMES = {"type": "kind", "keys": "points", "colour": "color", "thickness": "width"}
_V0_OVERLAYS = {
    "show_points": "control_points", "show_polygon": "control_graph", "show_hull": "convex_hull",
}  # fmt: skip


def _migrate_v0(data: dict[str, Any]) -> dict[str, Any]:
    """Version 0 (the prototype's files) → version 1.

    Version 0 had ``width`` / ``height`` instead of ``size`` and a pixel-space 2D view (no
    camera), ``show_points`` / ``show_polygon`` / ``show_hull`` instead of ``overlays``, and
    curves with ``type`` (snake_case kind names), ``keys``, ``colour`` and ``thickness``.
    Anything else is passed on, so that version 1's validation reports it.
    """
    upgraded: dict[str, Any] = {"version": 1}
    overlays: dict[str, Any] = {}
    for key, value in data.items():
        if key in _V0_OVERLAYS:
            overlays[_V0_OVERLAYS[key]] = value
        elif key not in ("version", "width", "height"):
            upgraded[key] = value
    if "width" in data or "height" in data:
        width, height = data.get("width", 800), data.get("height", 600)
        upgraded["size"] = [width, height]
        if is_number(width) and is_number(height):
            upgraded.setdefault("camera", {"mode": "2d", "bounds": [0, 0, width, height]})
    if overlays:
        upgraded["overlays"] = overlays
    if isinstance(upgraded.get("curves"), list):
        upgraded["curves"] = [_migrate_v0_curve(c) for c in upgraded["curves"]]
    return upgraded


def _migrate_v0_curve(curve: Any) -> Any:
    if not isinstance(curve, dict):
        return curve
    upgraded = {_V0_RENAMES.get(key, key): value for key, value in curve.items()}
    kind = upgraded.get("kind")
    if isinstance(kind, str):
        upgraded["kind"] = _V0_KINDS.get(kind, kind)
    return upgraded


#: ``MIGRATIONS[v]`` turns a version-``v`` document into a version-``v + 1`` one.
MIGRATIONS = {0: _migrate_v0}


# --------------------------------------------------------------------------- atomic save


def _current_umask() -> int:
    mask = os.umask(0o022)  # NB: reading the umask means setting it; restore at once.
    os.umask(mask)
    return mask


def _atomic_write(path: str, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically: temp file beside it, fsync, ``os.replace``."""
    target = os.path.realpath(path)
    folder = os.path.dirname(target)
    try:
        previous: os.stat_result | None = os.stat(target)
    except FileNotFoundError:
        previous = None
    mode = stat.S_IMODE(previous.st_mode) if previous else 0o666 & ~_current_umask()
    try:
        descriptor, temporary = tempfile.mkstemp(
            prefix=f".{os.path.basename(target)}.", suffix=".tmp", dir=folder
        )
    except OSError as error:
        raise OSError(error.errno, f"cannot save scene: {error.strerror}", path) from error
    try:
        try:
            view = memoryview(data)
            while view:
                view = view[os.write(descriptor, view) :]
            os.fsync(descriptor)
        finally:
            os.close(descriptor)
        os.chmod(temporary, mode)
        if previous is not None and hasattr(os, "chown"):
            with contextlib.suppress(OSError):  # only the owner or root may keep the group
                os.chown(temporary, previous.st_uid, previous.st_gid)
        os.replace(temporary, target)
    except BaseException as error:
        with contextlib.suppress(OSError):
            os.unlink(temporary)
        if isinstance(error, OSError):
            raise OSError(error.errno, f"cannot save scene: {error.strerror}", path) from error
        raise
    with contextlib.suppress(OSError):  # make the rename itself durable (POSIX only)
        directory = os.open(folder, os.O_RDONLY)
        try:
            os.fsync(directory)
        finally:
            os.close(directory)

