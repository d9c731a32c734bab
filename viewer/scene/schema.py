"""The scene file format, defined once: msgspec Structs that decode, validate and document it.

Every field of a scene file is declared here, with its type and range, as a
:class:`msgspec.Struct`; the kinds' curve objects are made from :data:`splines.registry.REGISTRY`
(which fields a kind takes, which end conditions), one Struct per kind, joined as a union
tagged by ``"kind"``. The same declarations serve three readers:

- **Loading** (:func:`decode`): ``msgspec.json.decode`` parses and type-checks the file in
  one C pass straight into the Structs; :mod:`viewer.scene.model` then makes the in-memory
  dataclasses (:class:`viewer.scene.Scene` ...) and runs the checks that span fields (the
  camera's geometry, the end tangents that go with ``"ends": "clamped"``, the kind's
  constructor).
- **Messages** (:func:`convert`): when decoding fails, the model parses the text again with
  the standard library (``json`` gives line and column for a syntax error, reads ``NaN``
  so that it can be named, and keeps a key given twice) and this module checks it with
  ``msgspec.convert``; its error carries the JSON path, and :func:`explain` words the
  problem from the declared type at that path and the value found there: ``scene.json:
  curves[2].points[7]: expected 3 numbers, got "abc"``. The words a field needs
  (``"camera mode"``, ``"pixels"``) sit in its ``Meta(extra=...)``.
- **JSON Schema** (:func:`viewer.scene.schema_file.json_schema`, committed as
  ``docs/scene.schema.json``) for editors: ``msgspec.json.schema`` of the same Structs, with
  the defaults of the dataclasses.

Fields that a file may leave out default to ``UNSET`` here: the defaults themselves live
once, in the dataclasses of :mod:`viewer.scene.model`.

Example
-------
>>> document = decode(b'{"version": 1, "curves": [{"kind": "natural",'
...                   b' "points": [[0, 0], [1, 1]]}]}', max_points=100)
>>> type(document.curves[0]).__name__, document.curves[0].points
('NaturalCurve', [(0.0, 0.0), (1.0, 1.0)])
"""

from __future__ import annotations

import difflib
import functools
import inspect
import json
import math
import re
import sys
from typing import Annotated, Any, Literal, TypeVar, Union

import msgspec
import msgspec.inspect as mi
import numpy as np
from msgspec import UNSET, Meta, Struct, UnsetType

from splines.registry import KIND_NAMES, REGISTRY, KindInfo

__all__ = ["CURVE_FIELDS", "Problem", "SceneError", "convert", "decode", "explain", "given",
           "is_number", "parse_color", "scene_type", "show"]

# --------------------------------------------------------------------------- shared with the model

#: The version :meth:`Scene.dumps` writes; files of versions 0 .. CURRENT_VERSION load.
CURRENT_VERSION = 1
#: Kind names, as in files and on the command line.
KINDS = KIND_NAMES
CONTINUITY_ORDERS = ("C0", "C1", "C2", "G0", "G1", "G2")
ANIMATION_SHAPES = ("arrow", "circle", "square", "triangle")
#: ``camera.aspect``: keep the scene's aspect ratio (widen the bounds) or stretch them.
CAMERA_ASPECTS = ("equal", "fill")

#: Largest image side, and largest line width / marker size, in pixels.
MAX_IMAGE_SIDE = 16384
MAX_WIDTH_PX = 1000.0
#: Fields of a curve object, in the order of :class:`viewer.scene.CurveSpec`'s fields.
CURVE_FIELDS = (
    "kind", "points", "closed", "ends", "start_tangent", "end_tangent", "tension", "bias",
    "continuity", "alpha", "tangents", "tangents_in", "tangents_out", "color", "width",
    "name", "min_continuity", "times", "ease_to", "ease_from",
)  # fmt: skip
#: ``animation.orientation``: how the moving object turns (``splines.orientation``; "none"
#: keeps it unrotated).
ORIENTATIONS = ("rmf", "frenet", "up", "none")
#: ``animation.speed`` of a path without times; ``animation.easing`` of the whole pass.
SPEEDS = ("keys", "constant")
EASINGS = ("linear", "ease-in", "ease-out", "ease-in-out")

#: Colour names accepted beside "#rrggbb" and "#rrggbbaa" (CSS values).
COLOR_NAMES = {
    "black": "#000000", "white": "#ffffff", "gray": "#808080", "grey": "#808080",
    "lightgray": "#d3d3d3", "darkgray": "#a9a9a9", "red": "#ff0000", "green": "#008000",
    "blue": "#0000ff", "orange": "#ffa500", "purple": "#800080", "brown": "#a52a2a",
    "pink": "#ffc0cb", "yellow": "#ffff00", "cyan": "#00ffff", "magenta": "#ff00ff",
    "navy": "#000080", "teal": "#008080", "olive": "#808000", "maroon": "#800000",
    "transparent": "#00000000",
}  # fmt: skip
_HEX_COLOR = re.compile(r"#(?:[0-9a-fA-F]{6}|[0-9a-fA-F]{8})\Z")


