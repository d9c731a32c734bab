"""Screen-space lines, dashes and discs for CPU-side polylines, and stroke compositing.

The line stage (``shaders/line.geom`` + ``shaders/line.frag``) turns every line segment
into an anti-aliased capsule of a width given in pixels. Two programs share it: the
GPU-tessellated curves of :mod:`viewer.gl.pipeline`, and :class:`LineRenderer` here, which draws
polylines computed on the CPU (control graph, convex hull, tangent handles, control
points as zero-length segments, i.e. discs, and the CPU-sampled comparison curve).

Capsules of one polyline overlap at its joins. :class:`StrokeCompositor` draws a stroke in
two passes so that a translucent stroke is blended once per pixel: the first pass keeps
only the largest coverage per pixel in the destination alpha (``MAX`` blending), the
second composites the stroke colour with that coverage and resets alpha to 0. The
framebuffer's alpha channel is therefore scratch space and must be 0 when a stroke
starts: clear it with alpha 0 and read back RGB only. A stroke known to lie over nothing
but the cleared background is painted in one pass instead (``stroke(..., over=)``,
:func:`direct_blend_equation`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import moderngl
import numpy as np

from viewer.camera import fold_origin, gl_matrix, local_origin, project_to_pixels
from viewer.gl.glsl import build_program, set_uniforms

__all__ = [
    "LineRenderer",
    "StrokeCompositor",
    "aa_margin_px",
    "direct_blend_equation",
    "polyline_along",
    "line_program",
    "points_box",
]

RGBA = tuple[float, float, float, float]


def line_program(ctx: moderngl.Context) -> moderngl.Program:
    """Link ``line.vert -> line.geom -> line.frag``, the program for CPU polylines.

    Examples
    --------
    >>> program = line_program(ctx)            # doctest: +SKIP
    >>> sorted(name for name in program)       # doctest: +SKIP
    ['dash_gap', 'dash_length', 'in_along', 'in_position', 'line_color', ...]
    """
    return build_program(ctx, vertex="line.vert", geometry="line.geom", fragment="line.frag")


def aa_margin_px(ctx: moderngl.Context) -> float:
    """The line stage's quad margin (``aa_margin_px`` in line.geom) for the bound framebuffer.

    Beyond the stroke's half width and 0.5 px ramp, a quad needs only 1/32 px (for the
    rasterizer's snapping) where fragments are shaded at pixel centres, and 0.5 px where
    the framebuffer is multisampled (a pixel whose centre lies outside the quad may still
    cover samples, which then take the centre's coverage). An unknown framebuffer gets the
    wide one. Thinner quads are fewer fragments: 8–22 % off a 2D frame (measured A/B).

    Examples
    --------
    >>> aa_margin_px(ctx)                       # doctest: +SKIP
    0.03125
    """
    fbo = ctx.fbo
    return 1.0 / 32.0 if fbo is not None and fbo.samples == 0 else 0.5


def polyline_along(pixels: np.ndarray) -> np.ndarray:
    """Cumulative distance along a polyline, in the units of ``pixels``.

    Parameters
    ----------
    pixels : (n, 2) array
        The polyline's vertices projected to window pixels.

    Returns
    -------
    (n,) float64
        0 at the first vertex, then the running sum of segment lengths: what
        ``line.geom`` expects in ``v_along`` so that dashes run on across joins.

    Examples
    --------
    >>> polyline_along(np.array([[0.0, 0.0], [3.0, 4.0], [3.0, 10.0]]))
    array([ 0.,  5., 11.])
    """
    pts = np.asarray(pixels, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise ValueError(f"pixels: expected shape (n, 2), got {pts.shape}")
    steps = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    # NB: vertices behind a perspective eye project to non-finite pixels; they contribute
    # nothing rather than poisoning the rest of the pattern.
    steps = np.where(np.isfinite(steps), steps, 0.0)
    return np.concatenate([[0.0], np.cumsum(steps)])


def _write_masks(
    fbo: moderngl.Framebuffer,
    *,
    color: tuple[bool, bool, bool, bool] | None = None,
    depth: bool | None = None,
) -> None:
    """Set a bound framebuffer's colour and depth write masks, effective at once.

    NB: moderngl only records a framebuffer's masks and applies them when it is bound, so
    setting ``color_mask`` on the bound framebuffer changed nothing: the coverage pass
    wrote the stroke's RGB too, and bright strokes lost their anti-aliasing. Binding it
    again applies them (the viewport and binding stay the same).
    """
    if color is not None:
        fbo.color_mask = color
    if depth is not None:
        fbo.depth_mask = depth
    viewport = fbo.ctx.viewport
    fbo.use()
    fbo.ctx.viewport = viewport


def direct_blend_equation(color: Sequence[float], over: Sequence[float]) -> int | None:
    """The blend equation that paints a stroke of ``color`` over ``over`` in one pass, or None.

    The stroke's colour at a pixel is ``over + (color - over) · a`` (a = opacity ×
    coverage, what the resolve pass would paint), computed in line.frag when its
    ``composite_over`` uniform is set. Where capsules overlap, the largest coverage must
    win: that colour moves monotonically from ``over`` toward ``color`` in each channel as
    ``a`` grows, so ``MIN`` blending picks it where ``color`` is no lighter than ``over``
    in every channel, ``MAX`` where it is no darker; a colour lighter in one channel and
    darker in another has no single equation and gets the two passes. Only valid over
    pixels that hold ``over`` (a freshly cleared background).

    Examples
    --------
    >>> direct_blend_equation((0.1, 0.4, 0.7), (1.0, 1.0, 1.0)) == moderngl.MIN
    True
    >>> direct_blend_equation((1.0, 0.0, 0.0), (0.5, 0.5, 0.5)) is None
    True
    """
    difference = [float(c) - float(o) for c, o in zip(color[:3], over[:3], strict=True)]
    if all(d <= 0.0 for d in difference):
        return moderngl.MIN
    if all(d >= 0.0 for d in difference):
        return moderngl.MAX
    return None


class StrokeCompositor:
    """Blend each stroke once per pixel, however many of its capsules overlap there.

    Parameters
    ----------
    ctx : moderngl.Context
        The context whose currently bound framebuffer is drawn into. That framebuffer
        needs an alpha channel holding 0 (see the module docstring).

    Examples
    --------
    >>> compositor = StrokeCompositor(ctx)                          # doctest: +SKIP
    >>> blue = (0.1, 0.4, 0.7, 0.5)
    >>> compositor.stroke(blue, lambda min_coverage: lines.polyline(
    ...     points, mvp=mvp, viewport_size=(800, 600), color=blue, width=3.0,
    ...     min_coverage=min_coverage))                             # doctest: +SKIP
    """

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        self._program = build_program(
            ctx, vertex="stroke_resolve.vert", fragment="stroke_resolve.frag"
        )
        self._vao = ctx.vertex_array(self._program, [])

    def stroke(
        self,
        color: Sequence[float],
        draw: Callable[..., None],
        *,
        depth_test: bool = False,
        over: Sequence[float] | None = None,
        bounds: Callable[[], tuple[int, int, int, int] | None] | None = None,
        record_depth: bool = True,
    ) -> None:
        """Draw one stroke of ``color`` (RGB or RGBA, 0..1); ``draw(min_coverage)`` draws it.

        ``draw`` must draw through the line stage with the same colour (its fragment alpha,
        coverage × ``line_color.a``, sets the opacity; ``color``'s RGB is what the resolve
        pass paints), passing ``min_coverage`` on to the ``min_coverage`` uniform.

        Without ``depth_test`` (2D) it is called once. With it (3D) it is called twice:
        a coverage pass tested against the depth of earlier strokes but writing none — a
        stroke must not hide its own overlapping capsules — and, after the resolve, a
        depth-only pass with ``min_coverage = 0.5`` that records where this stroke is —
        unless ``record_depth`` is False (nothing drawn after it reads the depth buffer):
        then it is called once, and the picture is the same.

        ``over`` (RGB) says that every pixel the stroke can touch holds that colour (the
        background, just cleared): then, in 2D, a stroke whose colour lies on one side of
        it in every channel is painted in one pass with no resolve —
        ``draw(0.0, composite_over=(r, g, b, 1.0))``, which ``draw`` must hand to the
        ``composite_over`` uniform (see :func:`direct_blend_equation`). Otherwise ``draw``
        is called as above.

        ``bounds()``, called only when the resolve pass is needed, may give the window
        pixels ``(x, y, width, height)`` (origin bottom-left) outside which the stroke
        covers nothing: the resolve is scissored to them (None: the whole viewport).
        Outside its stroke the resolve changes no pixel, so this only saves its time.
        """
        rgba = _rgba(color)
        ctx, fbo = self.ctx, self.ctx.fbo
        equation = None if depth_test or over is None else direct_blend_equation(rgba, over)
        if equation is not None:
            _write_masks(fbo, color=(True, True, True, False))   # alpha stays 0
            ctx.disable(moderngl.DEPTH_TEST)
            ctx.enable(moderngl.BLEND)
            ctx.blend_equation = equation
            try:
                draw(0.0, composite_over=(*(float(c) for c in over[:3]), 1.0))
            finally:
                _write_masks(fbo, color=(True, True, True, True))
                ctx.blend_equation = moderngl.FUNC_ADD
                ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA
            return
        _write_masks(fbo, color=(False, False, False, True))
        ctx.enable(moderngl.BLEND)
        ctx.blend_equation = moderngl.MAX
        ctx.blend_func = moderngl.ONE, moderngl.ONE
        if depth_test:
            ctx.enable(moderngl.DEPTH_TEST)
            ctx.depth_func = "<="
            _write_masks(fbo, depth=False)
        else:
            ctx.disable(moderngl.DEPTH_TEST)
        try:
            draw(0.0)
        finally:
            _write_masks(fbo, color=(True, True, True, True), depth=True)
            ctx.disable(moderngl.DEPTH_TEST)
            ctx.blend_equation = moderngl.FUNC_ADD
            ctx.blend_func = (
                moderngl.DST_ALPHA,
                moderngl.ONE_MINUS_DST_ALPHA,
                moderngl.ZERO,
                moderngl.ZERO,
            )
            self._program["stroke_color"].value = rgba[:3]
            box = bounds() if bounds is not None else None
            if box is not None:
                ctx.scissor = box
            try:
                self._vao.render(moderngl.TRIANGLES, vertices=3)
            finally:
                if box is not None:
                    ctx.scissor = None
            ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA
        if depth_test and record_depth:
            # Blending (ZERO, ONE) keeps the colour buffer as it is, on top of the mask.
            ctx.enable(moderngl.BLEND)
            ctx.blend_func = moderngl.ZERO, moderngl.ONE
            _write_masks(fbo, color=(False, False, False, False))
            ctx.enable(moderngl.DEPTH_TEST)
            ctx.depth_func = "<"
            try:
                draw(0.5)
            finally:
                _write_masks(fbo, color=(True, True, True, True))
                ctx.disable(moderngl.DEPTH_TEST)
                ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA

    def release(self) -> None:
        """Free the GL objects."""
        self._vao.release()
        self._program.release()


def _rgba(color: Sequence[float]) -> RGBA:
    values = tuple(float(c) for c in color)
    if len(values) == 3:
        values = (*values, 1.0)
    if len(values) != 4 or not all(0.0 <= c <= 1.0 for c in values):
        raise ValueError(f"color: expected 3 or 4 numbers in [0, 1], got {color!r}")
    return values  # type: ignore[return-value]


class LineRenderer:
    """Draw CPU-side polylines, segments and discs through the shared line stage.

    Positions are scene coordinates, (n, 2) or (n, 3); widths, dash lengths and disc
    diameters are in pixels. The methods only draw: blending is the caller's
    (:class:`StrokeCompositor`, or plain ``SRC_ALPHA, ONE_MINUS_SRC_ALPHA``).

    Parameters
    ----------
    ctx : moderngl.Context

    Examples
    --------
    >>> lines = LineRenderer(ctx)                                   # doctest: +SKIP
    >>> lines.polyline(np.array([[0, 0], [100, 50]]), mvp=mvp, viewport_size=(200, 100),
    ...                color=(0, 0, 0, 1), width=2.0, dash=(6.0, 4.0))   # doctest: +SKIP
    >>> lines.release()                                             # doctest: +SKIP
    """

    _VERTEX_BYTES = 16  # vec3 position + float along, float32

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        self.program = line_program(ctx)
        #: The quads' margin (:func:`aa_margin_px`); the renderer sets it for its target.
        self.aa_margin_px = 0.5
        self.disc_program = build_program(ctx, vertex="disc.vert", fragment="disc.frag")
        # Point sprites larger than the driver allows fall back to zero-length capsules.
        self._max_point_size = float(ctx.info["GL_POINT_SIZE_RANGE"][1])
        self._capacity = 0
        self._buffer: moderngl.Buffer | None = None
        self._vao: moderngl.VertexArray | None = None
        self._disc_vao: moderngl.VertexArray | None = None
        self._reserve(256)

    def _reserve(self, vertices: int) -> None:
        if vertices <= self._capacity:
            return
        capacity = max(vertices, 2 * self._capacity)
        for obj in (self._vao, self._disc_vao, self._buffer):
            if obj is not None:
                obj.release()
        self._buffer = self.ctx.buffer(reserve=capacity * self._VERTEX_BYTES, dynamic=True)
        self._vao = self.ctx.vertex_array(
            self.program, [(self._buffer, "3f 1f", "in_position", "in_along")]
        )
        self._disc_vao = self.ctx.vertex_array(
            self.disc_program, [(self._buffer, "3f 4x", "in_position")]
        )
        self._capacity = capacity

    def _draw(
        self,
        positions: np.ndarray,
        along: np.ndarray,
        mode: int,
        *,
        mvp: np.ndarray,
        viewport_size: Sequence[int],
        color: Sequence[float],
        width: float,
        dash: tuple[float, float] | None,
        min_coverage: float,
        composite_over: Sequence[float] | None,
    ) -> None:
        if not np.isfinite(width) or width <= 0:
            raise ValueError(f"width: expected a positive number of pixels, got {width!r}")
        dash_length, dash_gap = (0.0, 0.0) if dash is None else (float(d) for d in dash)
        if dash is not None and not (dash_length > 0 and dash_gap >= 0):
            raise ValueError(f"dash: expected (length > 0, gap >= 0) in pixels, got {dash!r}")
        count = len(positions)
        if count == 0:
            return
        relative, mvp = _relative_to_view(positions, mvp)
        vertices = np.zeros((count, 4), dtype=np.float32)
        vertices[:, : positions.shape[1]] = relative
        vertices[:, 3] = along
        self._reserve(count)
        self._buffer.write(vertices.tobytes())
        program = self.program
        program["mvp"].write(gl_matrix(mvp))
        program["viewport_size"].value = tuple(float(v) for v in viewport_size)
        program["line_width"].value = float(width)
        program["line_color"].value = _rgba(color)
        program["min_coverage"].value = float(min_coverage)
        program["aa_margin_px"].value = self.aa_margin_px
        # NB: set on every draw (uniforms persist): only StrokeCompositor's one-pass
        # strokes paint over a known colour.
        program["composite_over"].value = _over(composite_over)
        program["dash_length"].value = dash_length
        program["dash_gap"].value = dash_gap
        self._vao.render(mode, vertices=count)

    def set_uniform(self, name: str, value: Any) -> None:
        """Set a line-stage uniform (``depth_fade``, ``depth_offset``) where the linker
        kept it."""
        set_uniforms(self.program, {name: value})

    def polyline(
        self,
        points: np.ndarray,
        *,
        mvp: np.ndarray,
        viewport_size: Sequence[int],
        color: Sequence[float] = (0.0, 0.0, 0.0, 1.0),
        width: float = 1.0,
        closed: bool = False,
        dash: tuple[float, float] | None = None,
        min_coverage: float = 0.0,
        composite_over: Sequence[float] | None = None,
    ) -> None:
        """Draw one polyline through ``points`` (n, dim), closed back to the start if asked.

        ``dash = (length, gap)`` in pixels, continuous along the whole polyline.
        """
        pts = _positions(points, "points")
        if closed and len(pts) > 2:
            pts = np.concatenate([pts, pts[:1]])
        if len(pts) < 2:
            return
        along = (
            polyline_along(project_to_pixels(pts, mvp, viewport_size)[0])
            if dash is not None
            else np.zeros(len(pts))
        )
        self._draw(
            pts,
            along,
            moderngl.LINE_STRIP,
            mvp=mvp,
            viewport_size=viewport_size,
            color=color,
            width=width,
            dash=dash,
            min_coverage=min_coverage,
            composite_over=composite_over,
        )

    def polylines(
        self,
        paths: list[np.ndarray],
        closed: list[bool],
        *,
        mvp: np.ndarray,
        viewport_size: Sequence[int],
        color: Sequence[float] = (0.0, 0.0, 0.0, 1.0),
        width: float = 1.0,
        dash: tuple[float, float] | None = None,
        min_coverage: float = 0.0,
        composite_over: Sequence[float] | None = None,
    ) -> None:
        """Draw many polylines in one draw call: every segment of every path as a line pair.

        The same pixels as :meth:`polyline` on each path (the line stage sees the same
        segments, with dashes running on along each path), at the cost of one draw.
        """
        if len(paths) != len(closed):
            raise ValueError(f"closed: expected {len(paths)} flags, got {len(closed)}")
        kept = [(np.asarray(p, dtype=np.float64), bool(c))
                for p, c in zip(paths, closed, strict=True) if len(p) >= 2]
        if not kept:
            return
        if len({p.shape[1] if p.ndim == 2 else -1 for p, _ in kept}) != 1:
            for i, p in enumerate(paths):
                _positions(p, f"paths[{i}]")  # names the path of the wrong shape
            raise ValueError("paths: all paths need the same dimension (2 or 3)")
        # NB: validated all together (a scene's control graphs are thousands of paths).
        points = _positions(np.concatenate([p for p, _ in kept]), "paths")
        lengths = np.array([len(p) for p, _ in kept])
        ends = np.cumsum(lengths)
        starts = ends - lengths
        # Segment i -> i + 1 inside each path; closed paths (of 3+ points) add last -> first.
        inner = np.ones(len(points), dtype=bool)
        inner[ends - 1] = False
        first = np.flatnonzero(inner)
        second = first + 1
        closing = np.array([c and n > 2 for (_, c), n in zip(kept, lengths, strict=True)])
        if closing.any():
            first = np.concatenate([first, ends[closing] - 1])
            second = np.concatenate([second, starts[closing]])
        pairs = np.stack([points[first], points[second]], axis=1).reshape(-1, points.shape[1])
        along = np.zeros(len(pairs))
        if dash is not None:
            # Distance along each path (pixels) at both ends of each of its segments.
            pixels = project_to_pixels(points, mvp, viewport_size)[0]
            steps = np.linalg.norm(pixels[second] - pixels[first], axis=1)
            steps = np.where(np.isfinite(steps), steps, 0.0)
            owner = np.searchsorted(ends, first, side="right")
            order = np.argsort(owner, kind="stable")
            run = np.cumsum(steps[order])
            path_start = np.concatenate([[0.0], run])[np.searchsorted(owner[order],
                                                                      owner[order])]
            along_end = np.empty(len(steps))
            along_end[order] = run - path_start
            along[0::2] = along_end - steps
            along[1::2] = along_end
        self._draw(pairs, along, moderngl.LINES, mvp=mvp, viewport_size=viewport_size,
                   color=color, width=width, dash=dash, min_coverage=min_coverage,
                   composite_over=composite_over)

    def segments(
        self,
        starts: np.ndarray,
        ends: np.ndarray,
        *,
        mvp: np.ndarray,
        viewport_size: Sequence[int],
        color: Sequence[float] = (0.0, 0.0, 0.0, 1.0),
        width: float = 1.0,
        dash: tuple[float, float] | None = None,
        min_coverage: float = 0.0,
        composite_over: Sequence[float] | None = None,
    ) -> None:
        """Draw independent segments ``starts[i] -> ends[i]`` (each (n, dim)); dashes restart
        at every segment's start."""
        a, b = _positions(starts, "starts"), _positions(ends, "ends")
        if a.shape != b.shape:
            raise ValueError(f"ends: shape {b.shape} differs from starts' {a.shape}")
        pts = np.stack([a, b], axis=1).reshape(-1, a.shape[1])
        along = np.zeros(len(pts))
        if dash is not None:
            pixels = project_to_pixels(pts, mvp, viewport_size)[0].reshape(-1, 2, 2)
            along[1::2] = np.linalg.norm(pixels[:, 1] - pixels[:, 0], axis=1)
        self._draw(
            pts,
            along,
            moderngl.LINES,
            mvp=mvp,
            viewport_size=viewport_size,
            color=color,
            width=width,
            dash=dash,
            min_coverage=min_coverage,
            composite_over=composite_over,
        )

    def discs(
        self,
        centers: np.ndarray,
        *,
        mvp: np.ndarray,
        viewport_size: Sequence[int],
        color: Sequence[float] = (0.0, 0.0, 0.0, 1.0),
        diameter: float = 8.0,
        min_coverage: float = 0.0,
        fill_color: Sequence[float] | None = None,
        fill_diameter: float = 0.0,
        composite_over: Sequence[float] | None = None,
    ) -> None:
        """Draw an anti-aliased disc of ``diameter`` pixels at each of ``centers`` (n, dim).

        A disc is a point sprite with the line stage's coverage ramp (disc.frag): one
        vertex and no geometry stage per disc, which matters with 10⁴ keys on llvmpipe.
        Discs wider than the driver's largest point are zero-length capsules instead.

        With ``fill_color`` each disc is a ``color`` rim around a ``fill_diameter`` centre
        of ``fill_color``, in the same pass. Such discs are opaque and two-coloured: draw
        them with plain alpha blending in painter's order, not through
        :class:`StrokeCompositor` (which paints one colour per stroke).
        """
        if not np.isfinite(diameter) or diameter <= 0:
            raise ValueError(f"diameter: expected a positive number of pixels, got {diameter!r}")
        pts = _positions(centers, "centers")
        if diameter + 2.0 > self._max_point_size:
            as_capsules = np.ones(len(pts), dtype=bool)
        else:
            # NB: GL drops a whole point sprite whose centre leaves the viewport, so discs
            # there (clipped by the edge, half visible) are drawn as capsules.
            pixels, clip_w = project_to_pixels(pts, mvp, viewport_size)
            inside = (clip_w > 0) & (pixels >= 0).all(axis=1) & (pixels < viewport_size).all(axis=1)
            as_capsules = ~inside
        if as_capsules.any():
            # Zero-length segments: the line stage's capsules are discs then.
            edge = pts[as_capsules]
            layers = [(color, diameter)]
            if fill_color is not None and fill_diameter > 0:
                layers.append((fill_color, fill_diameter))
            for layer_color, layer_diameter in layers:
                self.segments(
                    edge,
                    edge,
                    mvp=mvp,
                    viewport_size=viewport_size,
                    color=layer_color,
                    width=layer_diameter,
                    min_coverage=min_coverage,
                    composite_over=composite_over,
                )
            pts = pts[~as_capsules]
        if len(pts) == 0:
            return
        relative, disc_mvp = _relative_to_view(pts, mvp)
        vertices = np.zeros((len(pts), 4), dtype=np.float32)
        vertices[:, : pts.shape[1]] = relative
        self._reserve(len(pts))
        self._buffer.write(vertices.tobytes())
        program = self.disc_program
        program["mvp"].write(gl_matrix(disc_mvp))
        program["disc_diameter"].value = float(diameter)
        program["line_color"].value = _rgba(color)
        program["min_coverage"].value = float(min_coverage)
        program["composite_over"].value = _over(composite_over)
        filled = fill_color is not None and fill_diameter > 0
        program["fill_diameter"].value = float(fill_diameter) if filled else 0.0
        program["fill_color"].value = _rgba(fill_color)[:3] if filled else (0.0, 0.0, 0.0)
        self.ctx.enable(moderngl.PROGRAM_POINT_SIZE)
        self._disc_vao.render(moderngl.POINTS, vertices=len(pts))

    def release(self) -> None:
        """Free the GL objects."""
        for obj in (self._vao, self._disc_vao, self._buffer, self.program, self.disc_program):
            if obj is not None:
                obj.release()
        self._vao = self._disc_vao = self._buffer = None
        self._capacity = 0


