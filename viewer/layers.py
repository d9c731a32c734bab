"""The layer model: one function from a scene and a view to the primitives of its picture.

Every backend draws the same list: the GL renderer (:mod:`viewer.gl.renderer`), the SVG
exporter (:mod:`viewer.export.svg`) and the window, whose editor overlays are layers of the
same primitives in pixel space. Adding an overlay is one function here, appended to
:data:`SCENE_LAYERS`.

Primitives are plain data (numpy arrays in scene units, styles in pixels and RGBA 0..1):

- :class:`CurvePrimitive` — a ``splines.Curve`` to be drawn exactly (GL: tessellated patch
  data; SVG: its Bezier form).
- :class:`Polylines` — paths through points (control graphs, hulls, combs).
- :class:`Segments` — independent line segments (tangent handles).
- :class:`Discs` — filled circles of a diameter in pixels (keys, handle tips), optionally
  with a rim.
- :class:`Text` — a label at a pixel position (legends, axis labels).
- :class:`Rect` — a filled rectangle (the legend's panel).

Layers are drawn bottom to top in list order. ``viewer/`` does no spline math: hulls,
tangents and samples come from :mod:`splines`.

Besides the curves and their helpers the layers hold what makes a picture readable:
a ground grid and an axis gizmo in 3D, axes with ticks and labels in 2D, a legend of the
curves' names, and two depth cues for 3D strokes — halos (a background-coloured wider
stroke behind each curve, depth-tested a little behind it, so that a nearer stroke cuts
a gap into a farther one) and a depth fade (:attr:`Layer.depth_fade`: strokes fainter
with distance). Overlays left ``None`` in the scene are automatic (:func:`shown`).

A document's builds go through a :class:`LayerCache`: a layer of one piece per curve
keeps each curve's piece until that curve's revision moves, so an edit of one curve
rebuilds that curve's pieces and the layers that read every curve (control points and
graphs, the 3D grid, the legend).

Example
-------
>>> from viewer.scene import Scene
>>> scene = Scene.demo()
>>> [layer.name for layer in build_layers(scene, scene.size)]
['control-graphs', 'curves', 'control-points', 'legend']
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

import numpy as np

import splines
from splines.registry import REGISTRY
from viewer.camera import fit_bounds, look_at, project_to_pixels, view_projection
from viewer.scene import parse_color

__all__ = [
    "RGBA",
    "Style",
    "OverlayStyle",
    "CurvePrimitive",
    "Polylines",
    "Segments",
    "Discs",
    "Text",
    "Rect",
    "Layer",
    "View",
    "SCENE_LAYERS",
    "LayerCache",
    "PIECEWISE_LAYERS",
    "ALL_CURVE_LAYERS",
    "build_layers",
    "PictureError",
    "check_representable",
    "CheckedCurves",
    "tangent_handles",
    "hull_polygon",
    "thin_out",
    "shown",
    "nice_ticks",
    "tick_labels",
    "depth_fade_factor",
    "window_depth",
    "halo_width",
    "visible_depth_range",
    "key_markers",
    "key_pixels",
    "CurveKeys",
    "joint_order",
    "keys_sparse",
    "overlay_shown",
    "curvature_comb_layer",
    "continuity_markers_layer",
    "SHADING_MODES",
    "CURVATURE_COLORS",
    "SurfaceStyle",
    "SurfacePrimitive",
    "SurfaceForm",
    "surface_form",
    "surfaces_layer",
    "surface_nets_layer",
    "surface_seams_layer",
    "surface_normals_layer",
    "surface_normals",
    "colorbar_layer",
]

RGBA = tuple[float, float, float, float]

# NB: colours are parsed every frame for every curve; scenes use few distinct strings.
_color = lru_cache(maxsize=4096)(parse_color)


@dataclass(frozen=True)
class Style:
    """A stroke: colour (RGBA 0..1, straight alpha), width in pixels, dashes (length, gap)
    in pixels or None for solid."""

    color: RGBA
    width: float
    dash: tuple[float, float] | None = None


class OverlayStyle:
    """Looks of the overlays (pixels and RGBA in 0..1); one shared default instance.

    Tangent handles are drawn as Bezier handles: from the key to ``key ± tangent / 3``,
    the cubic Bezier control point of the segment that the tangent starts or ends.
    """

    control_graph_color = (0.45, 0.45, 0.45, 1.0)
    control_graph_width = 1.0
    hull_alpha = 0.7               # times the curve's colour
    hull_width = 1.5
    hull_dash = (6.0, 4.0)         # dash, gap in pixels
    tangent_color = (0.25, 0.25, 0.25, 1.0)
    tangent_width = 1.5
    tangent_tip_diameter = 5.0
    point_rim_color = (0.15, 0.15, 0.15, 1.0)
    point_diameter = 9.0
    point_fill_color = (1.0, 1.0, 1.0, 1.0)
    point_fill_diameter = 5.0
    point_marker_cell = 4.5        # px: keys closer than about this share one marker;
    point_dense_ratio = 3.0        # a curve with this many keys per such marker or more
    point_dense_cell = 20.0        # keeps one marker per this many px instead
    # Automatic control points and graph (overlays left null): shown for a curve whose
    # keys are at least this many px apart on screen (the median gap), i.e. two marker
    # diameters: at least half of the curve between its markers stays in view.
    auto_key_spacing = 18.0
    grid_contrast = 0.2            # the grid: this far from the background toward black/white
    grid_width = 1.0
    grid_lines = 12                # about this many lines across the grid's longer side
    gizmo_colors = ((0.84, 0.15, 0.16, 1.0), (0.17, 0.63, 0.17, 1.0), (0.12, 0.47, 0.71, 1.0))
    gizmo_length = 30.0            # px, each arm
    gizmo_width = 2.5
    gizmo_centre = (46.0, 46.0)    # px from the bottom-left corner
    axis_width = 1.0
    tick_length = 6.0              # px, pointing into the picture
    tick_label_size = 11.0         # px
    tick_spacing = 90.0            # px: about one tick per this much of the axis
    legend_text_size = 13.0        # px
    legend_row = 19.0              # px from one entry to the next
    legend_swatch = 26.0           # px, the length of each colour swatch
    legend_padding = 8.0           # px inside the frame
    legend_margin = 10.0           # px from the picture's edges
    halo_gap = 2.0                 # px of background each side of a 3D stroke, at least,
    halo_fraction = 0.25           # or this fraction of its width (halo_width)
    halo_depth_constant = 1e-5     # NDC a halo sits behind its stroke, plus
    halo_depth_share = 0.02        # this share of the visible curves' NDC depth range, plus
    halo_depth_slope = 1.5         # its depth slope per pixel times this many halo widths
    depth_fade = 0.6               # opacity lost from the nearest to the farthest key
    comb_color = (0.6, 0.2, 0.7, 0.8)
    comb_width = 1.0
    comb_tooth = 40.0              # px, the longest tooth of a curvature comb
    comb_samples = 12              # teeth per segment (at most comb_teeth_max a curve)
    comb_teeth_max = 3000
    continuity_colors = {          # continuity markers, by the order of the joint
        "C2": (0.10, 0.62, 0.25, 1.0),
        "C1": (0.12, 0.40, 0.85, 1.0),
        "G1": (0.95, 0.55, 0.05, 1.0),
        "C0": (0.85, 0.10, 0.10, 1.0),
    }
    continuity_diameter = 11.0     # px
    seam_width = 3.0               # px, a surface seam coloured by its continuity
    seam_samples = 17              # points along each seam (its ends included)
    seam_pull = 0.004              # of the distance to the eye a seam is drawn nearer, so
    #                                the surface it lies on does not hide it


@dataclass
class CurvePrimitive:
    """One scene curve, drawn exactly: ``index`` in ``scene.curves``, its ``splines`` curve."""

    index: int
    curve: Any
    style: Style
    kind: str = ""
    name: str = ""
    #: > 0: drawn as a lit tube of this radius (scene units) by the GL backend; the SVG
    #: draws the stroke of ``style.width``, the tube's width at the camera target.
    tube: float = 0.0
    #: A halo (:func:`halo_layer`): ``style`` is the halo's stroke, this the curve's own
    #: (the GL backend draws halos from the curves' shared records, widened on the GPU).
    halo_of: Style | None = None


@dataclass
class Polylines:
    """Paths (each (n, dim) scene coordinates) stroked with one style; ``closed`` per path."""

    paths: list[np.ndarray]
    closed: list[bool]
    style: Style


@dataclass
class Segments:
    """Segments ``starts[i] -> ends[i]``, (n, dim) each, stroked with one style."""

    starts: np.ndarray
    ends: np.ndarray
    style: Style


@dataclass
class Discs:
    """Discs of ``diameter`` px at ``centers`` (n, dim); with ``fill_color`` a rim of
    ``color`` around a ``fill_diameter`` centre. Painted in order, opaque."""

    centers: np.ndarray
    color: RGBA
    diameter: float
    fill_color: RGBA | None = None
    fill_diameter: float = 0.0


@dataclass
class Text:
    """A line of text whose top-left corner is at ``position`` (window pixels, y down)."""

    position: tuple[float, float]
    text: str
    color: RGBA = (0.0, 0.0, 0.0, 1.0)
    size: float = 12.0


@dataclass
class Rect:
    """A filled axis-aligned rectangle from ``corner`` (x, y: its lowest x and y) of
    ``size`` (width, height), in the layer's units (window pixels, y up, in a "pixels"
    layer); painted in order, with ``color``'s alpha."""

    corner: tuple[float, float]
    size: tuple[float, float]
    color: RGBA


#: The shading modes of a surface (:attr:`SurfaceStyle.shading`); the GL backend passes
#: them to ``shaders/surface.frag`` as ``SHADING_LIT`` ... in this order.
SHADING_MODES = ("lit", "zebra", "isophotes", "gaussian", "mean", "normals")

#: The false-colour map of the curvature modes, from the range's low end to its high end
#: (evenly spaced; blue, cyan, white, yellow, red): shared by ``surface.frag`` and the
#: colour bar (:func:`colorbar_layer`).
CURVATURE_COLORS = ((0.13, 0.25, 0.75), (0.30, 0.75, 0.93), (0.96, 0.96, 0.96),
                    (0.99, 0.80, 0.25), (0.80, 0.10, 0.12))


@dataclass(frozen=True)
class SurfaceStyle:
    """How a surface is drawn.

    ``color`` RGBA 0..1; ``shading`` one of :data:`SHADING_MODES`; ``show_net``: the
    control net as dashed lines with its points (:func:`surface_nets_layer`);
    ``isocurves = (nu, nv)``: isoparametric lines at ``u = k / nu`` and ``v = k / nv`` in
    every patch (0: none), u lines in ``iso_u_color``, v lines in ``iso_v_color``;
    ``curvature_range = (low, high)``: the values the curvature modes colour as the
    first and last of :data:`CURVATURE_COLORS`; ``stripes``: zebra stripes over half a
    turn of reflected directions, or isophote bands.

    Examples
    --------
    >>> SurfaceStyle((0.8, 0.5, 0.2, 1.0), shading="zebra").shading
    'zebra'
    """

    color: RGBA = (0.7, 0.7, 0.75, 1.0)
    shading: str = "lit"
    show_net: bool = False
    isocurves: tuple[int, int] = (0, 0)
    curvature_range: tuple[float, float] = (-1.0, 1.0)
    stripes: float = 8.0
    iso_u_color: RGBA = (0.80, 0.15, 0.15, 1.0)
    iso_v_color: RGBA = (0.15, 0.30, 0.85, 1.0)

    def __post_init__(self) -> None:
        if self.shading not in SHADING_MODES:
            raise ValueError(f"shading: expected one of {', '.join(SHADING_MODES)}, "
                             f"got {self.shading!r}")
        low, high = (float(v) for v in self.curvature_range)
        if not (np.isfinite(low) and np.isfinite(high) and low < high):
            raise ValueError(f"curvature_range: expected two finite numbers low < high, "
                             f"got {self.curvature_range!r}")
        if any(int(n) < 0 for n in self.isocurves):
            raise ValueError(f"isocurves: expected two counts >= 0, got {self.isocurves!r}")


@dataclass
class SurfacePrimitive:
    """One surface as bicubic Bezier patches: ``patches`` (N, 4, 4, 3) float64 (control
    point [i][j]: i along u, j along v), ``weights`` (N, 4, 4) > 0 for rational patches or
    None; ``index`` in ``scene.surfaces``. GL: tessellated quad patches
    (:mod:`viewer.gl.surfaces`)."""

    patches: np.ndarray
    weights: np.ndarray | None
    style: SurfaceStyle
    index: int = 0
    name: str = ""
    #: What the patches were made from (:func:`surface_form`): a back end keeps meshes by
    #: it (None: a digest of the patches). ``changed`` lists the patches (flat indices)
    #: that differ from those of the primitive keyed ``base`` (None: not known), so an
    #: edit re-uploads those only.
    key: bytes | None = None
    base: bytes | None = None
    changed: np.ndarray | None = None


Primitive = CurvePrimitive | Polylines | Segments | Discs | Text | Rect | SurfacePrimitive


@dataclass
class Layer:
    """Primitives drawn together. ``space``: "scene" (scene units through the view) or
    "pixels" (window pixels, y up). ``depth_test``: strokes hide behind nearer ones (3D).

    ``depth_offset = (slope, constant)`` moves the layer's strokes back in depth without
    moving a pixel: by each segment's NDC depth slope per pixel times ``slope`` (pixels)
    plus ``constant`` (NDC), so the halos sit just behind their strokes even where a
    stroke recedes steeply (``shaders/line.geom``). ``depth_fade = (strength, depth_near,
    depth_far)``: a stroke's opacity is multiplied by :func:`depth_fade_factor` of its
    window depth (:func:`window_depth`)."""

    name: str
    primitives: list[Primitive] = field(default_factory=list)
    space: str = "scene"
    depth_test: bool = False
    depth_offset: tuple[float, float] | None = None
    depth_fade: tuple[float, float, float] | None = None


@dataclass
class View:
    """What a layer function needs of the view: the matrix and the picture size."""

    mvp: np.ndarray
    viewport: tuple[int, int]
    three_d: bool