class SceneError(ValueError):
    """A scene file or scene dict that cannot be loaded.

    The message reads ``"<source>: <place>: <problem>"`` (``"<source>:<line>:<column>:
    invalid JSON: ..."`` for a syntax error). ``source``, ``place`` (a JSON path such as
    ``"curves[2].points[7]"``, ``""`` for the whole document) and ``problem`` are also
    attributes.

    Examples
    --------
    >>> error = SceneError("s.json", "curves[0].points", 'expected a list of points, got 3')
    >>> str(error), error.place
    ('s.json: curves[0].points: expected a list of points, got 3', 'curves[0].points')
    """

    #: For a limit (:class:`LimitError`'s ``hint``): how to raise it; None otherwise.
    hint: str | None = None

    def __init__(self, source: str, place: str, problem: str) -> None:
        self.source, self.place, self.problem = source, place, problem
        super().__init__(f"{source}: {place}: {problem}" if place else f"{source}: {problem}")


class Problem(Exception):
    """Internal: a problem at a JSON path; :meth:`Scene.from_dict` adds the source."""

    hint: str | None = None
    #: The name of the limit it is over (a key of ``viewer.scene.model.LIMITS``), if any.
    limit: str | None = None

    def __init__(self, place: str, problem: str) -> None:
        super().__init__(place, problem)
        self.place, self.problem = place, problem


# --------------------------------------------------------------------------- colours


def parse_color(color: str) -> tuple[float, float, float, float]:
    """RGBA in [0, 1] of ``"#rrggbb"``, ``"#rrggbbaa"`` or a name from ``COLOR_NAMES``.

    Raises
    ------
    ValueError
        For anything else (with a hint for a misspelt name).

    Examples
    --------
    >>> parse_color("#ff000080")
    (1.0, 0.0, 0.0, 0.5019607843137255)
    >>> parse_color("white")
    (1.0, 1.0, 1.0, 1.0)
    """
    if not isinstance(color, str):
        raise ValueError(f"expected a colour string, got {show(color)}")
    hex_color = COLOR_NAMES.get(color.lower(), color)
    if not _HEX_COLOR.match(hex_color):
        hint = _did_you_mean(color.lower(), COLOR_NAMES)
        raise ValueError(
            f'expected "#rrggbb", "#rrggbbaa" or a colour name, got {show(color)}{hint}'
        )
    channels = [int(hex_color[i : i + 2], 16) / 255 for i in range(1, len(hex_color), 2)]
    return (channels[0], channels[1], channels[2], channels[3] if len(channels) == 4 else 1.0)


def show(value: Any, limit: int = 40) -> str:
    """A short JSON-like rendering of a value for messages."""
    if isinstance(value, dict):
        return "an object"
    if isinstance(value, list | tuple):
        count = len(value)
        return "an empty list" if not count else f"a list of {count} item{'s' * (count != 1)}"
    if isinstance(value, float) and not math.isfinite(value):
        return "NaN" if math.isnan(value) else ("Infinity" if value > 0 else "-Infinity")
    try:
        text = json.dumps(value, ensure_ascii=False)
    except (TypeError, ValueError):
        text = repr(value)
    if len(text) <= limit:
        return text
    return text[: limit - 4] + ('..."' if text.startswith('"') else "...")


def _did_you_mean(word: str, candidates: Any) -> str:
    close = difflib.get_close_matches(word, list(candidates), n=1, cutoff=0.6)
    return f"; did you mean '{close[0]}'?" if close else ""


def is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)



T = TypeVar("T")
#: A field a file may leave out; the dataclass's default applies.
Maybe = Union[T, UnsetType]  # noqa: UP007 (a subscriptable alias needs Union)

#: The bound that stands for "finite" in the declared ranges (left out of the JSON Schema).
FINITE_BOUND = sys.float_info.max
_BIG = FINITE_BOUND


def _number(*, gt: float | None = None, ge: float | None = None, lt: float | None = None,
            le: float | None = None, **words: str) -> Any:
    """A finite float: the bounds given, and ±max float otherwise (NaN and ±inf fail both)."""
    low = {"gt": gt} if gt is not None else {"ge": -_BIG if ge is None else ge}
    high = {"lt": lt} if lt is not None else {"le": _BIG if le is None else le}
    return Annotated[float, Meta(**low, **high, extra=words or None)]


def _choice(values: tuple[str, ...], what: str) -> Any:
    return Annotated[Literal[values], Meta(extra={"what": what})]


def _case_free(word: str) -> str:
    """A regex for ``word`` in any case, without flags (JSON Schema has no ``(?i)``)."""
    return "".join(f"[{c.upper()}{c.lower()}]" if c.isalpha() else re.escape(c) for c in word)