def _over(composite_over: Sequence[float] | None) -> tuple[float, float, float, float]:
    """The ``composite_over`` uniform: (r, g, b, 1) paints over that colour, zeros do not."""
    if composite_over is None:
        return (0.0, 0.0, 0.0, 0.0)
    return tuple(float(c) for c in composite_over)  # type: ignore[return-value]


def _positions(points: np.ndarray, name: str) -> np.ndarray:
    pts = np.asarray(points, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] not in (2, 3):
        raise ValueError(f"{name}: expected shape (n, 2) or (n, 3), got {pts.shape}")
    # NB: the whole array first: a reduction along rows of (n, 3) is some 25 times slower.
    if np.isfinite(pts).all():
        return pts
    bad = np.flatnonzero(~np.isfinite(pts).all(axis=1))
    if len(bad):
        raise ValueError(f"{name}[{bad[0]}]: not finite: {pts[bad[0]].tolist()!r}")
    return pts


def _relative_to_view(points: np.ndarray, mvp: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Points relative to a float64 origin near the view, and the matrix with it folded in.

    NB: float32 keeps about 7 digits: a vertex at 1e9 would move in steps of 64 units. The
    subtraction happens here in float64; only the small differences become float32.
    """
    # The origin depends on the points' box only: its two corners stand for them.
    origin = local_origin(np.stack(points_box(points)), mvp)
    return points - origin[: points.shape[1]], fold_origin(mvp, origin)


def points_box(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The lowest and highest coordinate of ``points`` (n, dim), n > 0, per axis.

    The same as ``points.min(axis=0), points.max(axis=0)``, reduced along contiguous
    rows of the transposed copy: numpy reduces an (n, 3) array down its columns some 20
    times slower, a cost on every frame for the thousands of points of a shown net.

    Examples
    --------
    >>> points_box(np.array([[0.0, 5.0], [2.0, -1.0]]))
    (array([ 0., -1.]), array([2., 5.]))
    """
    columns = np.ascontiguousarray(np.asarray(points, dtype=np.float64).T)
    return columns.min(axis=1), columns.max(axis=1)