def hull_polygon(points: np.ndarray, view: View) -> np.ndarray | None:
    """The convex hull polygon's vertices (scene coordinates), or None when degenerate.

    2D: ``splines.convex_hull`` of the keys. 3D: the hull of their projections, i.e. the
    outline the keys make on screen (keys behind the eye are left out).

    Examples
    --------
    >>> view = View(np.eye(4), (100, 100), False)
    >>> hull_polygon(np.array([[0, 0], [1, 0], [0.2, 0.2], [0, 1.0]]), view).tolist()
    [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]
    """
    if points.shape[1] == 2:
        candidates = points
        indices = splines.convex_hull(points)
    else:
        pixels, clip_w = project_to_pixels(points, view.mvp, view.viewport)
        candidates = points[clip_w > 0]
        if len(candidates) < 3:
            return None
        indices = splines.convex_hull(pixels[clip_w > 0])
    return candidates[indices] if len(indices) >= 3 else None


def tangent_handles(curve: Any) -> tuple[np.ndarray, np.ndarray] | None:
    """Bezier-handle segments of a Hermite-form curve, or None for other kinds.

    Segment k runs from key k with ``tangents_out[k]`` to key k + 1 (mod n when closed)
    with ``tangents_in[k + 1]``; each handle runs from a key to ``key ± tangent / 3``, so
    each belongs to a segment that uses it.

    Examples
    --------
    >>> starts, ends = tangent_handles(splines.CatmullRomSpline([[0, 0], [3, 0], [6, 0]],
    ...                                                         alpha=0.5))
    >>> starts.shape, ends.shape
    ((4, 2), (4, 2))
    """
    tangents_in = getattr(curve, "tangents_in", None)
    tangents_out = getattr(curve, "tangents_out", None)
    if tangents_in is None or tangents_out is None:
        return None
    points = curve.points
    segment = np.arange(curve.segments)
    start_keys, end_keys = segment % len(points), (segment + 1) % len(points)
    starts = np.concatenate([points[start_keys], points[end_keys]])
    ends = np.concatenate([points[start_keys] + tangents_out[start_keys] / 3,
                           points[end_keys] - tangents_in[end_keys] / 3])
    return starts, ends


class PictureError(ValueError):
    """A scene whose picture cannot be computed: ``place`` is its path in the scene
    (``curves[0].points[3]``), ``problem`` says why. The command line prefixes the file."""

    def __init__(self, place: str, problem: str) -> None:
        self.place, self.problem = place, problem
        super().__init__(f"{place}: {problem}")


#: Largest magnitude a coordinate may have once it is relative to its curve's origin, or
#: in clip space: float32 (the GPU's) ends at 3.4e38; a margin keeps the arithmetic of
#: the tessellation stages (tangents, Bezier points, Wang's formula) finite too.
FLOAT32_SAFE = 1e36


def check_representable(curves: Sequence[Any], view: View, *,
                        checked: CheckedCurves | None = None) -> None:
    """Refuse, with the scene path of the first culprit, curves no picture can be made of.

    Three ways a picture cannot be computed: the spline's own arithmetic (the natural
    solve, end tangents, phantom keys) overflows float64; the view transform overflows
    float64; or a key, relative to its curve's centre, or its clip coordinates, exceed
    what float32 holds. Anything else is drawn, however far from the origin (keys go to
    the GPU relative to a float64 origin). With ``checked``, curves it holds for this view
    are not checked again, and the accepted ones are added to it.

    Raises
    ------
    PictureError

    Examples
    --------
    >>> view = View(np.eye(4), (100, 100), False)
    >>> curve = splines.CatmullRomSpline([[0, 0], [1, 1], [1e39, 0]])
    >>> check_representable([curve], view)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    viewer.layers.PictureError: curves[0].points[2]: ...
    >>> check_representable([splines.CatmullRomSpline([[5e6, 4e6], [5e6 + 1, 4e6]])], view)
    """
    if not curves:
        return
    numbers = range(len(curves))
    if checked is not None:
        # Only the curves not already found representable under this view.
        numbers = checked.unchecked(curves, view)
        if not numbers:
            return
        _check_representable([curves[i] for i in numbers], view, numbers)
        checked.add([curves[i] for i in numbers])
        return
    _check_representable(curves, view, numbers)


#: Curves no longer drawn that :class:`CheckedCurves` may hold before it lets them go.
_STALE_CHECKED = 64


class CheckedCurves:
    """Curve objects :func:`check_representable` accepted under one view, so that a window
    redrawing the same curves (all but the one being dragged) checks only the new ones.

    Holds the curves themselves: an id stays theirs while they are held.

    Examples
    --------
    >>> checked = CheckedCurves()
    >>> view = View(np.eye(4), (100, 100), False)
    >>> curve = splines.CatmullRomSpline([[0, 0], [1, 1], [2, 0]])
    >>> check_representable([curve], view, checked=checked)
    >>> checked.unchecked([curve], view)
    []
    """

    def __init__(self) -> None:
        self._view: bytes | None = None
        self._curves: dict[int, Any] = {}

    def unchecked(self, curves: Sequence[Any], view: View) -> list[int]:
        """Indices of ``curves`` not yet accepted under ``view``."""
        key = np.asarray(view.mvp, dtype=np.float64).tobytes()
        if key != self._view:
            self._view, self._curves = key, {}
        held = self._curves
        if len(held) > 2 * len(curves) + _STALE_CHECKED:
            # Mostly curves no longer drawn (each edit, each scene rendered makes new curve
            # objects, held here with all they cached): keep this frame's, now and then
            # rather than every frame.
            held = self._curves = {id(c): c for c in curves if held.get(id(c)) is c}
        return [i for i, curve in enumerate(curves) if held.get(id(curve)) is not curve]

    def add(self, curves: Sequence[Any]) -> None:
        """Remember ``curves`` as accepted."""
        self._curves.update((id(curve), curve) for curve in curves)


def _check_representable(curves: Sequence[Any], view: View, numbers: Sequence[int]) -> None:
    """check_representable of ``curves``, ``numbers[i]`` being curve i's index in the scene."""
    # NB: one pass over the keys of all curves together (a scene may hold thousands of
    # small curves, checked every frame); the culprit's place is worked out only on error.
    keys = [np.asarray(curve.key_points, dtype=np.float64) for curve in curves]
    counts = np.array([len(k) for k in keys])
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    owner = np.repeat(np.arange(len(curves)), counts)
    stacked = np.concatenate(_same_dim(keys))
    all_keys = np.ones((len(stacked), 4))
    all_keys[:, :3] = 0.0
    all_keys[:, : stacked.shape[1]] = stacked
    xyz = all_keys[:, :3]

    def place(row: int) -> str:
        index = int(owner[row])
        curve = curves[index]
        offset, count = int(getattr(curve, "key_offset", 0)), len(curve.points)
        key = int(np.clip(row - starts[index] - offset, 0, count - 1))
        return f"curves[{numbers[index]}].points[{key}]"

    bad = np.flatnonzero(~np.isfinite(xyz).all(axis=1))
    if bad.size:
        raise PictureError(place(int(bad[0])), "the curve's keys overflow float64 here: its "
                           "coordinates are too large for the spline's arithmetic")
    _check_cpu_tangents(curves, numbers)
    _check_parameters(curves, numbers, keys)
    # NB: the common case in two passes: keys no larger than a tenth of the float32 limit
    # are that close to any centre of theirs, and a view matrix that keeps the largest of
    # them representable keeps them all (its rows' absolute sums bound the clip values).
    magnitude = float(np.abs(xyz).max()) if len(xyz) else 0.0
    mvp = np.asarray(view.mvp, dtype=np.float64)
    with np.errstate(over="ignore", invalid="ignore"):
        clip_bound = float((np.abs(mvp[:, :3]).sum(axis=1) * magnitude
                            + np.abs(mvp[:, 3])).max())
    if magnitude <= 0.1 * FLOAT32_SAFE and clip_bound <= FLOAT32_SAFE:
        _check_view_scale(mvp, view)
        return
    _check_far_keys(curves, view, all_keys, starts, owner, place)
    _check_view_scale(mvp, view)


def _check_cpu_tangents(curves: Sequence[Any], numbers: Sequence[int]) -> None:
    """The tangents the CPU computed (they go to the GPU as numbers): finite and within
    float32, or a PictureError naming the curve and key."""
    tangents, tangent_curves = [], []
    for index, curve in enumerate(curves):
        # NB: only tangents computed on the CPU go to the GPU as numbers; the others are
        # made there from keys already checked below (and are cheap to skip here).
        info = REGISTRY.get(curve.kind)
        if info is None or info.tangents != "cpu":
            continue
        for name in ("tangents_in", "tangents_out"):
            values = getattr(curve, name, None)
            if values is not None:
                tangents.append(np.asarray(values, dtype=np.float64))
                tangent_curves.append(index)
    if not tangents:
        return
    values = np.concatenate(_same_dim(tangents))
    lengths = np.array([len(t) for t in tangents])
    first = np.repeat(np.cumsum(lengths) - lengths, lengths)
    where = np.stack([np.repeat(tangent_curves, lengths),
                      np.arange(len(values)) - first], axis=1)
    with np.errstate(over="ignore", invalid="ignore"):
        size = np.abs(values).max(axis=1)
    bad = np.flatnonzero(~(size <= FLOAT32_SAFE))
    if bad.size:
        row = int(bad[np.argmax(np.where(np.isfinite(size[bad]), size[bad], np.inf))])
        index, key = (int(v) for v in where[row])
        index = numbers[index]
        problem = ("the curve's tangents overflow float64 here: its coordinates are too "
                   "large for the spline's arithmetic" if not np.isfinite(size[row]) else
                   f"a tangent of {size[row]:.3g} exceeds the GPU's float32 range "
                   f"({FLOAT32_SAFE:.0e}): the keys are too far apart")
        raise PictureError(f"curves[{index}].points[{key}]", problem)


def _check_far_keys(curves: Sequence[Any], view: View, all_keys: np.ndarray,
                    starts: np.ndarray, owner: np.ndarray, place: Callable[[int], str]
                    ) -> None:
    """Every key within float32 of its curve's centre (the GPU path's origin) and of the
    clip space, or a PictureError at ``place(row)`` of the worst key: the slow pass of
    :func:`_check_representable`, for keys too large for its quick bound."""
    xyz = all_keys[:, :3]
    # Rows holding keys the user wrote (phantom keys derive from them), and the origin the
    # GPU path uses: the centre of each curve's own points' bounding box.
    local = np.arange(len(xyz)) - starts[owner]
    offsets = np.array([int(getattr(c, "key_offset", 0)) for c in curves])[owner]
    lengths = np.array([len(c.points) for c in curves])[owner]
    own = (local >= offsets) & (local < offsets + lengths)
    with np.errstate(over="ignore", invalid="ignore"):
        low = np.fmin.reduceat(np.where(own[:, None], xyz, np.nan), starts, axis=0)
        high = np.fmax.reduceat(np.where(own[:, None], xyz, np.nan), starts, axis=0)
        origin = 0.5 * (low + high)
        relative = np.abs(xyz - origin[owner]).max(axis=1)
        clip = all_keys @ np.asarray(view.mvp, dtype=np.float64).T
    far = np.flatnonzero(~(relative <= FLOAT32_SAFE))
    if far.size:
        written = far[own[far]]
        # The largest coordinate is the one to point at: with the keys in two far apart
        # clusters, the centre is equally far from both.
        magnitude = np.abs(xyz).max(axis=1)
        row = int(written[np.argmax(magnitude[written])] if written.size else far[0])
        raise PictureError(place(row), f"{relative[row]:.3g} units from the curve's centre: "
                           f"the GPU's float32 holds at most {FLOAT32_SAFE:.0e} (bring the "
                           "keys closer together or split the curve)")
    unprojectable = np.flatnonzero(~(np.abs(clip) <= FLOAT32_SAFE).all(axis=1))
    if unprojectable.size:
        row = int(unprojectable[0])
        raise PictureError(place(row), "the view transform overflows here: this key is "
                           f"{np.abs(clip[row]).max():.3g} view widths off the picture")


#: Per-key parameters that scale a kind's tangents (cardinal: (1 − t)/2; Kochanek-Bartels:
#: (1 − t)(1 ± b)(1 ± c)/2), which the GPU computes in float32 from them and the keys:
#: scene field → the curve's attribute.
_TANGENT_PARAMETERS = {"tension": "tension", "bias": "bias",
                       "continuity": "continuity_parameter"}


def _check_parameters(curves: Sequence[Any], numbers: Sequence[int],
                      keys: Sequence[np.ndarray]) -> None:
    """Refuse tension, bias or continuity so large that the tangents they make (a bound:
    the largest factor times the curve's extent) leave float32, or float64 itself."""
    for index, curve in enumerate(curves):
        if not REGISTRY[curve.kind].takes("tension"):  # cardinal and Kochanek-Bartels
            continue
        values = {name: np.abs(np.asarray(getattr(curve, attribute, 0.0), dtype=np.float64))
                  for name, attribute in _TANGENT_PARAMETERS.items()}
        if max(float(v.max()) for v in values.values()) <= 1e6:
            continue  # NB: the common case, cheaply: factors this small cannot overflow
        with np.errstate(over="ignore", invalid="ignore"):
            factor = (1.0 + values["tension"]) * (1.0 + values["bias"]) * (
                1.0 + values["continuity"]) / 2.0
            extent = float(np.ptp(keys[index], axis=0).max())
            length = np.broadcast_to(factor, np.shape(factor)) * extent
        worst = float(np.max(length))
        if worst <= FLOAT32_SAFE:
            continue
        name = max(_TANGENT_PARAMETERS, key=lambda n: float(values[n].max()))
        value = np.asarray(getattr(curve, _TANGENT_PARAMETERS[name]), dtype=np.float64)
        where = f"curves[{numbers[index]}].{name}"
        if value.ndim and np.ptp(value) > 0:  # one per key: name the key
            key = int(np.argmax(np.abs(value)))
            where = f"{where}[{key}]"
        value = float(value.flat[int(np.argmax(np.abs(value)))])
        problem = (f"makes the curve's tangents {worst:.3g} units long, beyond the GPU's "
                   f"float32 range ({FLOAT32_SAFE:.0e})" if np.isfinite(worst) else
                   "makes the curve's tangents overflow float64")
        raise PictureError(where, f"{value:.3g} {problem}")


def _check_view_scale(mvp: np.ndarray, view: View) -> None:
    """Refuse a view whose matrix (uploaded as float32) scales beyond float32: a camera
    framing a scene of 1e-300 units."""
    with np.errstate(over="ignore", invalid="ignore"):
        scale = float(np.abs(mvp[:, :3]).max())
    if scale <= FLOAT32_SAFE:
        return
    raise PictureError("camera" if view.three_d else "camera.bounds",
                       f"the view frames so small a part of the scene that it scales it by "
                       f"{scale:.3g}, beyond the GPU's float32 range ({FLOAT32_SAFE:.0e})")