_COLOR_PATTERN = (
    "^(#[0-9a-fA-F]{6}|#[0-9a-fA-F]{8}|"
    + "|".join(_case_free(name) for name in COLOR_NAMES)
    + ")$"
)

Finite = _number()
#: One point or tangent: 2 or 3 numbers (the curve's dimension is checked across fields).
Vector = Annotated[tuple[Finite, ...], Meta(min_length=2, max_length=3, extra={"vector": True})]
Vector3 = tuple[Finite, Finite, Finite]
Side = Annotated[int, Meta(ge=1, le=MAX_IMAGE_SIDE)]
Size = Annotated[tuple[Side, Side], Meta(extra={"expected": "[width, height] in pixels"})]
Color = Annotated[str, Meta(pattern=_COLOR_PATTERN, extra={"color": True})]
Name = str


class CameraFile(Struct, forbid_unknown_fields=True, kw_only=True):
    """How the scene maps to the image: a 2D rectangle or a 3D look-at with perspective."""

    mode: Maybe[_choice(("2d", "3d"), "camera mode")] = UNSET
    bounds: Maybe[tuple[Finite, Finite, Finite, Finite]] = UNSET
    eye: Maybe[Vector3] = UNSET
    target: Maybe[Vector3] = UNSET
    up: Maybe[Vector3] = UNSET
    fov: Maybe[_number(gt=0.0, lt=180.0, expected="degrees in (0, 180)")] = UNSET
    aspect: Maybe[_choice(CAMERA_ASPECTS, "camera aspect")] = UNSET


class OverlaysFile(Struct, forbid_unknown_fields=True, kw_only=True):
    """Which helpers are drawn with every curve."""

    # NB: null (or absent) is "automatic" for control_points and control_graph too: shown
    # while a curve's keys are sparse on screen (viewer.layers.keys_sparse).
    control_points: Maybe[bool | None] = UNSET
    control_graph: Maybe[bool | None] = UNSET
    convex_hull: Maybe[bool] = UNSET
    tangents: Maybe[bool] = UNSET
    curvature_comb: Maybe[bool] = UNSET
    continuity_markers: Maybe[bool] = UNSET
    # NB: null (or absent) is "automatic": grid, axes, halo and depth_fade follow the camera
    # (on in 3D), legend follows the curves (on when one has a name).
    legend: Maybe[bool | None] = UNSET
    grid: Maybe[bool | None] = UNSET
    axes: Maybe[bool | None] = UNSET
    halo: Maybe[bool | None] = UNSET
    depth_fade: Maybe[bool | None] = UNSET
    tubes: Maybe[bool] = UNSET


Index = Annotated[int, Meta(ge=0, le=2**31)]


class MovingObjectFile(Struct, forbid_unknown_fields=True, kw_only=True):
    """The scene item that travels the path: ``{"curve": i}`` or ``{"surface": j}``."""

    curve: Maybe[Index] = UNSET
    surface: Maybe[Index] = UNSET


class AnimationFile(Struct, forbid_unknown_fields=True, kw_only=True):
    """``splineview animate``: an object (or a marker shape) travelling one curve."""

    curve: Maybe[Index] = UNSET
    duration: Maybe[_number(gt=0.0)] = UNSET
    shape: Maybe[_choice(ANIMATION_SHAPES, "shape")] = UNSET
    size: Maybe[_number(gt=0.0)] = UNSET
    object: Maybe[MovingObjectFile | None] = UNSET
    origin: Maybe[Vector | None] = UNSET
    orientation: Maybe[_choice(ORIENTATIONS, "orientation")] = UNSET
    up: Maybe[Vector3] = UNSET
    max_bank: Maybe[_number(ge=0.0, lt=90.0, expected="degrees in [0, 90)")] = UNSET
    gravity: Maybe[_number(gt=0.0)] = UNSET
    speed: Maybe[_choice(SPEEDS, "speed") | None] = UNSET
    easing: Maybe[_choice(EASINGS, "easing")] = UNSET
    camera_path: Maybe[Index | None] = UNSET
    rate: Maybe[_number(gt=0.0, le=1000.0, expected="samples per second in (0, 1000]")] = UNSET


#: Kinds a surface direction may take (registry field ``surface``), shading modes, and the
#: operations that build a surface from the scene's curves.
SURFACE_KINDS = tuple(name for name, info in REGISTRY.items() if info.surface)
SHADINGS = ("lit", "zebra", "isophotes", "gaussian", "mean", "normals")
SURFACE_OPS = ("revolve", "extrude", "sweep", "loft")