def _pad3(points: np.ndarray) -> np.ndarray:
    padded = np.zeros((len(points), 3))
    padded[:, : points.shape[1]] = points
    return padded


def _same_dim(arrays: Sequence[np.ndarray]) -> list[np.ndarray]:
    """Mixed 2D and 3D curves in one primitive: 2D points get z = 0."""
    if len({a.shape[1] for a in arrays}) > 1:
        return [_pad3(a) for a in arrays]
    return list(arrays)


# ---------------------------------------------------------------------- scene layers
# Each takes (scene, curves, view, style) and returns a Layer or None.

LayerFunction = Callable[[Any, Sequence[Any], View, OverlayStyle], "Layer | None"]


def convex_hull_layer(scene: Any, curves: Sequence[Any], view: View, style: OverlayStyle
                      ) -> Layer | None:
    """The dashed convex hull of each curve's keys, in the curve's colour (faded)."""
    if not scene.overlays.convex_hull:
        return None
    return _hull_combine(scene, _hull_pieces(scene, curves, range(len(curves)), view, style),
                         curves, view, style)


def _hull_pieces(scene: Any, curves: Sequence[Any], indices: Iterable[int], view: View,
                 style: OverlayStyle) -> list[Any]:
    pieces: list[Any] = []
    for index in indices:
        hull = hull_polygon(curves[index].points, view)
        if hull is None:
            pieces.append(None)
            continue
        color = _color(scene.curves[index].color)
        hull_color = (*color[:3], color[3] * style.hull_alpha)
        pieces.append(Polylines([hull], [True], Style(hull_color, style.hull_width,
                                                      style.hull_dash)))
    return pieces


def _hull_combine(scene: Any, pieces: Sequence[Any], curves: Sequence[Any], view: View,
                  style: OverlayStyle) -> Layer:
    return Layer("convex-hulls", [p for p in pieces if p is not None], depth_test=view.three_d)


def keys_sparse(curves: Sequence[Any], view: View, style: OverlayStyle) -> np.ndarray:
    """Per curve, whether its keys are sparse on screen: the median gap between
    consecutive keys (window pixels) is at least ``style.auto_key_spacing``.

    What automatic control points and control graphs (``null`` in the scene) follow: a
    traced contour or a price series of a key per pixel reads as a curve, not as a band
    of markers. Keys behind a perspective eye are left out; a curve with none in front
    is not sparse.

    Returns
    -------
    (len(curves),) bool

    Examples
    --------
    >>> from viewer.camera import orthographic
    >>> view = View(orthographic(0, 100, 0, 100), (100, 100), False)
    >>> few = splines.CatmullRomSpline([[10, 10], [50, 80], [90, 10]])
    >>> many = splines.CatmullRomSpline(np.c_[np.linspace(0, 100, 200), np.zeros(200)])
    >>> keys_sparse([few, many], view, OverlayStyle()).tolist()
    [True, False]
    """
    if not curves:
        return np.zeros(0, dtype=bool)
    return _sparse_of(key_pixels([curve.points for curve in curves], view), style)


def key_pixels(keys: Sequence[np.ndarray], view: View) -> list[np.ndarray]:
    """Each curve's keys in window pixels, ``(n, 2)`` per curve; NaN behind a perspective eye.

    All curves in one vectorized pass, each row projected on its own (products and sums
    of columns, not one matrix product, whose rounding depends on how many rows it is
    given): a curve's pixels are the same to the bit whichever curves are projected with
    it, so a piece a :class:`LayerCache` kept equals one made afresh.

    Examples
    --------
    >>> from viewer.camera import orthographic
    >>> view = View(orthographic(0, 100, 0, 100), (100, 100), False)
    >>> [p.tolist() for p in key_pixels([np.array([[50.0, 25.0]]), np.zeros((0, 2))], view)]
    [[[50.0, 25.0]], []]
    """
    keys = _same_dim([np.asarray(own, dtype=np.float64) for own in keys])
    if not keys:
        return []
    points = np.concatenate(keys)
    mvp = np.asarray(view.mvp, dtype=np.float64)
    clip = np.broadcast_to(mvp[:, 3], (len(points), 4)).copy()
    for axis in range(points.shape[1]):
        clip += points[:, axis, None] * mvp[:, axis]
    width, height = (float(v) for v in view.viewport)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        pixels = (clip[:, :2] / clip[:, 3, None] + 1) * 0.5 * np.array([width, height])
    pixels[~(clip[:, 3] > 0)] = np.nan
    return np.split(pixels, np.cumsum([len(own) for own in keys])[:-1])


def _sparse_of(pixels: Sequence[np.ndarray], style: OverlayStyle) -> np.ndarray:
    """:func:`keys_sparse` of curves whose keys are at ``pixels`` (one array per curve)."""
    if not pixels:
        return np.zeros(0, dtype=bool)
    lengths = np.array([len(own) for own in pixels])
    stacked = np.concatenate(pixels)
    owner = np.repeat(np.arange(len(pixels)), lengths)
    # NB: keys near float64's limit overflow here; such scenes are refused by
    # check_representable with their path, and an overflowed gap is simply not counted.
    with np.errstate(invalid="ignore", over="ignore"):
        gaps = np.linalg.norm(np.diff(stacked, axis=0), axis=1)
    same = owner[1:] == owner[:-1]
    counted = same & np.isfinite(gaps)
    wide = counted & (gaps >= style.auto_key_spacing)
    # The median gap is wide when at least half of the curve's gaps are.
    total = np.bincount(owner[1:][counted], minlength=len(pixels))
    many = np.bincount(owner[1:][wide], minlength=len(pixels))
    return (total > 0) & (2 * many >= total)


class CurveKeys:
    """What the control points and control graphs read of each curve's keys, made per
    curve: their pixels (:func:`key_pixels`), whether they are sparse (:func:`keys_sparse`)
    and the markers the curve keeps on its own (:func:`key_markers`, before the pass
    across curves). With a :class:`LayerCache` and revisions, a curve's pieces are kept
    while its revision is, so a drag makes those of the moved curve only.

    Examples
    --------
    >>> from viewer.camera import orthographic
    >>> view = View(orthographic(0, 100, 0, 100), (100, 100), False)
    >>> few = splines.CatmullRomSpline([[10, 10], [50, 80], [90, 10]])
    >>> CurveKeys([few], view, OverlayStyle()).sparse.tolist()
    [True]
    """

    def __init__(self, curves: Sequence[Any], view: View, style: OverlayStyle,
                 cache: LayerCache | None = None, revisions: np.ndarray | None = None) -> None:
        self.curves, self.view, self.style = curves, view, style
        self._cache, self._revisions = cache, revisions
        self._pixels: list[np.ndarray] | None = None
        self._sparse: np.ndarray | None = None

    def _pieces(self, name: str, make: Callable[[list[int]], list[Any]]) -> list[Any]:
        if self._cache is None or self._revisions is None:
            return make(list(range(len(self.curves))))
        return self._cache.pieces(name, self._revisions, make)

    @property
    def pixels(self) -> list[np.ndarray]:
        if self._pixels is None:
            self._pixels = self._pieces("key-pixels", lambda indices: key_pixels(
                [self.curves[i].points for i in indices], self.view))
        return self._pixels

    @property
    def sparse(self) -> np.ndarray:
        if self._sparse is None:
            pixels = self.pixels
            self._sparse = np.array(self._pieces("keys-sparse", lambda indices: list(
                _sparse_of([pixels[i] for i in indices], self.style))), dtype=bool)
        return self._sparse

    def markers(self, chosen: np.ndarray) -> np.ndarray:
        """Indices into the concatenated keys of curves ``chosen`` of those with a marker."""
        pixels = self.pixels
        own = self._pieces("key-markers", lambda indices: _own_markers(
            [pixels[i] for i in indices], self.style))
        picked = [pixels[i] for i in chosen]
        offsets = np.cumsum([0] + [len(p) for p in picked])[:-1]
        survivors = np.concatenate([own[i] + offset for i, offset
                                    in zip(chosen, offsets, strict=True)] or
                                   [np.zeros(0, dtype=np.int64)])
        # NB: then across curves, as for one curve: coincident keys of two curves share one.
        stacked = np.concatenate(picked) if picked else np.zeros((0, 2))
        return survivors[thin_out(stacked[survivors], self.style.point_marker_cell)]


def _own_markers(pixels: Sequence[np.ndarray], style: OverlayStyle) -> list[np.ndarray]:
    """Per curve, the indices of its keys that keep a marker when thinned on its own."""
    if not pixels:
        return []
    lengths = np.array([len(own) for own in pixels])
    stacked = np.concatenate(pixels)
    owner = np.repeat(np.arange(len(pixels)), lengths)
    # Each curve on its own first, all curves in one pass: a dense curve (its keys share
    # the marker cells point_dense_ratio to one or more) gets the coarser cell.
    sparse = thin_out(stacked, style.point_marker_cell, owner)
    kept_per_curve = np.bincount(owner[sparse], minlength=len(pixels))
    dense = kept_per_curve * style.point_dense_ratio <= lengths
    cell = np.where(dense[owner], style.point_dense_cell, style.point_marker_cell)
    survivors = thin_out(stacked, cell, owner) if dense.any() else sparse
    starts = np.cumsum(lengths) - lengths
    cuts = np.searchsorted(owner[survivors], np.arange(1, len(pixels)))
    return [part - start for part, start in zip(np.split(survivors, cuts), starts, strict=True)]


def _shown_curves(value: bool | None, curves: Sequence[Any], view: View,
                  style: OverlayStyle, keys: CurveKeys | None = None) -> np.ndarray:
    """Per curve, whether an overlay set to ``value`` (None: automatic) is drawn for it."""
    if value is None:
        return (keys or CurveKeys(curves, view, style)).sparse
    return np.full(len(curves), bool(value))


def overlay_shown(scene: Any, name: str, viewport: Sequence[int],
                  style: OverlayStyle | None = None,
                  curves: Sequence[Any] | None = None) -> bool:
    """Whether overlay ``name`` is drawn for at least one curve of ``scene`` in a picture
    of ``viewport`` pixels, its automatic value (None) resolved as the layers resolve it:
    what a toggle in the window turns off. ``curves``: ``spec.to_curve()`` of each curve,
    when the caller has them.

    Examples
    --------
    >>> from viewer.scene import Scene
    >>> overlay_shown(Scene.demo(), "control_points", (1200, 800))
    True
    """
    value = getattr(scene.overlays, name)
    if value is not None or not scene.curves:
        return bool(value)
    width, height = (int(v) for v in viewport)
    view = View(view_projection(scene.camera, (width, height)), (width, height),
                scene.camera.mode == "3d")
    style = style or OverlayStyle()
    if name in ("control_points", "control_graph"):
        if curves is None:
            with np.errstate(over="ignore", invalid="ignore"):
                curves = [spec.to_curve() for spec in scene.curves]
        return bool(keys_sparse(curves, view, style).any())
    if name == "legend":
        return bool(_legend_entries(scene))
    return view.three_d


def control_graph_layer(scene: Any, curves: Sequence[Any], view: View, style: OverlayStyle,
                        keys: CurveKeys | None = None) -> Layer | None:
    """The polyline through each curve's keys (one stroke for all curves); automatic
    (``null``), only through the keys of curves whose keys are sparse (:func:`keys_sparse`).
    ``keys``: the curves' :class:`CurveKeys`, where the caller keeps them."""
    if scene.overlays.control_graph is False or not curves:
        return None
    chosen = np.flatnonzero(_shown_curves(scene.overlays.control_graph, curves, view, style,
                                          keys))
    if not chosen.size:
        return None
    paths = _same_dim([curves[i].points for i in chosen])
    graph = Polylines(paths, [bool(curves[i].closed) for i in chosen],
                      Style(style.control_graph_color, style.control_graph_width))
    return Layer("control-graphs", [graph], depth_test=view.three_d)


def curves_layer(scene: Any, curves: Sequence[Any], view: View, style: OverlayStyle
                 ) -> Layer | None:
    """The curves themselves; in 3D with ``overlays.tubes``, as tubes
    (:attr:`CurvePrimitive.tube`)."""
    return _curves_combine(scene, _curve_pieces(scene, curves, range(len(curves)), view, style),
                           curves, view, style)


def _curve_pieces(scene: Any, curves: Sequence[Any], indices: Iterable[int], view: View,
                  style: OverlayStyle) -> list[Any]:
    tubes = view.three_d and bool(getattr(scene.overlays, "tubes", False))
    specs = scene.curves
    return [CurvePrimitive(index, curves[index], Style(_color(specs[index].color),
                                                      float(specs[index].width)),
                           specs[index].kind, specs[index].name,
                           _tube_radius(scene, view, specs[index].width) if tubes else 0.0)
            for index in indices]


def _curves_combine(scene: Any, pieces: Sequence[Any], curves: Sequence[Any], view: View,
                    style: OverlayStyle) -> Layer:
    return Layer("curves", list(pieces), depth_test=view.three_d)


def tangents_layer(scene: Any, curves: Sequence[Any], view: View, style: OverlayStyle
                   ) -> Layer | None:
    """Bezier handles of the Hermite-form curves, with a dot at each tip."""
    if not scene.overlays.tangents:
        return None
    return _tangents_combine(scene, _tangent_pieces(scene, curves, range(len(curves)), view,
                                                    style), curves, view, style)


def _tangent_pieces(scene: Any, curves: Sequence[Any], indices: Iterable[int], view: View,
                    style: OverlayStyle) -> list[Any]:
    return [tangent_handles(curves[index]) for index in indices]


def _tangents_combine(scene: Any, pieces: Sequence[Any], curves: Sequence[Any], view: View,
                      style: OverlayStyle) -> Layer | None:
    handles = [h for h in pieces if h is not None]
    if not handles:
        return None
    starts = np.concatenate(_same_dim([h[0] for h in handles]))
    ends = np.concatenate(_same_dim([h[1] for h in handles]))
    stroke = Style(style.tangent_color, style.tangent_width)
    tips = Discs(ends, style.tangent_color, style.tangent_tip_diameter)
    return Layer("tangents", [Segments(starts, ends, stroke), tips], depth_test=view.three_d)


_CELL_RANGE = 1 << 21      # thin_out's cells, packed in 22 bits each
_CELL_GROUPS = 1 << 19     # and its groups in the 19 bits above them


def thin_out(pixels: np.ndarray, cell_px: float | np.ndarray,
             groups: np.ndarray | None = None) -> np.ndarray:
    """Indices of the markers to keep so that dense ones do not pile up into a band.

    Level of detail for key markers: the picture is cut into square cells of ``cell_px``
    and the first marker (in key order) of each occupied cell is kept, so markers closer
    than about a cell share one disc. Markers farther apart than a cell are all kept.
    With ``groups`` (one integer per marker, e.g. its curve), each group is thinned on its
    own, all in one pass; ``cell_px`` may then be one size per marker. Non-finite pixels
    (keys behind a perspective eye) are kept for the caller to drop.

    Examples
    --------
    >>> thin_out(np.array([[0.0, 0.0], [1.0, 1.0], [20.0, 0.0]]), 4.5)
    array([0, 2])
    >>> thin_out(np.array([[0.0, 0.0], [1.0, 1.0], [1.0, 1.0]]), 4.5, np.array([0, 0, 1]))
    array([0, 2])
    """
    count = len(pixels)
    if count == 0:
        return np.zeros(0, dtype=np.int64)
    finite = np.isfinite(pixels).all(axis=1)
    cell = np.broadcast_to(np.asarray(cell_px, dtype=np.float64), (count,))
    cells = np.zeros((count, 2), dtype=np.int64)
    with np.errstate(invalid="ignore", over="ignore"):
        cells[finite] = np.floor(np.clip(pixels[finite], -1e15, 1e15)
                                 / cell[finite, None]).astype(np.int64)
    group = np.zeros(count, dtype=np.int64) if groups is None else np.asarray(groups)
    rows = np.flatnonzero(finite)
    if rows.size and 0 <= group.min() and group.max() < _CELL_GROUPS:
        # NB: (group, cell x, cell y) packed into one int64: the first row of each
        # distinct key is the marker that stays, found by one sort of integers (a
        # lexsort of the three, or np.unique(axis=0), costs several times more, and runs
        # three times a frame over every key shown). Cells are clipped 2^21 from the
        # origin, millions of pixels outside any picture.
        packed = np.clip(cells[rows], -_CELL_RANGE, _CELL_RANGE - 1) + _CELL_RANGE
        key = (group[rows] << 44) | (packed[:, 0] << 22) | packed[:, 1]
        _, first = np.unique(key, return_index=True)
        kept = rows[first]
    else:
        # One sort by (group, cell x, cell y, index): the first row of each run of
        # equal cells stays.
        order = rows[np.lexsort((rows, cells[rows, 1], cells[rows, 0], group[rows]))]
        key = np.stack([group[order], cells[order, 0], cells[order, 1]], axis=1)
        first = np.ones(len(order), dtype=bool)
        first[1:] = (key[1:] != key[:-1]).any(axis=1)
        kept = order[first]
    return np.sort(np.concatenate([kept, np.flatnonzero(~finite)]))


def key_markers(keys: Sequence[np.ndarray], view: View, style: OverlayStyle) -> np.ndarray:
    """Indices into the concatenated ``keys`` (one (n, dim) array per curve) of the keys
    that get a marker: :func:`control_points_layer`'s rule.

    Examples
    --------
    >>> view = View(np.eye(4), (100, 100), False)
    >>> key_markers([np.array([[0.0, 0.0], [0.001, 0.0], [0.5, 0.5]])], view, OverlayStyle())
    array([0, 2])
    """
    curves = [_Keys(own) for own in keys]
    return CurveKeys(curves, view, style).markers(np.arange(len(curves)))


@dataclass(frozen=True)
class _Keys:
    """Keys standing in for a curve (:func:`key_markers` is given arrays)."""

    points: np.ndarray


def control_points_layer(scene: Any, curves: Sequence[Any], view: View, style: OverlayStyle,
                         keys: CurveKeys | None = None) -> Layer | None:
    """Every key as a rimmed disc, on top of everything (even in 3D: keys stay pickable).

    Automatic (``null``): only the keys of curves whose keys are sparse on screen
    (:func:`keys_sparse`); ``true``: every curve's, thinned as follows.

    Keys closer together on screen than half a marker share one marker (:func:`thin_out`).
    A dense curve — one whose keys share those cells three to one or more (keys under
    about 1.5 px apart: a traced contour, a coastline) — keeps one marker per
    ``point_dense_cell`` instead, so that its markers stand
    apart with the curve visible between them, not a chain of rings hiding it. The same
    rule holds in every backend, because they all draw these layers. ``keys``: the
    curves' :class:`CurveKeys`, where the caller keeps them.
    """
    if scene.overlays.control_points is False or not curves:
        return None
    keys = keys or CurveKeys(curves, view, style)
    chosen = np.flatnonzero(_shown_curves(scene.overlays.control_points, curves, view, style,
                                          keys))
    if not chosen.size:
        return None
    points = _same_dim([curves[i].points for i in chosen])
    centers = np.concatenate(points)[keys.markers(chosen)]
    discs = Discs(centers, style.point_rim_color, style.point_diameter,
                  style.point_fill_color, style.point_fill_diameter)
    return Layer("control-points", [discs])


def joint_order(joint: Any) -> str:
    """The continuity marker class of a joint (a :func:`splines.analysis.continuity`
    record): "C2", "C1", "G1" or "C0".

    Examples
    --------
    >>> joints = splines.CatmullRomSpline([[0, 0], [1, 1], [2, 0], [3, 1]]).continuity()
    >>> [joint_order(j) for j in joints]
    ['C1', 'C1']
    """
    if joint.parametric >= 2:
        return "C2"
    if joint.parametric == 1:
        return "C1"
    if joint.geometric >= 1:
        return "G1"
    return "C0"


def curvature_comb_layer(scene: Any, curves: Sequence[Any], view: View, style: OverlayStyle
                         ) -> Layer | None:
    """Each curve's curvature comb, in window pixels: teeth along ``-κN`` (the outside of
    each bend), ``comb_samples`` a segment, the longest ``comb_tooth`` px long, and the
    line through their tips.

    ``κN`` comes from :func:`splines.surgery.curvature_vectors`; a tooth's direction is
    the projection of ``-κN`` at its sample, its length proportional to ``|κ|`` over the
    curve (in 2D exactly; in 3D as projected).
    """
    if not scene.overlays.curvature_comb or not curves:
        return None
    return _comb_combine(scene, _comb_pieces(scene, curves, range(len(curves)), view, style),
                         curves, view, style)


def _comb_pieces(scene: Any, curves: Sequence[Any], indices: Iterable[int], view: View,
                 style: OverlayStyle) -> list[Any]:
    from splines import surgery

    stroke = Style(style.comb_color, style.comb_width)
    pieces: list[Any] = []
    for index in indices:
        curve = curves[index]
        pieces.append(None)
        count = min(int(curve.segments) * style.comb_samples, style.comb_teeth_max) + 1
        t = np.linspace(0, curve.segments, count)
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            position = _pad3(curve.evaluate(t))
            kappa = _pad3(surgery.curvature_vectors(curve, t))
            magnitude = np.linalg.norm(kappa, axis=1)
            largest = float(np.nanmax(magnitude)) if len(magnitude) else 0.0
            if not (np.isfinite(largest) and largest > 0):
                continue
            # NB: a small step along -κN, projected: its direction on screen, and a length
            # proportional to |κ| (a perspective foreshortens it with the curve).
            extent = float(np.ptp(position, axis=0).max()) or 1.0
            reach = 1e-3 * extent / largest
            base, base_w = project_to_pixels(position, view.mvp, view.viewport)
            tip, tip_w = project_to_pixels(position - kappa * reach, view.mvp, view.viewport)
            offset = tip - base
            longest = float(np.nanmax(np.linalg.norm(offset, axis=1)))
            if not (np.isfinite(longest) and longest > 0):
                continue
            tips = base + offset * (style.comb_tooth / longest)
        good = (base_w > 0) & (tip_w > 0) & np.isfinite(base).all(axis=1) \
            & np.isfinite(tips).all(axis=1)
        if good.any():
            pieces[-1] = [Segments(base[good], tips[good], stroke),
                          Polylines([tips[good]], [False], stroke)]
    return pieces


def _comb_combine(scene: Any, pieces: Sequence[Any], curves: Sequence[Any], view: View,
                  style: OverlayStyle) -> Layer:
    return Layer("curvature-combs", [p for piece in pieces if piece for p in piece],
                 space="pixels")


def continuity_markers_layer(scene: Any, curves: Sequence[Any], view: View,
                             style: OverlayStyle) -> Layer | None:
    """A disc at each joint of each curve, coloured by its order (:func:`joint_order`,
    ``continuity_colors``): C2 green, C1 blue, G1 orange, C0 red — what
    ``splineview check`` reports, where it is."""
    if not scene.overlays.continuity_markers or not curves:
        return None
    return _joints_combine(scene, _joint_pieces(scene, curves, range(len(curves)), view,
                                                style), curves, view, style)


def _joint_pieces(scene: Any, curves: Sequence[Any], indices: Iterable[int], view: View,
                  style: OverlayStyle) -> list[Any]:
    """Per curve: order → the positions of its joints of that order."""
    from splines import analysis

    pieces: list[Any] = []
    for index in indices:
        curve = curves[index]
        own: dict[str, np.ndarray] = {}
        pieces.append(own)
        # NB: analysis numbers a joint by the segment that starts there, i.e. by its t
        # (Curve.continuity numbers it by the user's key instead).
        joints = analysis.continuity(curve.coefficients(), curve.closed)
        if not joints:
            continue
        orders = np.array([joint_order(j) for j in joints])
        where = np.array([j.index for j in joints], dtype=np.float64)
        positions = curve.evaluate(np.clip(where, 0, curve.segments))
        for order in style.continuity_colors:
            chosen = positions[orders == order]
            if len(chosen):
                own[order] = chosen
    return pieces


def _joints_combine(scene: Any, pieces: Sequence[Any], curves: Sequence[Any], view: View,
                    style: OverlayStyle) -> Layer:
    layer = Layer("continuity-markers")
    for order, color in style.continuity_colors.items():
        centers = [piece[order] for piece in pieces if order in piece]
        if centers:
            layer.primitives.append(Discs(np.concatenate(_same_dim(centers)), color,
                                          style.continuity_diameter))
    return layer


# ---------------------------------------------------------------------- readable pictures


def shown(value: bool | None, automatic: bool) -> bool:
    """An overlay's setting: ``value`` when the scene gives one, else ``automatic``.

    Examples
    --------
    >>> shown(None, True), shown(False, True)
    (True, False)
    """
    return automatic if value is None else bool(value)


def _ink(scene: Any, dark: RGBA, light: RGBA) -> RGBA:
    """``dark`` on a light background, ``light`` on a dark one."""
    r, g, b, _ = _color(scene.background)
    return dark if 0.2126 * r + 0.7152 * g + 0.0722 * b >= 0.45 else light


def _nice_step(span: float, count: float) -> float:
    """The 1, 2, 2.5 or 5 × 10^k step nearest to ``span / count`` (by ratio)."""
    raw = span / max(float(count), 1.0)
    if not (np.isfinite(raw) and raw > 0):
        return 1.0
    magnitude = 10.0 ** np.floor(np.log10(raw))
    steps = np.array([1.0, 2.0, 2.5, 5.0, 10.0]) * magnitude
    return float(steps[np.argmin(np.abs(np.log(steps / raw)))])


def nice_ticks(low: float, high: float, count: float) -> tuple[np.ndarray, float]:
    """Tick values of a "nice" step (1, 2, 2.5 or 5 × 10^k) in [low, high], about ``count``.

    Returns
    -------
    values : (n,) float64
    step : float

    Examples
    --------
    >>> nice_ticks(0.0, 10.0, 5)
    (array([ 0.,  2.,  4.,  6.,  8., 10.]), 2.0)
    >>> nice_ticks(2004.6, 2008.8, 5)[0]
    array([2005., 2006., 2007., 2008.])
    """
    step = _nice_step(high - low, count)
    first = np.ceil(low / step - 1e-9)
    last = np.floor(high / step + 1e-9)
    if not (np.isfinite(first) and np.isfinite(last)) or last - first > 1000:
        return np.zeros(0), step
    values = np.arange(first, last + 1) * step + 0.0  # NB: + 0.0 turns -0.0 into 0.0
    return values, step


def tick_labels(values: np.ndarray, step: float) -> list[str]:
    """Labels for ticks ``step`` apart: as many decimals as the step needs, no more.

    Examples
    --------
    >>> tick_labels(np.array([-0.5, 0.0, 0.25]), 0.25)
    ['-0.50', '0', '0.25']
    >>> tick_labels(np.array([2e6, 4e6]), 2e6)
    ['2e+06', '4e+06']
    """
    decimals = next((d for d in range(13) if abs(round(step, d) - step) <= 1e-9 * step), 12)
    largest = float(np.max(np.abs(values))) if len(values) else 0.0
    labels = []
    for value in values:
        if value == 0 or abs(value) < 1e-9 * step:
            labels.append("0")
        elif largest >= 1e6 and step >= 1e4:
            digits = max(1, int(np.floor(np.log10(largest))) - int(np.floor(np.log10(step))) + 1)
            labels.append(f"{value:.{digits}g}")
        else:
            labels.append(f"{value:.{decimals}f}")
    return labels


def _label(text: str, x: float, y_up: float, size: float, color: RGBA, view: View,
           align: str = "center") -> Text:
    """A :class:`Text` whose ``align`` point ("left", "center", "right") of its middle line
    is at window pixel ``(x, y_up)`` (y up), as the layers lay text out."""
    import viewer.fonts as fonts

    width = fonts.text_width(text, size)
    left = {"left": x, "center": x - width / 2, "right": x - width}[align]
    # NB: Text.position is the top-left corner, y down, with the baseline at top + size
    # (as the SVG exporter writes it); digits and lower case centre ~0.36 em above it.
    top = (view.viewport[1] - y_up) + 0.36 * size - size
    return Text((float(left), float(top)), text, color, float(size))


def _all_keys(curves: Sequence[Any]) -> np.ndarray:
    return np.concatenate(_same_dim([curve.points for curve in curves]))