_SurfaceKind = _choice(SURFACE_KINDS, "surface kind")
#: Isoparametric lines per patch along u or v (``viewer.layers.SurfaceStyle.isocurves``).
MAX_ISOCURVES = 64
_IsocurveCount = Annotated[int, Meta(ge=0, le=MAX_ISOCURVES)]
_Positive = _number(gt=0.0)
_NetRow = Annotated[list[Vector3], Meta(min_length=1, extra={"items": "points"})]
_PatchRow = Annotated[list[Vector3], Meta(min_length=4, max_length=4,
                                          extra={"expected": "a row of 4 points"})]
_Patch = Annotated[list[_PatchRow], Meta(min_length=4, max_length=4,
                                         extra={"expected": "4 rows of 4 points"})]
#: ``weights[i][j]`` of a net, or ``weights[n][a]`` (a row of 4) of a patch set.
_WeightItem = Union[_Positive, Annotated[list[_Positive], Meta(min_length=4, max_length=4)]]  # noqa: UP007


class SurfaceSourceFile(Struct, forbid_unknown_fields=True, kw_only=True):
    """A surface built from the scene's curves (named by index), rebuilt when they change."""

    op: _choice(SURFACE_OPS, "surface operation")
    curves: Annotated[list[Annotated[int, Meta(ge=0, le=2**31)]],
                      Meta(min_length=1, extra={"items": "curve indices"})]
    axis: Maybe[tuple[Vector3, Vector3]] = UNSET
    angle: Maybe[_number(gt=0.0, le=360.0, expected="degrees in (0, 360]")] = UNSET
    vector: Maybe[Vector3] = UNSET
    frames: Maybe[_choice(("rmf",), "frames")] = UNSET
    twist: Maybe[Finite] = UNSET
    kind: Maybe[_SurfaceKind] = UNSET
    closed: Maybe[bool] = UNSET


_SurfaceEnds = _choice(("natural", "open"), "end condition")


def _uv(item: Any) -> Any:
    """A pair ``[u, v]`` of ``item``. NB: a list of two, not a tuple: a tuple in a union
    makes msgspec.inspect (the JSON Schema generator) segfault."""
    return Annotated[list[item], Meta(min_length=2, max_length=2)]


class SurfaceFile(Struct, forbid_unknown_fields=True, kw_only=True):
    """A bicubic surface: a control net, a patch set, or built from curves (``source``)."""

    kind: Maybe[_SurfaceKind | tuple[_SurfaceKind, _SurfaceKind]] = UNSET
    net: Maybe[Annotated[list[_NetRow], Meta(min_length=1, extra={"items": "rows"})]] = UNSET
    patches: Maybe[Annotated[list[_Patch], Meta(min_length=1, extra={"items": "patches"})]] = UNSET
    closed: Maybe[tuple[bool, bool]] = UNSET
    weights: Maybe[list[list[_WeightItem]]] = UNSET
    # NB: one value for the direction(s) whose kind takes it, or a pair [u, v].
    tension: Maybe[Finite | _uv(Finite)] = UNSET
    bias: Maybe[Finite | _uv(Finite)] = UNSET
    continuity: Maybe[Finite | _uv(Finite)] = UNSET
    ends: Maybe[_SurfaceEnds | _uv(_SurfaceEnds)] = UNSET
    color: Maybe[Color] = UNSET
    name: Maybe[Name] = UNSET
    shading: Maybe[_choice(SHADINGS, "shading")] = UNSET
    min_continuity: Maybe[_choice(CONTINUITY_ORDERS, "continuity order") | None] = UNSET
    source: Maybe[SurfaceSourceFile] = UNSET
    show_net: Maybe[bool] = UNSET
    isocurves: Maybe[tuple[_IsocurveCount, _IsocurveCount]] = UNSET
    # NB: null (or absent) is "automatic": the 1st to 99th percentile over the surface.
    curvature_range: Maybe[tuple[Finite, Finite] | None] = UNSET
    show_normals: Maybe[bool] = UNSET


# Struct names as JSON Schema shows them ($defs), and the words for "expected ... (a JSON
# object)" in messages.
CameraFile.__name__ = "Camera"
OverlaysFile.__name__ = "Overlays"
AnimationFile.__name__ = "Animation"
SurfaceFile.__name__ = "Surface"
SurfaceSourceFile.__name__ = "SurfaceSource"
MovingObjectFile.__name__ = "MovingObject"
_OBJECT_WORDS: dict[str, str] = {"Camera": "camera", "Overlays": "overlays",
                                 "Animation": "animation", "Surface": "surface",
                                 "SurfaceSource": "surface source",
                                 "MovingObject": "moving object"}  # fmt: skip


def _per_key(info: KindInfo, name: str) -> bool:
    """Whether the kind's constructor takes one value per key for ``name`` (an array)."""
    annotation = inspect.signature(info.cls.__init__).parameters[name].annotation
    return "ArrayLike" in str(annotation)


def _rows(what: str, max_rows: int, **words: str) -> Any:
    return Annotated[list[Vector], Meta(min_length=1, max_length=max_rows,
                                        extra={"items": what, **words})]


def _curve_field_types(info: KindInfo, max_rows: int) -> dict[str, Any]:
    """The type of every field a curve of this kind may carry, in CurveSpec's order."""
    per_key = Union[  # noqa: UP007
        Finite,
        Annotated[list[Finite], Meta(min_length=1, max_length=max_rows,
                                     extra={"items": "values",
                                            "empty": "a number or a list of numbers"})],
    ]
    kind_fields = {
        "closed": bool,
        "ends": _choice(info.ends, "end condition") if info.ends else None,
        "start_tangent": Vector | None,
        "end_tangent": Vector | None,
        "tension": per_key if "tension" in info.fields and _per_key(info, "tension") else Finite,
        "bias": per_key,
        "continuity": per_key,
        "alpha": _number(ge=0.0, le=1.0),
        "tangents": _rows("tangents", max_rows) | None,
        "tangents_in": _rows("tangents", max_rows) | None,
        "tangents_out": _rows("tangents", max_rows) | None,
    }
    ease = Union[  # noqa: UP007
        _number(ge=0.0, le=1.0),
        Annotated[list[_number(ge=0.0, le=1.0)],
                  Meta(min_length=1, max_length=max_rows + 1,
                       extra={"items": "values", "empty": "a number or a list of numbers"})],
    ]
    common = {
        "color": Color,
        "width": _number(gt=0.0, le=MAX_WIDTH_PX, unit="pixels"),
        "name": Name,
        "min_continuity": _choice(CONTINUITY_ORDERS, "continuity order") | None,
        # Seconds per joint of the path (segments + 1): checked against the curve in the model.
        "times": Annotated[list[Finite], Meta(min_length=1, max_length=max_rows + 1,
                                              extra={"items": "times"})] | None,
        "ease_to": ease,
        "ease_from": ease,
    }
    return {name: kind_fields.get(name) or common[name]
            for name in CURVE_FIELDS[2:]
            if name in common or name in info.fields}


def _struct_name(kind: str) -> str:
    return "".join(part.title() for part in kind.split("-")).replace("Bspline", "BSpline") + "Curve"


def _curve_type(info: KindInfo, points: Any, max_points: int) -> type[Struct]:
    curve = msgspec.defstruct(
        _struct_name(info.name),
        [("points", points)]
        + [(name, Maybe[kind_type], UNSET)
           for name, kind_type in _curve_field_types(info, max_points).items()],
        tag_field="kind", tag=info.name, forbid_unknown_fields=True, kw_only=True,
    )
    curve.__doc__ = f"A curve of kind {info.name!r}: " + (info.cls.__doc__ or "").split("\n")[0]
    return curve


@functools.lru_cache(maxsize=4)
def scene_type(max_points: int) -> type[Struct]:
    """The Struct of a whole scene file, with at most ``max_points`` keys per curve.

    Examples
    --------
    >>> scene_type(10).__name__
    'Scene'
    """
    points = _rows("points", max_points, missing="a curve needs a list of points")
    curves = tuple(_curve_type(info, points, max_points) for info in REGISTRY.values())
    curve_list = Annotated[list[Union[curves]],  # noqa: UP007
                           Meta(extra={"items": "curves",
                                       "missing": 'give a list of curves ("curves": [] for none)'})]
    scene = msgspec.defstruct(
        "Scene",
        [("version", int), ("size", Maybe[Size], UNSET), ("background", Maybe[Color], UNSET),
         ("camera", Maybe[CameraFile], UNSET), ("overlays", Maybe[OverlaysFile], UNSET),
         ("curves", curve_list), ("animation", Maybe[AnimationFile], UNSET),
         ("surfaces", Maybe[Annotated[list[SurfaceFile], Meta(extra={"items": "surfaces"})]],
          UNSET)],
        forbid_unknown_fields=True, kw_only=True,
    )
    scene.__doc__ = f"A splineview scene file, format version {CURRENT_VERSION}."
    return scene


# --------------------------------------------------------------------------- loading


def decode(data: bytes, max_points: int) -> Struct | None:
    """The scene Struct of a file's bytes in one msgspec pass, or None when the careful path
    must read it: it does not decode, its version is older, or a key may be given twice.

    Examples
    --------
    >>> decode(b'{"version": 1, "curves": []}', 10).curves
    []
    >>> decode(b'{"version": 1, "curves": 3}', 10) is None
    True
    """
    if data.startswith(b"\xef\xbb\xbf"):
        data = data[3:]
    try:
        document = msgspec.json.decode(data, type=scene_type(max_points))
    except (msgspec.DecodeError, msgspec.ValidationError):
        return None
    if document.version != CURRENT_VERSION or _may_repeat_a_key(data, document):
        return None
    return document