def grid_layer(scene: Any, curves: Sequence[Any], view: View, style: OverlayStyle
               ) -> Layer | None:
    """3D: a ground grid under the curves, in the plane normal to the camera's up axis.

    The ground is the coordinate plane whose axis is nearest to ``camera.up`` (z for
    ``up = (0, 0, 1)``), placed just under the lowest point of the curves along it (the
    lowest of their Bezier points, less 2 % of their extent); the grid covers their
    extent in the other two axes (plus a margin) with lines a nice step apart.
    """
    if not view.three_d or not shown(scene.overlays.grid, True) or not curves:
        return None
    # NB: the curves' Bezier points, not the keys: an interpolating curve overshoots its
    # keys, and the curve lies in the hull of its Bezier points (so wholly above the grid).
    keys = _pad3(np.concatenate(_same_dim([c.to_bezier().reshape(-1, c.points.shape[1])
                                           for c in curves])))
    up = np.asarray(scene.camera.up, dtype=np.float64)
    axis = int(np.argmax(np.abs(up)))
    low, high = keys.min(axis=0), keys.max(axis=0)
    a, b = [i for i in range(3) if i != axis]
    span = max(high[a] - low[a], high[b] - low[b])
    if not np.isfinite(span):
        return None
    if span <= 0:
        span = max(float(np.abs(keys).max()), 1.0)
    # NB: a little below the lowest point, so a curve touching the ground is not cut by it.
    drop = 0.02 * max(span, high[axis] - low[axis])
    floor = low[axis] - drop if up[axis] > 0 else high[axis] + drop
    step = _nice_step(span * 1.2, style.grid_lines)
    lines = {}
    for i in (a, b):
        first = np.floor((low[i] - 0.1 * span) / step)
        last = np.ceil((high[i] + 0.1 * span) / step)
        lines[i] = np.arange(first, last + 1) * step
    starts, ends = [], []
    for along, across in ((a, b), (b, a)):
        for value in lines[along]:
            start, end = np.zeros(3), np.zeros(3)
            start[axis] = end[axis] = floor
            start[along] = end[along] = value
            start[across], end[across] = lines[across][0], lines[across][-1]
            starts.append(start)
            ends.append(end)
    # The grid's colour: a step from the background toward black (or white, on a dark one).
    background = np.array(_color(scene.background)[:3])
    toward = np.zeros(3) if _ink(scene, (0, 0, 0, 1), (1, 1, 1, 1))[0] == 0 else np.ones(3)
    color = (*(background + style.grid_contrast * (toward - background)), 1.0)
    grid = Segments(np.array(starts), np.array(ends), Style(color, style.grid_width))
    return Layer("grid", [grid], depth_test=True)


def halo_layer(scene: Any, curves: Sequence[Any], view: View, style: OverlayStyle
               ) -> Layer | None:
    """3D: each curve once more, wider and in the background colour, just behind it.

    Drawn after the grid and before the curves, depth-tested, a halo hides whatever is
    drawn after it behind its curve within a few pixels of it: where a nearer stroke
    crosses a farther one, the farther one has a gap (the over/under of a knot diagram).
    The GL backend writes only the halos' depth (one pass; the grid shows through the
    gaps); the SVG, which has no depth, paints them in the background colour, under the
    curves. Each halo sits behind its own curve
    by its depth slope times ``halo_depth_slope`` halo widths (:attr:`Layer.depth_offset`):
    the curve's own neighbouring pieces, however steeply they recede, stay in front of it;
    and by ``halo_depth_share`` of the depth range in view, so that where the stroke bends
    in depth it stays whole (the halos cut strokes farther behind than that).
    """
    if not view.three_d or not shown(scene.overlays.halo, True) or scene.overlays.tubes:
        return None
    return _halo_combine(scene, _halo_pieces(scene, curves, range(len(curves)), view, style),
                         curves, view, style)


def _halo_pieces(scene: Any, curves: Sequence[Any], indices: Iterable[int], view: View,
                 style: OverlayStyle) -> list[Any]:
    background = (*_color(scene.background)[:3], 1.0)
    pieces = []
    for index in indices:
        spec = scene.curves[index]
        own = Style(_color(spec.color), float(spec.width))
        pieces.append(CurvePrimitive(index, curves[index],
                                     Style(background, halo_width(own.width, style)),
                                     spec.kind, halo_of=own))
    return pieces


def _halo_combine(scene: Any, pieces: Sequence[Any], curves: Sequence[Any], view: View,
                  style: OverlayStyle) -> Layer:
    layer = Layer("halos", list(pieces), depth_test=True)
    widest = max((p.style.width for p in pieces), default=0.0)
    # NB: a constant in NDC alone is no distance at all for a scene deep in a perspective
    # (NDC depth crowds toward 1): 1e-5 left 1 px cracks across the nearest stroke of the
    # gallery's trefoil, whose whole depth spans 1.2e-3 NDC. A share of what is seen
    # scales with the scene and still cuts where strokes cross a few percent apart.
    seen = visible_depth_range(curves, view)
    span = 2.0 * (seen[1] - seen[0]) if seen is not None else 0.0
    layer.depth_offset = (style.halo_depth_slope * widest,
                          style.halo_depth_constant + style.halo_depth_share * span)
    return layer


def halo_width(width: float, style: OverlayStyle) -> float:
    """The width (px) of the halo of a stroke ``width`` px wide: a gap of ``halo_gap`` px
    or ``halo_fraction`` of the width, whichever is more, on each side.

    The GL backend widens the curves' records by the same rule (``shaders/line.geom``).

    Examples
    --------
    >>> halo_width(4.0, OverlayStyle()), halo_width(12.0, OverlayStyle())
    (8.0, 18.0)
    """
    return float(width) + 2 * max(style.halo_gap, style.halo_fraction * float(width))


def _gizmo(scene: Any, view: View, style: OverlayStyle) -> Layer:
    """The world axes as seen by the camera, in the bottom-left corner (pixel space)."""
    rotation = look_at(scene.camera.eye, scene.camera.target, scene.camera.up)[:3, :3]
    centre = np.array(style.gizmo_centre)
    ink = _ink(scene, (0.2, 0.2, 0.2, 1.0), (0.85, 0.85, 0.85, 1.0))
    layer = Layer("axes", space="pixels")
    # Farthest arm first: the nearer ones are painted over it.
    for axis in np.argsort(rotation[2], kind="stable"):
        direction = rotation[:2, axis]
        tip = centre + style.gizmo_length * direction
        color = style.gizmo_colors[axis]
        layer.primitives.append(Segments(centre[None], tip[None],
                                         Style(color, style.gizmo_width)))
        length = float(np.linalg.norm(direction))
        label = tip + 9.0 * (direction / length if length > 1e-6 else np.array([0.0, 1.0]))
        layer.primitives.append(_label("xyz"[axis], *label, style.tick_label_size, color, view))
    layer.primitives.append(Discs(centre[None], ink, 4.0))
    return layer


def _axes_2d(scene: Any, view: View, style: OverlayStyle) -> Layer:
    """Axes along the left and bottom edges with nice ticks and their labels."""
    import viewer.fonts as fonts

    width, height = view.viewport
    x0, y0, x1, y1 = fit_bounds(scene.camera.bounds, view.viewport,
                                getattr(scene.camera, "aspect", "equal"))
    ink = _ink(scene, (0.25, 0.25, 0.25, 1.0), (0.8, 0.8, 0.8, 1.0))
    size, tick = style.tick_label_size, style.tick_length
    layer = Layer("axes", space="pixels")
    edges = Segments(np.array([[0.0, 0.5], [0.5, 0.0]]),
                     np.array([[float(width), 0.5], [0.5, float(height)]]),
                     Style(ink, style.axis_width))

    def ticks(low: float, high: float, pixels: int, label_width: bool) -> tuple:
        count = max(2.0, pixels / style.tick_spacing)
        while True:
            values, step = nice_ticks(low, high, count)
            labels = tick_labels(values, step)
            spacing = pixels * step / (high - low)
            need = (max(fonts.text_width(t, size) for t in labels) + 10 if label_width
                    else 2.2 * size) if labels else 0
            if spacing >= need or count <= 1.0:
                return values, labels
            count /= 1.5

    y_values, y_labels = ticks(y0, y1, height, False)
    y_pixels = (y_values - y0) / (y1 - y0) * height
    keep_y = (y_pixels > tick + size + 6) & (y_pixels < height - 0.6 * size - 2)
    label_room = max((fonts.text_width(t, size) for t, k in zip(y_labels, keep_y, strict=True)
                      if k), default=0.0)
    x_values, x_labels = ticks(x0, x1, width, True)
    x_pixels = (x_values - x0) / (x1 - x0) * width
    half = np.array([fonts.text_width(t, size) / 2 for t in x_labels])
    keep_x = (x_pixels - half > label_room + tick + 8) & (x_pixels + half < width - 2)
    starts = [np.c_[x_pixels, np.full(len(x_pixels), 0.5)],
              np.c_[np.full(len(y_pixels), 0.5), y_pixels]]
    ends = [np.c_[x_pixels, np.full(len(x_pixels), 0.5 + tick)],
            np.c_[np.full(len(y_pixels), 0.5 + tick), y_pixels]]
    marks = Segments(np.concatenate(starts), np.concatenate(ends), Style(ink, style.axis_width))
    layer.primitives += [edges, marks]
    for text, x, keep in zip(x_labels, x_pixels, keep_x, strict=True):
        if keep:
            layer.primitives.append(_label(text, x, tick + 4 + 0.64 * size, size, ink, view))
    for text, y, keep in zip(y_labels, y_pixels, keep_y, strict=True):
        if keep:
            layer.primitives.append(_label(text, tick + 4, y, size, ink, view, "left"))
    return layer


def axes_layer(scene: Any, curves: Sequence[Any], view: View, style: OverlayStyle
               ) -> Layer | None:
    """3D: an axis gizmo (x red, y green, z blue) in a corner; 2D, when asked for: axes
    with ticks and labels along the left and bottom edges of the picture."""
    if view.three_d:
        return _gizmo(scene, view, style) if shown(scene.overlays.axes, True) else None
    return _axes_2d(scene, view, style) if shown(scene.overlays.axes, False) else None


def _legend_entries(scene: Any) -> list[tuple[str, Any]]:
    """(label, spec) of the curves a legend lists: the named ones; asked for explicitly,
    every curve, an unnamed one labelled by its kind."""
    if not shown(scene.overlays.legend, any(spec.name for spec in scene.curves)):
        return []
    if scene.overlays.legend:
        return [(spec.name or spec.kind, spec) for spec in scene.curves]
    return [(spec.name, spec) for spec in scene.curves if spec.name]


def _fit_text(text: str, size: float, room: float) -> str:
    """``text``, cut with an ellipsis to at most ``room`` pixels wide."""
    import viewer.fonts as fonts

    if fonts.text_width(text, size) <= room:
        return text
    low, high = 0, len(text)
    while low < high:  # the longest prefix that fits with the ellipsis
        middle = (low + high + 1) // 2
        if fonts.text_width(text[:middle] + "…", size) <= room:
            low = middle
        else:
            high = middle - 1
    return text[:low] + "…"


_LEGEND_CELL = 4.0   # px: the grid the legend's placement measures what it would cover in


def _trace(paths: Sequence[np.ndarray], step: float, limit: float, budget: int
           ) -> tuple[np.ndarray, float]:
    """Points at most ``step`` apart along polylines of window pixels (each (n, 2)), and
    the step used: longer when more than ``budget`` points would be needed; pieces longer
    than ``limit`` px get no more points than ``limit`` needs (they cross the picture)."""
    paths = [p for p in paths if len(p)]
    if not paths:
        return np.zeros((0, 2)), step
    points = np.concatenate(paths)
    owner = np.repeat(np.arange(len(paths)), [len(p) for p in paths])
    a, b = points[:-1], points[1:]
    with np.errstate(invalid="ignore", over="ignore"):
        length = np.linalg.norm(b - a, axis=1)
    good = (owner[1:] == owner[:-1]) & np.isfinite(length)
    a, b, length = a[good], b[good], np.minimum(length[good], limit)
    step = max(step, float(length.sum()) / budget)
    count = np.maximum(np.ceil(length / step), 1).astype(np.int64)
    first = np.cumsum(count) - count
    piece = np.repeat(np.arange(len(count)), count)
    fraction = (np.arange(int(count.sum())) - first[piece]) / count[piece]
    traced = a[piece] + (b - a)[piece] * fraction[:, None]
    ends = points[np.isfinite(points).all(axis=1)]
    return np.concatenate([traced, ends[-1:]]), step


def _widen(grid: np.ndarray, reach: int) -> np.ndarray:
    """``grid`` with every True cell grown to a square ``2 reach + 1`` cells wide."""
    for axis in (0, 1):
        widened = grid.copy()
        for shift in range(1, reach + 1):
            if axis == 0:
                widened[shift:] |= grid[:-shift]
                widened[:-shift] |= grid[shift:]
            else:
                widened[:, shift:] |= grid[:, :-shift]
                widened[:, :-shift] |= grid[:, shift:]
        grid = widened
    return grid