def _may_repeat_a_key(data: bytes, document: Struct) -> bool:
    """False only when no JSON object of ``data`` gives a key twice (msgspec keeps the last).

    Every key is followed by exactly one colon outside strings, and a colon inside a string
    is a colon of its decoded value (``\\u003a`` aside): so the file's colons number the
    keys read plus the colons of the string values, and any key given twice adds one.
    """
    if b"\\u" in data and re.search(rb"\\u003[aA]", data):  # one pass in the usual case
        return True
    keys, colons = _keys_and_colons(document)
    return data.count(b":") != keys + colons


def _keys_and_colons(struct: Struct) -> tuple[int, int]:
    keys = 1 if struct.__struct_config__.tag_field else 0
    colons = 0
    for name in struct.__struct_fields__:
        value = getattr(struct, name)
        if value is UNSET:
            continue
        keys += 1
        if isinstance(value, str):
            colons += value.count(":")
        elif isinstance(value, Struct):
            more = _keys_and_colons(value)
            keys, colons = keys + more[0], colons + more[1]
        elif name == "curves" and all(isinstance(v, Struct) for v in value):
            more = _curve_keys_and_colons(value)
            keys, colons = keys + more[0], colons + more[1]
        elif name == "surfaces" and all(isinstance(v, Struct) for v in value):
            for surface in value:
                more = _keys_and_colons(surface)
                keys, colons = keys + more[0], colons + more[1]
    return keys, colons


def _curve_keys_and_colons(curves: list[Struct]) -> tuple[int, int]:
    """:func:`_keys_and_colons` of every curve of a list, added up: a curve holds no
    Struct, so its keys are its fields given and its tag, its colons those of its strings."""
    astuple, unset = msgspec.structs.astuple, UNSET
    keys = colons = 0
    for curve in curves:
        values = astuple(curve)
        keys += 1 + len(values) - values.count(unset)
        colons += sum(v.count(":") for v in values if type(v) is str)
    return keys, colons


def convert(data: dict[str, Any], max_points: int) -> Struct:
    """The scene Struct of JSON-shaped data of the current version (the careful path).

    Raises
    ------
    Problem
        The first problem, at its JSON path.
    """
    _first_repeated_key(data)
    bulk = _set_bulk_arrays_aside(data)
    try:
        document = msgspec.convert(data, type=scene_type(max_points))
    except msgspec.ValidationError as error:
        if "got `numpy." in str(error):  # numpy scalars from Python callers: as plain values
            return convert(_plain_tree(data), max_points)
        raise explain(str(error), data, max_points) from None
    for (index, key), array in bulk.items():
        setattr(document.curves[index], key, array)
    return document


def given(struct: Struct) -> dict[str, Any]:
    """The fields a file gave (null included), by name: the others are ``UNSET``."""
    return {name: value for name in struct.__struct_fields__
            if (value := getattr(struct, name)) is not UNSET}


def is_bulk_array(value: Any) -> bool:
    """A float array large enough to be checked in numpy rather than converted to lists."""
    return isinstance(value, np.ndarray) and value.dtype == np.float64 and value.size > 64 and (
        value.ndim == 2 and value.shape[1] in (2, 3) or value.ndim == 1)


def _set_bulk_arrays_aside(data: dict[str, Any]) -> dict[tuple[int, str], np.ndarray]:
    """Curve arrays (:func:`is_bulk_array`) swapped for their first item in ``data``, so that
    ``msgspec.convert`` checks their type and shape; :func:`build` checks the rest."""
    bulk: dict[tuple[int, str], np.ndarray] = {}
    curves = data.get("curves")
    for index, curve in enumerate(curves if isinstance(curves, list) else ()):
        if isinstance(curve, dict):
            for key, value in curve.items():
                if is_bulk_array(value):
                    bulk[index, key] = value
                    curve[key] = value[:1].tolist()
    return bulk