def _occupancy(scene: Any, curves: Sequence[Any], view: View, style: OverlayStyle
               ) -> np.ndarray:
    """What a legend should not cover: (rows, cols) bool over cells of ``_LEGEND_CELL``
    px (row 0 at the bottom), True where a curve's stroke, a key marker or the control
    graph is drawn, or where the axes (2D) or the gizmo (3D) are."""
    width, height = view.viewport
    cell = _LEGEND_CELL
    grid = np.zeros((int(np.ceil(height / cell)), int(np.ceil(width / cell))), dtype=bool)
    markers = _shown_curves(scene.overlays.control_points, curves, view, style) \
        if scene.overlays.control_points is not False else np.zeros(len(curves), dtype=bool)
    graphs = _shown_curves(scene.overlays.control_graph, curves, view, style) \
        if scene.overlays.control_graph is not False else np.zeros(len(curves), dtype=bool)
    radius = 2.0 + max([0.5 * float(spec.width) for spec in scene.curves] or [0.0])
    if markers.any():
        radius = max(radius, 0.5 * style.point_diameter + 1.0)
    # NB: at most about 40,000 samples and 200,000 traced points whatever the scene (a
    # window rebuilds this each frame of a drag): more curves, coarser samples.
    segments = sum(int(curve.segments) for curve in curves)
    per_segment = int(np.clip(40000 // max(segments, 1), 1, 16))
    lines = []
    for index, curve in enumerate(curves):
        lines.append(curve.sample(per_segment) if curve.segments <= 4000 else curve.points)
        if graphs[index]:
            lines.append(curve.points)
    if lines:
        # All curves projected at once, traced about a cell apart, marked in the grid, and
        # the grid (not each point) widened by the strokes' radius.
        lengths = [len(line) for line in lines]
        pixels, clip_w = project_to_pixels(np.concatenate(_same_dim(lines)), view.mvp,
                                           view.viewport)
        pixels[~(clip_w > 0)] = np.nan
        traced, step = _trace(np.split(pixels, np.cumsum(lengths)[:-1]), cell,
                              2.0 * (width + height), 200_000)
        inside = (traced[:, 0] >= -radius) & (traced[:, 0] < width + radius) \
            & (traced[:, 1] >= -radius) & (traced[:, 1] < height + radius)
        traced = traced[inside]
        cols = np.clip(np.floor(traced[:, 0] / cell).astype(np.int64), 0, grid.shape[1] - 1)
        rows = np.clip(np.floor(traced[:, 1] / cell).astype(np.int64), 0, grid.shape[0] - 1)
        grid[rows, cols] = True
        # A trace ``step`` apart passes within half a step of every cell it crosses.
        grid = _widen(grid, int(np.ceil((radius + 0.5 * step) / cell)))
    if shown(scene.overlays.axes, view.three_d):
        if view.three_d:   # the gizmo's square
            side = int(np.ceil((style.gizmo_centre[0] + style.gizmo_length + 16) / cell))
            grid[:side, :side] = True
        else:              # the tick labels along the left and bottom edges
            grid[:, : int(np.ceil(40.0 / cell))] = True
            grid[: int(np.ceil(24.0 / cell)), :] = True
    return grid


def _legend_place(grid: np.ndarray, box: tuple[float, float], margin: float,
                  viewport: tuple[int, int]) -> tuple[float, float, int]:
    """Where a legend box of ``box`` = (width, height) px goes: ``(x, y, covered)``, its
    lowest corner in window pixels and how many occupied cells it would cover (-1: it
    does not fit the picture).

    A free corner first (top right, top left, bottom right, bottom left); else the free
    place nearest to a corner; else the least covered place (ties: nearest a corner).
    """
    cell = _LEGEND_CELL
    width, height = viewport
    box_w, box_h = float(box[0]), float(box[1])
    if box_w > width - 2 * margin or box_h > height - 2 * margin:
        return (float(margin), float(height - margin - box_h), -1)
    table = np.zeros((grid.shape[0] + 1, grid.shape[1] + 1), dtype=np.int64)
    table[1:, 1:] = grid.cumsum(axis=0).cumsum(axis=1)

    def covered(x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Occupied cells under boxes with lowest corners (x, y), arrays of pixels."""
        c0 = np.clip(np.floor(x / cell).astype(np.int64), 0, grid.shape[1])
        r0 = np.clip(np.floor(y / cell).astype(np.int64), 0, grid.shape[0])
        c1 = np.clip(np.ceil((x + box_w) / cell).astype(np.int64), 0, grid.shape[1])
        r1 = np.clip(np.ceil((y + box_h) / cell).astype(np.int64), 0, grid.shape[0])
        return table[r1, c1] - table[r0, c1] - table[r1, c0] + table[r0, c0]

    right, top = width - margin - box_w, height - margin - box_h
    corners = np.array([(right, top), (margin, top), (right, margin), (margin, margin)])
    at_corners = covered(corners[:, 0], corners[:, 1])
    free = np.flatnonzero(at_corners == 0)
    if free.size:
        x, y = corners[free[0]]
        return (float(x), float(y), 0)
    # Every place a cell apart between the margins, and the corners' distance to break ties.
    xs = np.concatenate([np.arange(margin, right, cell), [right]])
    ys = np.concatenate([np.arange(margin, top, cell), [top]])
    x, y = np.meshgrid(xs, ys)
    counts = covered(x, y)
    distance = np.min([np.hypot(x - cx, y - cy) for cx, cy in corners], axis=0)
    score = counts * (10.0 * (width + height)) + distance
    best = np.unravel_index(int(np.argmin(score)), score.shape)
    return (float(x[best]), float(y[best]), int(counts[best]))


def legend_layer(scene: Any, curves: Sequence[Any], view: View, style: OverlayStyle
                 ) -> Layer | None:
    """The curves' names beside colour swatches, framed, where it covers no data.

    Shown when a curve has a ``name`` (``overlays.legend`` null), or always with
    ``overlays.legend: true``. It goes to the first free corner (top right, top left,
    bottom right, bottom left) — free of the curves' strokes, their markers and control
    graphs, and of the axes; when every corner is taken, to the free place nearest a
    corner (a gap between the curves, or outside their box), in smaller text if it fits
    nowhere at full size; and where nothing is free, to the least covered place.
    """
    entries = _legend_entries(scene)
    if not entries:
        return None
    width, height = view.viewport
    grid = _occupancy(scene, curves, view, style)
    margin = style.legend_margin
    for scale in (1.0, 0.85, 0.72):
        layout = _legend_box(entries, style.legend_text_size * scale, style, view, scale)
        x, y, covered = _legend_place(grid, layout[0], margin, (width, height))
        if covered == 0:
            break
    else:
        # Nowhere free, even smaller: full size, at the least covered place.
        scale = 1.0
        layout = _legend_box(entries, style.legend_text_size, style, view, scale)
        x, y, _ = _legend_place(grid, layout[0], margin, (width, height))
    (box_w, box_h), entries, size, row, pad = layout
    x, y = float(np.floor(x)) + 0.5, float(np.floor(y)) + 0.5
    ink = _ink(scene, (0.1, 0.1, 0.1, 1.0), (0.9, 0.9, 0.9, 1.0))
    frame = np.array([[x, y], [x + box_w, y], [x + box_w, y + box_h], [x, y + box_h]])
    layer = Layer("legend", space="pixels")
    panel = (*_color(scene.background)[:3], 0.85)
    layer.primitives.append(Rect((x, y), (box_w, box_h), panel))
    layer.primitives.append(Polylines([frame], [True], Style(
        _ink(scene, (0.75, 0.75, 0.75, 1.0), (0.4, 0.4, 0.4, 1.0)), 1.0)))
    swatch_length = style.legend_swatch * scale
    for number, (label, spec) in enumerate(entries):
        middle = y + box_h - pad - 0.5 * size - number * row
        if spec is not None:
            start = np.array([[x + pad, middle]])
            end = start + [swatch_length, 0.0]
            swatch = Style(_color(spec.color), float(np.clip(spec.width, 2.0, 8.0)))
            layer.primitives.append(Segments(start, end, swatch))
        layer.primitives.append(_label(label, x + pad + swatch_length + 8 * scale, middle,
                                       size, ink, view, "left"))
    return layer


def _legend_box(entries: list[tuple[str, Any]], size: float, style: OverlayStyle, view: View,
                scale: float) -> tuple:
    """The legend's ((width, height), entries, text size, row, padding) at ``scale``."""
    import viewer.fonts as fonts

    width, height = view.viewport
    row, pad = style.legend_row * scale, style.legend_padding * scale
    swatch = style.legend_swatch * scale
    margin = style.legend_margin
    # What fits: as many rows as the picture is tall (the last one says how many more),
    # labels as long as it is wide (cut with an ellipsis).
    rows = max(1, int((height - 2 * margin - 2 * pad - size) // row) + 1)
    if len(entries) > rows:
        entries = [*entries[: rows - 1], (f"and {len(entries) - rows + 1} more", None)]
    room = max(width - 2 * margin - 2 * pad - swatch - 8 * scale, 4 * size)
    entries = [(_fit_text(label, size, room), spec) for label, spec in entries]
    text_width = max(fonts.text_width(label, size) for label, _ in entries)
    box_w = 2 * pad + swatch + 8 * scale + text_width
    box_h = 2 * pad + row * (len(entries) - 1) + size
    return (box_w, box_h), entries, size, row, pad


def window_depth(points: np.ndarray, mvp: np.ndarray) -> np.ndarray:
    """Window depth in [0, 1] (``gl_FragCoord.z``) of scene points, NaN behind the eye.

    Examples
    --------
    >>> from viewer.camera import orthographic
    >>> window_depth(np.array([[0.0, 0.0, 0.5]]), orthographic(-1, 1, -1, 1)).round(3)
    array([0.25])
    """
    homogeneous = np.ones((len(points), 4))
    homogeneous[:, :3] = _pad3(np.asarray(points, dtype=np.float64))
    clip = homogeneous @ np.asarray(mvp, dtype=np.float64).T
    with np.errstate(divide="ignore", invalid="ignore"):
        depth = 0.5 * (clip[:, 2] / clip[:, 3] + 1.0)
    return np.where(clip[:, 3] > 0, depth, np.nan)


def depth_fade_factor(depth: np.ndarray, fade: tuple[float, float, float]) -> np.ndarray:
    """Opacity factor of strokes at window ``depth``: 1 at ``depth_near``, falling
    linearly to ``1 - strength`` at ``depth_far`` (``fade = (strength, near, far)``).

    The line stage (``shaders/line.frag``) computes the same per fragment from
    ``gl_FragCoord.z``; the SVG exporter per piece of curve.

    Examples
    --------
    >>> depth_fade_factor(np.array([0.2, 0.4, 0.6]), (0.5, 0.2, 0.6))
    array([1.  , 0.75, 0.5 ])
    """
    strength, near, far = fade
    where = np.clip((np.asarray(depth, dtype=np.float64) - near) / (far - near), 0.0, 1.0)
    return 1.0 - strength * where


def visible_depth_range(curves: Sequence[Any], view: View) -> tuple[float, float] | None:
    """(nearest, farthest) window depth of the curves where they are in the picture, or
    None when no part of them is (or in 2D).

    Samples each curve (16 a segment, fewer for long curves) and keeps those inside the
    view's frustum: a curve around the eye, most of it beside or behind the camera, spans
    only the depths of the part seen.

    Examples
    --------
    >>> from viewer.camera import look_at, perspective
    >>> mvp = perspective(60.0, 1.0, 0.1, 100.0) @ look_at((0, 0, 0), (0, 0, -1), (0, 1, 0))
    >>> view = View(mvp, (100, 100), True)
    >>> ring = splines.CatmullRomSpline([[3, 0, 0], [0, 0, -3], [-3, 0, 0], [0, 0, 3]],
    ...                                 closed=True)
    >>> near, far = visible_depth_range([ring], view)
    >>> bool(far - near < 0.01)     # only the arc ahead of the eye counts
    True
    """
    if not view.three_d or not curves:
        return None
    budget = max(1, 40000 // max(sum(int(c.segments) for c in curves), 1))
    parts = []
    for curve in curves:
        points = curve.sample(max(1, min(16, budget)))
        homogeneous = np.ones((len(points), 4))
        homogeneous[:, :3] = _pad3(np.asarray(points, dtype=np.float64))
        parts.append(homogeneous)
    clip = np.concatenate(parts) @ np.asarray(view.mvp, dtype=np.float64).T
    w = clip[:, 3]
    with np.errstate(invalid="ignore", over="ignore"):
        seen = (w > 0) & (np.abs(clip[:, :2]) <= 1.02 * w[:, None]).all(axis=1) \
            & (np.abs(clip[:, 2]) <= w)
        depth = 0.5 * (clip[seen, 2] / w[seen] + 1.0)
    depth = depth[np.isfinite(depth)]
    if not len(depth):
        return None
    return float(depth.min()), float(depth.max())


def _depth_fade(scene: Any, curves: Sequence[Any], view: View, style: OverlayStyle
                ) -> tuple[float, float, float] | None:
    """(strength, depth_near, depth_far) over what of the curves is in the picture
    (:func:`visible_depth_range`): the nearest visible stroke at full colour. None in 2D,
    turned off, or with everything seen at one depth."""
    if not view.three_d or not curves or not shown(scene.overlays.depth_fade, True):
        return None
    seen = visible_depth_range(curves, view)
    if seen is None:
        return None
    near, far = seen
    if not far - near > 1e-6:
        return None
    return (float(style.depth_fade), near, far)


def _tube_radius(scene: Any, view: View, width_px: float) -> float:
    """Scene units of half ``width_px`` at the camera target's distance (3D)."""
    camera = scene.camera
    distance = float(np.linalg.norm(np.subtract(camera.target, camera.eye, dtype=float)))
    pixel = 2 * distance * np.tan(np.radians(float(camera.fov)) / 2) / view.viewport[1]
    return 0.5 * float(width_px) * pixel


# ---------------------------------------------------------------------- surfaces


def _surface_specs(scene: Any) -> list[Any]:
    return list(getattr(scene, "surfaces", None) or [])


@dataclass
class SurfaceForm:
    """A scene surface as Bezier patches, and what it was made from (:func:`surface_form`).

    ``patches`` (N, 4, 4, 3) and ``weights`` (N, 4, 4) or None, read-only; ``key`` a digest
    of what they were made from (net, weights, kinds, closed, parameters; the patches of a
    patch set; the source and its curves); ``base`` the key of the form this one was
    derived from by an edit and ``changed`` the flat indices of the patches that edit
    converted again (None: made afresh); ``surfaces``: the :class:`splines.Surface` of a
    net, else None (:meth:`SurfaceSpec.to_surfaces` makes them when asked).
    """

    patches: np.ndarray
    weights: np.ndarray | None
    key: bytes
    base: bytes | None = None
    changed: np.ndarray | None = None
    surfaces: list[Any] | None = None


class _SurfaceForms:
    """The last Bezier form of each scene surface (by its place in ``scene.surfaces``) and
    a copy of what it was made from. A frame compares the spec with that copy: unchanged,
    the form is reused (a built surface is not rebuilt while its curves stay the same); a
    net that differs at a few points converts only the patches they touch
    (:meth:`splines.Surface.moved`: ≤ 4 × 4 of a b-spline net), a patch set the patches that
    differ; anything else is made afresh."""

    def __init__(self) -> None:
        self._held: dict[int, tuple[Any, SurfaceForm]] = {}

    def get(self, scene: Any, index: int, spec: Any) -> SurfaceForm:
        import hashlib
        import pickle

        digest = hashlib.blake2b(digest_size=20)
        if spec.source is not None:
            sources = [scene.curves[i] for i in spec.source.get("curves", [])
                       if isinstance(i, int) and 0 <= i < len(scene.curves)]
            digest.update(pickle.dumps(("source", spec.source, sources)))
            signature: Any = ("source",)
        elif spec.patches is not None:
            signature = ("patches", spec.patches.shape, np.shape(spec.weights))
        else:
            signature = ("net", spec.kinds, spec.closed, repr(spec._parameters()),
                         np.shape(spec.net), np.shape(spec.weights))
        digest.update(repr(signature).encode())
        for array in (spec.net, spec.patches, spec.weights):
            digest.update(b"-" if array is None else np.ascontiguousarray(array).tobytes())
        key = digest.digest()
        held = self._held.get(index)
        if held is not None and held[1].key == key:
            return held[1]
        form = None
        if held is not None and held[0][0] == signature and spec.source is None:
            form = self._edited(scene, spec, held, key)
        if form is None and signature[0] == "net":
            surface = spec.to_surfaces(scene)[0]
            form = SurfaceForm(surface.to_bezier().reshape(-1, 4, 4, 3),
                               None if surface.weights is None
                               else surface.bezier_weights().reshape(-1, 4, 4),
                               key, surfaces=[surface])
        elif form is None:
            form = SurfaceForm(*spec.bezier_patches(scene), key)
        for array in (form.patches, form.weights):
            if array is not None:
                array.setflags(write=False)
        own = (signature, None if spec.net is None else spec.net.copy(),
               None if spec.patches is None else spec.patches.copy(),
               None if spec.weights is None else spec.weights.copy())
        self._held[index] = (own, form)
        return form

    @staticmethod
    def _edited(scene: Any, spec: Any, held: tuple, key: bytes) -> SurfaceForm | None:
        """The held form with what changed converted again, or None when too much did."""
        (_, net, patches, weights), old = held
        if spec.net is not None:
            moved = (spec.net != net).any(axis=-1)
            if weights is not None:
                moved |= spec.weights != weights
            changed = np.argwhere(moved)
            if not 0 < len(changed) <= max(4, moved.size // 8) or old.surfaces is None:
                return None
            surface, (along_u, along_v) = old.surfaces[0].moved(
                spec.net, changed, None if weights is None else spec.weights)
            points, bezier_weights = surface.bezier_window(along_u, along_v)
            which = (along_u[:, None] * surface.patches[1] + along_v[None, :]).ravel()
            new_patches = np.array(old.patches)
            new_patches[which] = points.reshape(-1, 4, 4, 3)
            new_weights = None
            if old.weights is not None:
                new_weights = np.array(old.weights)
                new_weights[which] = bezier_weights.reshape(-1, 4, 4)
            return SurfaceForm(new_patches, new_weights, key, old.key, which, [surface])
        moved = (spec.patches != patches).any(axis=(1, 2, 3))
        if weights is not None:
            moved |= (spec.weights != weights).any(axis=(1, 2))
        which = np.flatnonzero(moved)
        if not 0 < len(which) <= max(4, len(moved) // 8):
            return None
        # NB: the checks of the changed patches only (the rest passed them before).
        type(spec)(patches=spec.patches[which],
                   weights=None if weights is None else spec.weights[which]).to_surfaces(scene)
        return SurfaceForm(spec.patches.copy(), None if weights is None else spec.weights.copy(),
                           key, old.key, which)


_SURFACE_FORMS = _SurfaceForms()


def surface_form(scene: Any, index: int) -> SurfaceForm:
    """``scene.surfaces[index]`` as Bezier patches (:class:`SurfaceForm`), converted again
    only as far as it changed since the last call for that place (see
    :class:`_SurfaceForms`).

    Raises
    ------
    ValueError
        As :meth:`viewer.scene.SurfaceSpec.bezier_patches`.

    Examples
    --------
    >>> from viewer.scene import Scene, SurfaceSpec
    >>> net = np.random.default_rng(0).random((32, 32, 3))
    >>> scene = Scene(surfaces=[SurfaceSpec("b-spline", net)])
    >>> len(surface_form(scene, 0).patches)
    961
    >>> scene.surfaces[0].net[10, 12] += 0.5
    >>> len(surface_form(scene, 0).changed)          # 4 x 4 patches converted again
    16
    """
    return _SURFACE_FORMS.get(scene, index, scene.surfaces[index])


class _SurfaceMemo:
    """Values derived from scene surfaces, kept by a digest of everything they depend on
    (the Bezier form, net, kinds, closed, parameters, source) and of what was asked:
    a teapot's seams or curvature range take a tenth of a second, Gumbo's half of one, too
    long for every frame, and two layers (the surface and its colour bar) ask for the same
    range."""

    def __init__(self, size: int = 16) -> None:
        self.size = size
        self._held: dict[tuple, Any] = {}

    def get(self, scene: Any, spec: Any, what: tuple, build: Callable[[], Any]) -> Any:
        place = _place(scene, spec)
        if place is not None:
            key = (surface_form(scene, place).key, what)
        else:
            # NB: a spec that is not one of the scene's (asked about on its own): by a digest
            # of its Bezier form, made afresh.
            import hashlib

            digest = hashlib.blake2b(digest_size=20)
            for array in (*spec.bezier_patches(scene), spec.net):
                digest.update(b"-" if array is None else np.ascontiguousarray(array).tobytes())
            digest.update(repr((spec.kinds, spec.closed, spec._parameters(), spec.source)
                               ).encode())
            key = (digest.digest(), what)
        found = self._held.get(key)
        if found is None:
            found = build()
            if len(self._held) >= self.size:
                self._held.pop(next(iter(self._held)))
            self._held[key] = found
        return found


_SURFACE_MEMO = _SurfaceMemo()


def _curvature_range(scene: Any, spec: Any, which: int) -> tuple[float, float]:
    """The range of the Gaussian (``which`` 0) or mean (1) curvature over the surface, from
    the numpy reference sampled 8 × 8 per patch: its 1st to 99th percentile, so that a few
    sharp spots (a spout's tip, a knob) do not wash the rest out; (-1, 1) when it has
    none. Kept per surface contents (:class:`_SurfaceMemo`)."""
    return _SURFACE_MEMO.get(scene, spec, ("curvature range", which),
                             lambda: _measured_curvature_range(scene, spec, which))


def _measured_curvature_range(scene: Any, spec: Any, which: int) -> tuple[float, float]:
    values = []
    for surface in spec.to_surfaces(scene):
        pu, pv = surface.patches
        u, v = np.meshgrid(np.linspace(0, pu, 8 * pu + 1), np.linspace(0, pv, 8 * pv + 1),
                           indexing="ij")
        with np.errstate(all="ignore"):
            values.append(np.asarray(surface.curvature(u, v)[which], dtype=np.float64).ravel())
    values = np.concatenate(values) if values else np.zeros(0)
    values = values[np.isfinite(values)]
    if not len(values):
        return (-1.0, 1.0)
    low, high = (float(v) for v in np.percentile(values, [1.0, 99.0]))
    if not high - low > 1e-12 * max(abs(low), abs(high), 1e-300):
        # NB: a constant curvature (a sphere, a plane) still needs a range to colour.
        spread = max(abs(low) * 0.1, 1e-9)
        low, high = low - spread, high + spread
    return (low, high)


def surface_style(scene: Any, spec: Any) -> SurfaceStyle:
    """The :class:`SurfaceStyle` of a scene surface: its ``color``, ``shading``,
    ``isocurves``, ``show_net`` (or ``overlays.surface_net``) and ``curvature_range``
    (automatic from the reference when the spec has none: :func:`_curvature_range`)."""
    shading = getattr(spec, "shading", None) or "lit"
    fixed = getattr(spec, "curvature_range", None)
    if shading in ("gaussian", "mean") and fixed is None:
        fixed = _curvature_range(scene, spec, 0 if shading == "gaussian" else 1)
    return SurfaceStyle(
        _color(getattr(spec, "color", None) or "#b0b4c0"), shading,
        bool(getattr(spec, "show_net", False) or getattr(scene.overlays, "surface_net", False)),
        tuple(int(n) for n in (getattr(spec, "isocurves", None) or (0, 0))),
        tuple(float(v) for v in fixed) if fixed is not None else (-1.0, 1.0))


def surfaces_layer(scene: Any, curves: Sequence[Any], view: View, style: OverlayStyle
                   ) -> Layer | None:
    """The scene's surfaces (``scene.surfaces``), opaque and depth-tested: each as its
    Bezier patches (:func:`surface_form`, what ``spec.bezier_patches(scene)`` gives,
    converted again only where an edit changed them) with its :func:`surface_style`."""
    specs = _surface_specs(scene)
    if not specs:
        return None
    layer = Layer("surfaces", depth_test=True)
    for index, spec in enumerate(specs):
        form = surface_form(scene, index)
        layer.primitives.append(SurfacePrimitive(
            form.patches, form.weights, surface_style(scene, spec), index,
            getattr(spec, "name", "") or "", form.key, form.base, form.changed))
    return layer


def surface_nets_layer(scene: Any, curves: Sequence[Any], view: View, style: OverlayStyle
                       ) -> Layer | None:
    """The control nets of the surfaces that show theirs: rows and columns dashed, the
    points as the curves' key markers. A net's rows and columns are its own
    (``spec.net``), or each patch's four of each for a patch set."""
    paths: list[np.ndarray] = []
    points: list[np.ndarray] = []
    for index, spec in enumerate(_surface_specs(scene)):
        if not (getattr(spec, "show_net", False)
                or getattr(scene.overlays, "surface_net", False)):
            continue
        net = getattr(spec, "net", None)
        if net is not None:
            nets = np.asarray(net, dtype=np.float64)[None]
        else:
            nets = surface_form(scene, index).patches
        paths.extend(nets.reshape(-1, nets.shape[2], 3))                   # rows along v
        paths.extend(nets.transpose(0, 2, 1, 3).reshape(-1, nets.shape[1], 3))  # along u
        points.append(np.unique(nets.reshape(-1, 3), axis=0))
    if not paths:
        return None
    net_style = Style(style.control_graph_color, style.control_graph_width, style.hull_dash)
    layer = Layer("surface-nets", [Polylines(paths, [False] * len(paths), net_style)],
                  depth_test=view.three_d)
    centers = np.concatenate(points)
    layer.primitives.append(Discs(centers[key_markers([centers], view, style)],
                                  style.point_rim_color, style.point_diameter,
                                  style.point_fill_color, style.point_fill_diameter))
    return layer


def seam_order(seam: Any) -> str:
    """The class of a surface seam (a :class:`splines.Seam`) as its overlay colours it:
    "G2", "G1" or "G0" (a gap counts as G0).

    Examples
    --------
    >>> x, y = np.mgrid[0:7, 0:4] / 3.0
    >>> [seam_order(s) for s in splines.Surface("bezier", np.dstack([x, y, 0 * x])).continuity()]
    ['G2']
    """
    return ("G0", "G1", "G2")[max(int(seam.geometric), 0)]


#: The curve marker colour (``OverlayStyle.continuity_colors``) each seam class takes.
SEAM_COLOR_OF = {"G2": "C2", "G1": "G1", "G0": "C0"}


def _toward_eye(points: np.ndarray, mvp: np.ndarray) -> np.ndarray:
    """Per point, the vector to the eye (perspective), or the unit vector toward the viewer
    (orthographic): the homogeneous eye is the mvp's preimage of clip (0, 0, 1, 0)."""
    eye = np.linalg.solve(np.asarray(mvp, dtype=np.float64), [0.0, 0.0, 1.0, 0.0])
    if abs(eye[3]) > 1e-12 * np.abs(eye[:3]).max():
        return eye[:3] / eye[3] - points
    direction = eye[:3] / np.linalg.norm(eye[:3])
    if (np.asarray(mvp)[2, :3] @ direction) > 0:   # NB: nearer is lower NDC depth
        direction = -direction
    return np.broadcast_to(direction * float(np.ptp(points, axis=0).max() or 1.0), points.shape)


def _seams_of(scene: Any, spec: Any, samples: int) -> tuple[np.ndarray, np.ndarray]:
    """``(points (S, samples, 3), orders (S,))`` of the seams of one scene surface, kept
    per surface contents (:class:`_SurfaceMemo`)."""
    def build() -> tuple[np.ndarray, np.ndarray]:
        surfaces = spec.to_surfaces(scene)
        seams = [seam for surface in surfaces for seam in surface.continuity()]
        if len(surfaces) > 1:
            seams += splines.patch_set_seams(surfaces)
        return (splines.seam_curves(surfaces, seams, samples),
                np.array([seam_order(seam) for seam in seams], dtype="<U2"))

    return _SURFACE_MEMO.get(scene, spec, ("seams", samples), build)


def surface_seams_layer(scene: Any, curves: Sequence[Any], view: View, style: OverlayStyle
                        ) -> Layer | None:
    """Every interior patch seam of every surface (inside a net: :meth:`splines.Surface.
    continuity`; between the patches of a set: :func:`splines.patch_set_seams`), stroked
    along the seam in the colour of its class (:func:`seam_order`, :data:`SEAM_COLOR_OF`):
    G2 as a C2 joint's marker, G1 as a G1 joint's, G0 as a C0 joint's. On with
    ``overlays.continuity_markers``, like the curves' markers."""
    specs = _surface_specs(scene)
    if not specs or not scene.overlays.continuity_markers:
        return None
    paths: dict[str, list[np.ndarray]] = {order: [] for order in SEAM_COLOR_OF}
    for spec in specs:
        points, orders = _seams_of(scene, spec, style.seam_samples)
        if not len(orders):
            continue
        if view.three_d:
            flat = points.reshape(-1, 3)
            points = (flat + style.seam_pull * _toward_eye(flat, view.mvp)).reshape(points.shape)
        for order in paths:
            paths[order].extend(points[orders == order])
    layer = Layer("surface-seams", depth_test=view.three_d)
    for order, chosen in paths.items():
        if chosen:
            color = style.continuity_colors[SEAM_COLOR_OF[order]]
            layer.primitives.append(Polylines(chosen, [False] * len(chosen),
                                              Style(color, style.seam_width)))
    return layer if layer.primitives else None


#: The normals overlay's colour (none of the seams', isocurves' or nets'), and its width.
NORMAL_COLOR: RGBA = (0.70, 0.20, 0.75, 1.0)
NORMAL_WIDTH = 1.5
#: About how many normals a surface shows at most (3 × 3 per patch, fewer on big ones).
NORMALS_PER_SURFACE = 2000


def surface_normals(scene: Any, spec: Any) -> tuple[np.ndarray, np.ndarray]:
    """``(starts (n, 3), ends (n, 3))``: the unit normals of a scene surface as segments,
    from the numpy reference (:meth:`splines.Surface.normal`, ``Su × Sv``) at ``k × k``
    parameter-cell centres of every patch (k = 3, fewer where that would exceed
    :data:`NORMALS_PER_SURFACE`), each 1/25 of the surface's size long. Kept per surface
    contents (:class:`_SurfaceMemo`).

    Examples
    --------
    >>> from viewer.scene import Scene, SurfaceSpec
    >>> x, y = np.mgrid[0:4, 0:4].astype(float)
    >>> scene = Scene(surfaces=[SurfaceSpec(net=np.dstack([x, y, 0 * x]))])
    >>> starts, ends = surface_normals(scene, scene.surfaces[0])
    >>> len(starts), np.round(ends - starts, 12)[0].tolist()
    (9, [0.0, 0.0, 0.12])
    """
    def build() -> tuple[np.ndarray, np.ndarray]:
        surfaces = spec.to_surfaces(scene)
        count = sum(int(np.prod(s.patches)) for s in surfaces)
        k = int(max(1, min(3, np.sqrt(NORMALS_PER_SURFACE / max(count, 1)))))
        cells = (np.arange(k) + 0.5) / k
        starts, directions = [], []
        for surface in surfaces:
            pu, pv = surface.patches
            u = (np.arange(pu)[:, None] + cells).ravel()
            v = (np.arange(pv)[:, None] + cells).ravel()
            uu, vv = np.meshgrid(u, v, indexing="ij")
            starts.append(surface.evaluate(uu, vv).reshape(-1, 3))
            directions.append(surface.normal(uu, vv).reshape(-1, 3))
        place = _place(scene, spec)
        points = (spec.bezier_patches(scene)[0] if place is None
                  else surface_form(scene, place).patches).reshape(-1, 3)
        length = float(np.ptp(points, axis=0).max()) / 25.0
        start = np.concatenate(starts)
        return start, start + length * np.concatenate(directions)

    return _SURFACE_MEMO.get(scene, spec, ("normals",), build)


def _place(scene: Any, spec: Any) -> int | None:
    """Where ``spec`` is in ``scene.surfaces`` (by identity), or None."""
    return next((i for i, s in enumerate(_surface_specs(scene)) if s is spec), None)


def surface_normals_layer(scene: Any, curves: Sequence[Any], view: View, style: OverlayStyle
                          ) -> Layer | None:
    """The normals of the surfaces that show theirs (``show_normals``): segments from the
    surface along its unit normal (:func:`surface_normals`), in :data:`NORMAL_COLOR`,
    depth-tested in 3D with their feet pulled toward the eye as the seams are (so the
    surface they stand on does not hide them)."""
    starts, ends = [], []
    for spec in _surface_specs(scene):
        if getattr(spec, "show_normals", False):
            start, end = surface_normals(scene, spec)
            starts.append(start)
            ends.append(end)
    if not starts:
        return None
    start, end = np.concatenate(starts), np.concatenate(ends)
    if view.three_d:
        start = start + style.seam_pull * _toward_eye(start, view.mvp)
        end = end + style.seam_pull * _toward_eye(end, view.mvp)
    return Layer("surface-normals", [Segments(start, end, Style(NORMAL_COLOR, NORMAL_WIDTH))],
                 depth_test=view.three_d)


def colorbar_layer(scene: Any, curves: Sequence[Any], view: View, style: OverlayStyle
                   ) -> Layer | None:
    """The colour bar of the first surface shaded by curvature: :data:`CURVATURE_COLORS`
    over its range, bottom to top, at the picture's right edge, with the range's ends and
    middle labelled."""
    for spec in _surface_specs(scene):
        shading = getattr(spec, "shading", None)
        if shading in ("gaussian", "mean"):
            break
    else:
        return None
    low, high = surface_style(scene, spec).curvature_range
    width, height = view.viewport
    steps, bar_w = 48, 14.0
    bar_h = min(240.0, 0.6 * height)
    x = width - 70.0
    y0 = 0.5 * (height - bar_h)
    ink = _ink(scene, (0.1, 0.1, 0.1, 1.0), (0.9, 0.9, 0.9, 1.0))
    layer = Layer("colorbar", space="pixels")
    stops = np.asarray(CURVATURE_COLORS)
    for k in range(steps):
        t = (k + 0.5) / steps * (len(stops) - 1)
        low_stop = min(int(t), len(stops) - 2)
        rgb = stops[low_stop] + (t - low_stop) * (stops[low_stop + 1] - stops[low_stop])
        layer.primitives.append(Rect((x, y0 + k * bar_h / steps), (bar_w, bar_h / steps + 0.5),
                                     (*(float(c) for c in rgb), 1.0)))
    values = np.array([low, 0.5 * (low + high), high])
    labels = [f"{v:.3g}" for v in values]
    for label, where in zip(labels, (y0, y0 + 0.5 * bar_h, y0 + bar_h), strict=True):
        layer.primitives.append(_label(label, x + bar_w + 4, where, style.tick_label_size, ink,
                                       view, "left"))
    title = "K" if shading == "gaussian" else "H"
    layer.primitives.append(_label(title, x, y0 + bar_h + 14, style.tick_label_size, ink,
                                   view, "left"))
    return layer


#: The scene's layers, bottom to top.
SCENE_LAYERS: list[LayerFunction] = [
    grid_layer,
    surfaces_layer,
    halo_layer,
    convex_hull_layer,
    control_graph_layer,
    curves_layer,
    curvature_comb_layer,
    tangents_layer,
    control_points_layer,
    continuity_markers_layer,
    surface_seams_layer,
    surface_nets_layer,
    surface_normals_layer,
    axes_layer,
    legend_layer,
    colorbar_layer,
]


class LayerCache:
    """What :func:`build_layers` made for one document, kept for its next build.

    - A **piecewise** layer (the curves, their halos, convex hulls, tangent handles,
      curvature combs, continuity markers: :data:`PIECEWISE_LAYERS`) is one piece per
      curve; curve i's piece is reused while curve i's revision, the view and the settings
      (overlays, background, camera, style) are those of the last build.
    - A layer that reads **every curve** (the control points, thinned across curves; the
      control graphs, whose automatic choice projects every key at once; the 3D grid,
      spanning all curves; the legend, placed around all of them:
      :data:`ALL_CURVE_LAYERS`) is rebuilt when any curve's revision moved, in vectorized
      passes over all keys; the control points and graphs read per-curve pieces of the
      keys (:class:`CurveKeys`), kept here as the piecewise layers' are.
    - The axes depend on the view and settings only; the surfaces' layers keep their own
      memo (:class:`_SurfaceMemo`) and are called on every build.

    :attr:`made` counts, per layer name, the pieces (or whole layers) the last build made.

    Examples
    --------
    >>> from viewer.scene import Scene
    >>> scene, cache = Scene.demo(), LayerCache()
    >>> revisions = np.arange(len(scene.curves))
    >>> _ = build_layers(scene, (400, 300), cache=cache, revisions=revisions)
    >>> _ = build_layers(scene, (400, 300), cache=cache, revisions=revisions)
    >>> cache.made["curves"]
    0
    """

    def __init__(self) -> None:
        self._setting: Any = None
        self._pieces: dict[str, tuple[np.ndarray, list[Any]]] = {}
        self._whole: dict[str, tuple[np.ndarray | None, Layer | None]] = {}
        self.made: dict[str, int] = {}

    def start(self, setting: tuple) -> None:
        """A build under ``setting`` begins: anything kept under another one goes."""
        try:
            same = bool(setting == self._setting)
        except Exception:  # noqa: BLE001 -- not comparable: another setting
            same = False
        if not same:
            self._setting = setting
            self._pieces.clear()
            self._whole.clear()
        self.made = {}

    def pieces(self, name: str, revisions: np.ndarray,
               make: Callable[[list[int]], list[Any]]) -> list[Any]:
        """Every curve's piece of layer ``name``: kept ones where the curve's revision is
        the one they were made for, ``make(indices)`` for the others."""
        kept = self._pieces.get(name)
        if kept is not None and len(kept[0]) == len(revisions):
            stale = np.flatnonzero(kept[0] != revisions).tolist()
            pieces = list(kept[1])
        else:
            stale, pieces = list(range(len(revisions))), [None] * len(revisions)
        for index, piece in zip(stale, make(stale), strict=True):
            pieces[index] = piece
        self._pieces[name] = (revisions.copy(), pieces)
        # NB: summed: the control points and graphs both ask for the keys' pieces.
        self.made[name] = self.made.get(name, 0) + len(stale)
        return pieces

    def whole(self, name: str, revisions: np.ndarray | None,
              make: Callable[[], Layer | None]) -> Layer | None:
        """Layer ``name``, made again when any revision moved (None: the setting's)."""
        kept = self._whole.get(name)
        if kept is not None and (revisions is None or (
                kept[0] is not None and np.array_equal(kept[0], revisions))):
            self.made[name] = 0
            return kept[1]
        layer = make()
        self._whole[name] = (None if revisions is None else revisions.copy(), layer)
        self.made[name] = 1
        return layer


def _layer(function: LayerFunction, scene: Any, curves: Sequence[Any], view: View,
           style: OverlayStyle, cache: LayerCache | None, revisions: np.ndarray | None
           ) -> Layer | None:
    """``function``'s layer, through ``cache`` when there is one."""
    if cache is None:
        return function(scene, curves, view, style)
    name = function.__name__.removesuffix("_layer")
    if function in PIECEWISE_LAYERS:
        enabled, make, combine = PIECEWISE_LAYERS[function]
        if not enabled(scene, curves, view):
            return None
        pieces = cache.pieces(name, revisions, lambda indices: make(scene, curves, indices,
                                                                    view, style))
        return combine(scene, pieces, curves, view, style)
    if function in (control_points_layer, control_graph_layer):
        keys = CurveKeys(curves, view, style, cache, revisions)
        return cache.whole(name, revisions, lambda: function(scene, curves, view, style, keys))
    if function in ALL_CURVE_LAYERS:
        return cache.whole(name, revisions, lambda: function(scene, curves, view, style))
    if function is axes_layer:
        return cache.whole(name, None, lambda: function(scene, curves, view, style))
    return function(scene, curves, view, style)


def _setting(scene: Any, view: View, style: OverlayStyle) -> tuple:
    """What the layers read besides the curves (and the surfaces, never cached)."""
    return (view.mvp.tobytes(), tuple(view.viewport), view.three_d,
            tuple(vars(scene.overlays).items()), scene.background,
            tuple(vars(scene.camera).items()), type(style), tuple(vars(style).items()))


#: Layers of one piece per curve: (shown?, pieces of some curves, the layer of all pieces).
PIECEWISE_LAYERS: dict[LayerFunction, tuple[Callable[..., bool], Callable[..., list[Any]],
                                             Callable[..., Layer | None]]] = {
    curves_layer: (lambda scene, curves, view: True, _curve_pieces, _curves_combine),
    halo_layer: (lambda scene, curves, view: view.three_d and shown(scene.overlays.halo, True)
                 and not scene.overlays.tubes, _halo_pieces, _halo_combine),
    convex_hull_layer: (lambda scene, curves, view: bool(scene.overlays.convex_hull),
                        _hull_pieces, _hull_combine),
    tangents_layer: (lambda scene, curves, view: bool(scene.overlays.tangents),
                     _tangent_pieces, _tangents_combine),
    curvature_comb_layer: (lambda scene, curves, view: bool(scene.overlays.curvature_comb
                                                            and curves),
                           _comb_pieces, _comb_combine),
    continuity_markers_layer: (lambda scene, curves, view: bool(
        scene.overlays.continuity_markers and curves), _joint_pieces, _joints_combine),
}
#: Layers that read every curve at once: made again when any curve changed.
ALL_CURVE_LAYERS = (grid_layer, control_graph_layer, control_points_layer, legend_layer)


def build_layers(
    scene: Any,
    viewport: Sequence[int],
    *,
    curves: Sequence[Any] | None = None,
    style: OverlayStyle | None = None,
    checked: CheckedCurves | None = None,
    cache: LayerCache | None = None,
    revisions: np.ndarray | None = None,
) -> list[Layer]:
    """The layers of ``scene`` seen in a picture of ``viewport`` = (width, height) pixels.

    Parameters
    ----------
    scene : viewer.scene.Scene
    viewport : (width, height)
    curves : sequence of splines.Curve, optional
        ``spec.to_curve()`` of each curve, when the caller has them already.
    style : OverlayStyle, optional
    checked : CheckedCurves, optional
        Curves already found representable under this view (a window's), not checked
        again.
    cache : LayerCache, optional
        What the last build for these curves made, reused where nothing it read changed
        (with ``revisions``).
    revisions : (len(curves),) int array, optional
        Each curve's revision (:meth:`viewer.document.Document.revisions`): a curve whose
        revision is the one of the cache's last build is the same curve, unchanged.

    Returns
    -------
    list of Layer
        Bottom to top; layers with nothing to draw are left out.

    Raises
    ------
    PictureError
        A curve whose picture cannot be computed (:func:`check_representable`).

    Examples
    --------
    >>> from viewer.scene import Scene
    >>> layers = build_layers(Scene.demo(), (400, 300))
    >>> type(layers[1].primitives[0]).__name__
    'CurvePrimitive'
    """
    width, height = (int(v) for v in viewport)
    if curves is None:
        # NB: huge coordinates may overflow inside the spline math; that is reported
        # below with the scene path, never as a warning.
        with np.errstate(over="ignore", invalid="ignore"):
            curves = [spec.to_curve() for spec in scene.curves]
    view = View(view_projection(scene.camera, (width, height)), (width, height),
                scene.camera.mode == "3d")
    check_representable(curves, view, checked=checked)
    style = style or OverlayStyle()
    if cache is not None:
        revisions = np.asarray(revisions, dtype=np.int64)
        if revisions.shape != (len(curves),):
            raise ValueError(f"revisions: expected one per curve ({len(curves)}), got "
                             f"shape {revisions.shape}")
        cache.start(_setting(scene, view, style))
    layers = []
    for function in SCENE_LAYERS:
        layer = _layer(function, scene, curves, view, style, cache, revisions)
        if layer is not None and layer.primitives:
            layers.append(layer)
    fade = _depth_fade(scene, curves, view, style)
    for layer in layers:
        # NB: the curves only: the halos stay opaque (a faded halo cuts no clean gap), and
        # the overlays keep one colour per stroke, as the SVG draws them.
        if fade is not None and layer.name == "curves":
            layer.depth_fade = fade
    return layers