def _plain_tree(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _plain_tree(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain_tree(v) for v in value]
    if isinstance(value, np.ndarray | np.generic):
        return value.tolist()
    return value


def _first_repeated_key(data: dict[str, Any]) -> None:
    """A key given twice (``_Object.duplicates``) in the scene, its parts or a curve."""
    places: list[tuple[str, Any]] = [("", data)]
    places += [(key, data[key]) for key in ("camera", "overlays", "animation") if key in data]
    if isinstance(data.get("curves"), list):
        places += [(f"curves[{i}]", c) for i, c in enumerate(data["curves"]) if isinstance(c, dict)]
    if isinstance(data.get("surfaces"), list):
        places += [(f"surfaces[{i}]", c) for i, c in enumerate(data["surfaces"])
                   if isinstance(c, dict)]
        places += [(f"surfaces[{i}].source", c["source"]) for i, c in enumerate(data["surfaces"])
                   if isinstance(c, dict) and isinstance(c.get("source"), dict)]
    for where, value in places:
        for key in getattr(value, "duplicates", ()):
            raise Problem(f"{where}.{key}" if where else key, "field given twice")


# --------------------------------------------------------------------------- messages

_PATH_STEP = re.compile(r"\.([A-Za-z_][A-Za-z0-9_]*)|\[(\d+)\]")


def explain(message: str, document: Any, max_points: int) -> Problem:
    """Word a msgspec validation error of ``document`` as a located problem.

    ``message`` is ``str(msgspec.ValidationError)``: ``"<what> - at `$.curves[0].width`"``.
    The words come from the declared type at that path and the value found there.

    Examples
    --------
    >>> data = {"version": 1, "curves": [{"kind": "natural", "points": [[0, 0]], "width": -2}]}
    >>> try:
    ...     msgspec.convert(data, scene_type(100))
    ... except msgspec.ValidationError as error:
    ...     problem = explain(str(error), data, 100)
    >>> problem.place, problem.problem
    ('curves[0].width', 'expected a number > 0, got -2.0')
    """
    what, _, path = message.partition(" - at `$")
    steps: list[str | int] = [
        name if name else int(index) for name, index in _PATH_STEP.findall(path.rstrip("`"))
    ]
    place = _place(steps)
    walk = _walk(mi.type_info(scene_type(max_points)), document, steps)
    if what.startswith("Object missing required field `"):
        field = what.split("`")[1]
        return Problem(_join(place, field), "missing; " + _missing_hint(walk[-1][0], field))
    if what.startswith("Object contains unknown field `"):
        field = what.split("`")[1]
        return Problem(_join(place, field), _unknown_field(walk[-1][0], walk[-1][1], field))
    (declared, value), context = walk[-1], walk
    found = Problem(place, _problem(declared, value, steps, context))
    if "is more than the limit of" in found.problem:  # a list longer than max_points
        found.limit = "points"
    return found


def _place(steps: list[str | int]) -> str:
    text = "".join(f"[{s}]" if isinstance(s, int) else f".{s}" for s in steps)
    return text.removeprefix(".")


def _join(place: str, key: str) -> str:
    return f"{place}.{key}" if place else key


_NOTHING = object()


def _walk(declared: Any, value: Any, steps: list[str | int]) -> list[tuple[Any, Any]]:
    """(declared type, value) from the root along ``steps``: unions resolved by the value."""
    pairs = [(_resolve(declared, value), value)]
    for step in steps:
        declared, value = pairs[-1]
        inner = _bare(declared)
        try:
            value = value[step]
        except (KeyError, IndexError, TypeError):
            value = _NOTHING
        if isinstance(inner, mi.StructType):
            if step == inner.tag_field:
                declared = _KIND
            else:
                declared = next((f.type for f in inner.fields if f.name == step), None)
        elif isinstance(inner, mi.ListType | mi.VarTupleType):
            declared = inner.item_type
        elif isinstance(inner, mi.TupleType):
            declared = inner.item_types[step] if isinstance(step, int) else None
        else:
            declared = None
        pairs.append((_resolve(declared, value), value))
    return pairs


_KIND = mi.Metadata(type=mi.LiteralType(values=KINDS), extra={"what": "kind"})


def _bare(declared: Any) -> Any:
    return declared.type if isinstance(declared, mi.Metadata) else declared


def _resolve(declared: Any, value: Any) -> Any:
    """The member of a union that ``value`` was meant to be (by its JSON type or its kind)."""
    inner = _bare(declared)
    if not isinstance(inner, mi.UnionType):
        return declared
    members = [t for t in inner.types if not isinstance(t, mi.NoneType)]
    structs = [t for t in members if isinstance(t, mi.StructType)]
    if structs and isinstance(value, dict):
        return next((s for s in structs if s.tag == value.get(s.tag_field)), structs[0])
    arrays = (mi.ListType, mi.VarTupleType, mi.TupleType)
    for member in members:
        if isinstance(value, list | tuple) == isinstance(_bare(member), arrays):
            return member
    return members[0]


def _missing_hint(declared: Any, field: str) -> str:
    inner = _bare(declared)
    if isinstance(inner, mi.StructType):
        if field == inner.tag_field:
            return f"one of {', '.join(KINDS)}"
        for f in inner.fields:
            if f.name == field and isinstance(f.type, mi.Metadata) and f.type.extra:
                return f.type.extra.get("missing", "required")
    return "required"


def _unknown_field(declared: Any, value: Any, key: str) -> str:
    inner = _bare(declared)
    allowed = tuple(f.name for f in inner.fields)
    if inner.tag_field:  # a curve: the kind decides which fields it has
        kind = inner.tag
        allowed = ("kind", *(name for name in _COMMON_ORDER if name in allowed),
                   *(name for name in allowed if name not in _COMMON_ORDER))
        if key in CURVE_FIELDS:
            users = [k for k, info in REGISTRY.items() if key in info.fields]
            return f"not used by kind '{kind}' (only by {', '.join(users)})"
        close = difflib.get_close_matches(key, CURVE_FIELDS, n=1, cutoff=0.6)
        close = close[0] if close else None
        if close and close not in allowed:
            return f"unknown field; did you mean '{close}'? (kind '{kind}' does not use it)"
        return "unknown field" + (_did_you_mean(key, allowed)
                                  or f"; curve fields are {', '.join(allowed)}")
    what = _OBJECT_WORDS.get(inner.cls.__name__, "scene")
    return "unknown field" + (_did_you_mean(key, allowed)
                              or f"; {what} fields are {', '.join(allowed)}")


_COMMON_ORDER = ("points", "color", "width", "name", "min_continuity", "times", "ease_to",
                 "ease_from")


def _problem(declared: Any, value: Any, steps: list[str | int], walk: list[Any]) -> str:
    """What is wrong with ``value`` for the ``declared`` type (a msgspec.inspect type)."""
    extra = (declared.extra or {}) if isinstance(declared, mi.Metadata) else {}
    inner = _bare(declared)
    shown = show(value)
    if isinstance(inner, mi.StructType):
        if not steps:
            return f"expected a JSON object at the top level, got {shown}"
        what = "a curve" if inner.tag_field else _OBJECT_WORDS.get(inner.cls.__name__, "")
        return f"expected {what} (a JSON object), got {shown}"
    if isinstance(inner, mi.FloatType | mi.IntType):
        return _number_problem(inner, extra, value)
    if isinstance(inner, mi.BoolType):
        return f"expected true or false, got {shown}"
    if isinstance(inner, mi.LiteralType):
        if not isinstance(value, str):
            return f"expected a string, got {shown}"
        hint = _did_you_mean(value, inner.values) or f"; expected one of {', '.join(inner.values)}"
        return f"unknown {extra.get('what', 'value')} '{value}'{hint}"
    if isinstance(inner, mi.StrType):
        if extra.get("color"):
            try:
                parse_color(value)
            except ValueError as error:
                return str(error)
        return f"expected a string, got {shown}"
    if isinstance(inner, mi.ListType | mi.VarTupleType | mi.TupleType):
        return _array_problem(inner, extra, value, steps, walk)
    return f"unexpected value {shown}"  # pragma: no cover - every declared type is above


def _number_problem(inner: Any, extra: dict[str, Any], value: Any) -> str:
    integer = isinstance(inner, mi.IntType)
    if not is_number(value) or (integer and not isinstance(value, int)):
        return f"expected {'an integer' if integer else 'a number'}, got {show(value)}"
    if integer:
        return f"expected an integer in [{inner.ge}, {inner.le}], got {show(value)}"
    try:
        number = float(value)
    except OverflowError:
        return f"number too large, got {show(value)}"
    shown = show(number)
    if not math.isfinite(number):
        return f"expected a finite number, got {shown}"
    if "expected" in extra:
        return f"expected {extra['expected']}, got {shown}"
    if inner.gt is not None and not number > inner.gt:
        return f"expected a number > {inner.gt:g}, got {shown}"
    if inner.le is not None and inner.le < _BIG and number > inner.le and "unit" in extra:
        return f"expected at most {inner.le:g} {extra['unit']}, got {number:g}"
    return f"expected a number in [{inner.ge:g}, {inner.le:g}], got {shown}"


def _array_problem(inner: Any, extra: dict[str, Any], value: Any, steps: list[str | int],
                   walk: list[Any]) -> str:
    shown = show(value)
    if extra.get("vector"):
        return f"expected {_dimension(steps, walk)} numbers, got {shown}"
    if "expected" in extra:
        return f"expected {extra['expected']}, got {shown}"
    if isinstance(inner, mi.TupleType):
        return f"expected {len(inner.item_types)} numbers, got {shown}"
    items = extra.get("items", "values")
    if not isinstance(value, list | tuple) or not value:
        return f"expected {extra.get('empty', f'a list of {items}')}, got {shown}"
    return f"{len(value)} {items} is more than the limit of {inner.max_length}"


def _dimension(steps: list[str | int], walk: list[Any]) -> str:
    """The number of coordinates a vector needs: the curve's first point's, or "2 or 3"."""
    if steps[-2:] == ["points", 0]:
        return "2 or 3"
    curve = next((value for declared, value in walk
                  if isinstance(_bare(declared), mi.StructType) and _bare(declared).tag_field),
                 None)
    try:
        first = curve["points"][0]
    except (KeyError, IndexError, TypeError):
        return "2 or 3"
    return str(len(first)) if isinstance(first, list | tuple) and len(first) in (2, 3) else "2 or 3"
