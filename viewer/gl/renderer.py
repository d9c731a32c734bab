"""Draw a scene: the shared :class:`Renderer` and the offscreen :func:`render`.

:class:`Renderer` owns every GL object needed to draw a :class:`viewer.scene.Scene` into
the currently bound framebuffer — the interactive window reuses it as is. What to draw
comes from the layer model (:func:`viewer.layers.build_layers`), the same list the SVG
exporter and the window's overlays draw; this module only knows how to draw each
primitive with GL. Each stroke goes through :class:`viewer.gl.lines.StrokeCompositor`,
so the framebuffer needs an alpha channel (scratch, left at 0) and a depth buffer for 3D
scenes.

Curves live in one :class:`viewer.gl.batch.CurveBatch` kept across frames (tessellated on
the GPU, one draw per stroke run) or, with ``curve_path="cpu"``, are drawn as
``curve.sample(per_segment)`` polylines through the same line stage — the comparison the
pixel tests and benchmarks make.

Example
-------
>>> from viewer.scene import Scene
>>> image = render(Scene.demo(), size=(600, 400))
>>> image.size
(600, 400)
"""

from __future__ import annotations

import threading
import weakref
from collections.abc import Iterable, Sequence
from typing import Any

import moderngl
import numpy as np
from PIL import Image

from viewer.camera import orthographic, project_to_pixels, view_projection
from viewer.document import Document
from viewer.gl.batch import CurveBatch, StrokeRun
from viewer.gl.context import check_gl_error, create_offscreen_context, current_egl_binding
from viewer.gl.lines import (
    LineRenderer,
    StrokeCompositor,
    aa_margin_px,
    direct_blend_equation,
    points_box,
)
from viewer.gl.pipeline import CurvePipeline
from viewer.gl.stroke_layers import StrokeLayers, stroke_layers_available
from viewer.gl.surfaces import SurfaceRenderer
from viewer.gl.text import TextRenderer
from viewer.gl.tubes import TubeRenderer
from viewer.layers import (
    CheckedCurves,
    CurvePrimitive,
    Discs,
    Layer,
    OverlayStyle,
    Polylines,
    Rect,
    Segments,
    SurfacePrimitive,
    Text,
    build_layers,
)
from viewer.scene import parse_color

__all__ = ["Renderer", "render", "OverlayStyle"]


class _CurveDrawing:
    """The curve batch's part of :class:`Renderer`: its curves as tubes (3D), in one pass,
    through the stroke layers (a colour per curve) or one stroke run at a time, and the
    pixel boxes those strokes resolve within. Reads the renderer's GL objects
    (``batch``, ``pipeline``, ``tubes``, ``compositor``, ``stroke_layers``)."""

    def _draw_curves(self, primitives: Sequence[CurvePrimitive], mvp: np.ndarray,
                     viewport: tuple[int, int], depth: bool,
                     changed: Iterable[int] | None) -> None:
        stroke = self._stroke
        if primitives[0].halo_of is not None and depth:
            stroke = self._depth_only
        if self.curve_path == "cpu":
            self._draw_sampled_curves(primitives, mvp, viewport, depth, stroke)
            return
        batch = self.batch
        self._sync_batch(primitives, changed)
        # NB: made with the others: steady GL objects.
        batch.vertex_array(self.tubes.program)
        self.pipeline.prepare(batch, self.stroke_layers.layers if self.stroke_layers else 0)
        tubes = [i for i, p in enumerate(primitives) if p.tube > 0]
        if tubes:
            self._over = None
            self.tubes.draw(batch, [batch.slot(i) for i in tubes], mvp, viewport,
                            tube_scale=primitives[tubes[0]].tube / primitives[tubes[0]].style.width,
                            background=self._background, depth_fade=self._fade)
        uniforms = {"depth_fade": self._fade, "depth_offset": self._offset, "halo": (0.0, 0.0)}
        tolerance = 0.25
        if primitives[0].halo_of is not None:
            uniforms["halo"] = (self.style.halo_gap, self.style.halo_fraction)
            tolerance = 1.0  # NB: a wide, unseen stroke: half the pieces do
            runs = [StrokeRun(primitives[0].style.color, None, 0, len(primitives), 0,
                              batch.patches)]
        elif not tubes:
            runs = batch.runs
        else:
            runs = [StrokeRun(p.style.color, p.style.dash, i, 1, *batch.slot(i))
                    for i, p in enumerate(primitives) if not p.tube > 0]
        halo = primitives[0].halo_of is not None
        if len(runs) > 1 and not (halo or depth or tubes) and self.stroke_layers is not None \
                and self.stroke_layers.suits(viewport):
            self._draw_colours(runs, primitives, mvp, viewport, lambda extra, layers=0: (
                self.pipeline.draw_run(batch, StrokeRun(runs[0].color, None, 0, len(primitives),
                                                        0, batch.patches),
                                       mvp=mvp, viewport=viewport, tolerance_px=tolerance,
                                       uniforms={**uniforms, **extra}, stroke_layers=layers)))
            return
        self._draw_runs(runs, primitives, mvp, viewport, depth, stroke, tolerance, uniforms)

    def _draw_sampled_curves(self, primitives: Sequence[CurvePrimitive], mvp: np.ndarray,
                             viewport: tuple[int, int], depth: bool, stroke: Any) -> None:
        """The CPU path: each curve sampled (``per_segment`` a segment) and drawn as a
        polyline stroke. NB: tubes are the GPU path's; here they are their strokes."""
        for p in primitives:
            samples = p.curve.sample(self.per_segment)
            stroke(p.style.color, lambda m, composite_over=None, s=samples, st=p.style:
                   self.lines.polyline(s, mvp=mvp, viewport_size=viewport, color=st.color,
                                       width=st.width, dash=st.dash, min_coverage=m,
                                       composite_over=composite_over), depth_test=depth)

    def _sync_batch(self, primitives: Sequence[CurvePrimitive],
                    changed: Iterable[int] | None) -> None:
        """Bring the batch to ``primitives``' curves and styles, writing only ``changed``.

        Halos share the curves' records (their own style is made on the GPU from them).
        NB: the halos' layer and the curves' hold the same curves and styles: the batch is
        synced once a frame for both.
        """
        held = self._held
        if isinstance(changed, dict) and not changed and held is not None \
                and held[0] is primitives[0] and held[1] == len(primitives):
            return    # a document's frame, nothing changed, the same layer: all in the batch
        styles = [p.halo_of or p.style for p in primitives]
        synced = (tuple(id(p.curve) for p in primitives), tuple(styles))
        if synced != self._synced:
            self.batch.sync([p.curve for p in primitives], styles,
                            changed=_positions(primitives, changed))
            self._synced = synced
        # NB: the primitive itself is held, so that identity stays its own.
        self._held = (primitives[0], len(primitives)) if isinstance(changed, dict) else None

    def _draw_runs(self, runs: Sequence[StrokeRun], primitives: Sequence[CurvePrimitive],
                   mvp: np.ndarray, viewport: tuple[int, int], depth: bool, stroke: Any,
                   tolerance: float, uniforms: dict[str, Any]) -> None:
        """The batch's stroke runs one at a time, each through ``stroke`` (the compositor, or
        the halos' depth-only pass), resolved within its curves' pixel boxes."""
        batch = self.batch
        halo = primitives[0].halo_of is not None
        pixel_boxes: list[np.ndarray] = []    # made on the first resolve that needs them
        for run in runs:
            def draw(m: float, composite_over: Any = None, run: StrokeRun = run) -> None:
                passed = {"min_coverage": m, **uniforms}
                if composite_over is not None:
                    passed["composite_over"] = composite_over
                self.pipeline.draw_run(batch, run, mvp=mvp, viewport=viewport,
                                       tolerance_px=tolerance, uniforms=passed)

            def bounds(run: StrokeRun = run) -> tuple[int, int, int, int] | None:
                # NB: halos are wider than their records say; they resolve the whole view.
                if halo:
                    return None
                if not pixel_boxes:
                    pixel_boxes.append(self._curve_pixel_boxes(primitives, mvp, viewport))
                part = pixel_boxes[0][run.first_curve:run.first_curve + run.curves]
                if np.isnan(part).any():
                    return None
                reach = max(0.5 * p.style.width
                            for p in primitives[run.first_curve:run.first_curve + run.curves])
                return _clip_box(part[:, :2].min(axis=0), part[:, 2:].max(axis=0), reach,
                                 viewport)
            stroke(run.color, draw, depth_test=depth, bounds=bounds)
        self._over = None

    def _draw_colours(self, runs: Sequence[StrokeRun], primitives: Sequence[CurvePrimitive],
                      mvp: np.ndarray, viewport: tuple[int, int], draw_all: Any) -> None:
        """Runs of a colour per curve (2D), all in one draw, ``draw_all(uniforms, layers)``,
        each curve's colour its record's: in one pass over the background where their
        pixels are apart (:func:`_disjoint_runs`), else through the stroke layers."""
        if self._over is not None and _disjoint_runs(
                runs, primitives, self._over, 1.5 + float(self.pipeline.aa_margin_px),
                lambda: self._curve_pixel_boxes(primitives, mvp, viewport)):
            self._stroke(runs[0].color, lambda m, composite_over=(0.0,) * 4: draw_all(
                {"min_coverage": m, "composite_over": composite_over}), depth_test=False)
        else:
            self.stroke_layers.paint(runs, len(primitives), viewport, lambda extra: (
                draw_all(extra, self.stroke_layers.layers)))
        self._over = None

    def _curve_pixel_boxes(self, primitives: Sequence[CurvePrimitive], mvp: np.ndarray,
                           viewport: tuple[int, int]) -> np.ndarray:
        """``(n, 4)``: per curve, the window pixels ``(x0, y0, x1, y1)`` of the box of its
        Bezier points, which holds the curve and its tessellation; NaN where a corner is
        behind the eye. The boxes in the scene are cached per curve object."""
        held = self._bezier_boxes
        if len(held) > 2 * len(primitives) + 64:
            # Mostly curves no longer drawn (each edit, each scene rendered makes new
            # curve objects, held here with all they cached): keep this frame's.
            held = self._bezier_boxes = {id(p.curve): held[id(p.curve)] for p in primitives
                                         if held.get(id(p.curve), (None,))[0] is p.curve}
        boxes = []
        for p in primitives:
            box = held.get(id(p.curve))
            if box is None or box[0] is not p.curve:
                points = np.asarray(p.curve.to_bezier(), dtype=np.float64)
                points = points.reshape(-1, points.shape[-1])
                box = held[id(p.curve)] = (p.curve, points.min(axis=0), points.max(axis=0))
            boxes.append(np.stack(box[1:]))
        corners = _box_corners(np.concatenate(_same_dims(boxes)))
        pixels, clip_w = project_to_pixels(corners, mvp, viewport)
        pixels = pixels.reshape(len(primitives), -1, 2)
        behind = ~((clip_w > 0) & np.isfinite(pixels).all(axis=-1).ravel()).reshape(
            len(primitives), -1).all(axis=1)
        result = np.c_[pixels.min(axis=1), pixels.max(axis=1)]
        result[behind] = np.nan
        return result

    def _depth_only(self, color: Any, draw: Any, *, depth_test: bool = True,
                    bounds: Any = None) -> None:
        """The halos' one pass: depth where they cover half a pixel or more, no colour.

        NB: drawn before the curves, a halo needs only its depth to cut the farther strokes
        drawn after it: one pass instead of a stroke's three (coverage, resolve, depth).
        """
        ctx = self.ctx
        ctx.enable(moderngl.BLEND)
        ctx.blend_func = moderngl.ZERO, moderngl.ONE   # the colour buffer stays as it is
        ctx.enable(moderngl.DEPTH_TEST)
        ctx.depth_func = "<"
        try:
            draw(0.5)
        finally:
            ctx.disable(moderngl.DEPTH_TEST)
            ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA


class _ImageTarget:
    """The offscreen image part of :class:`Renderer`: a framebuffer of its own (kept for
    the next image of a document), the draw, the read-back as a PIL image."""

    def render_image(
        self, scene: Any, size: Sequence[int] | None = None, *, samples: int | None = None,
        document: Document | None = None,
    ) -> Image.Image:
        """Draw ``scene`` into a framebuffer of its own and read it back as an RGB image.

        Parameters and defaults as :func:`render`; with ``document`` (the scene's, see
        :meth:`draw`) the framebuffer is kept for the next image of the same size,
        otherwise it is released after.

        Examples
        --------
        >>> Renderer(ctx, curve_path="cpu").render_image(scene, (320, 240))  # doctest: +SKIP
        """
        width, height = (int(v) for v in (scene.size if size is None else size))
        if width <= 0 or height <= 0:
            raise ValueError(f"size: expected two positive pixel counts, got {size!r}")
        if samples is None:
            samples = 4 if scene.camera.mode == "3d" else 0
        ctx = self.ctx
        if samples > ctx.max_samples:
            raise ValueError(
                f"samples: the driver allows at most {ctx.max_samples}, got {samples}")
        # NB: what GL has bound, not ctx.fbo: that may be a framebuffer released since.
        previous = ctx.detect_framebuffer()
        owned: list[Any] = []
        kept = self._target if document is not None else None
        if kept is not None and kept[0] != (width, height, samples):
            self._release_target()
            kept = None
        try:
            if kept is None:
                target, resolved = self._make_target(owned, (width, height), samples)
                if document is not None:
                    self._target, owned = ((width, height, samples), target, resolved,
                                           owned), []
            else:
                _, target, resolved, _ = kept
            target.use()
            self.draw(scene, (width, height), document=document,
                      curves=None if document is None else document.curves())
            if resolved is not None:
                ctx.copy_framebuffer(resolved, target)
                target = resolved
            # NB: RGBA is the framebuffer's own layout: read as it is, about half the time
            # of GL packing RGB; PIL keeps RGB pixels in 4 bytes anyway.
            data = target.read(components=4)
            check_gl_error(ctx, "after reading the image back")
        finally:
            # NB: rebind first: a deleted framebuffer left bound makes moderngl's next
            # framebuffer creation (which restores the binding) fail with INVALID_OPERATION.
            previous.use()
            for obj in reversed(owned):
                obj.release()
        # NB: GL's rows run bottom-up: the raw decoder reads them so (orientation -1), one
        # pass instead of a decode and a flip.
        return Image.frombytes("RGB", (width, height), data, "raw", "RGBX", 0, -1)

    def _make_target(self, owned: list[Any], size: tuple[int, int], samples: int
                     ) -> tuple[Any, Any]:
        """A framebuffer of ``size`` (colour and depth, ``samples``) and, when multisampled,
        one to resolve it into; every GL object made is appended to ``owned``."""
        ctx = self.ctx
        color = ctx.renderbuffer(size, components=4, samples=samples)
        owned.append(color)
        depth = ctx.depth_renderbuffer(size, samples=samples)
        owned.append(depth)
        target = ctx.framebuffer(color_attachments=[color], depth_attachment=depth)
        owned.append(target)
        resolved = None
        if samples:
            resolved_color = ctx.renderbuffer(size, components=4)
            owned.append(resolved_color)
            resolved = ctx.framebuffer(color_attachments=[resolved_color])
            owned.append(resolved)
        return target, resolved

    def _release_target(self) -> None:
        if self._target is not None:
            for obj in reversed(self._target[3]):
                obj.release()
            self._target = None


class Renderer(_CurveDrawing, _ImageTarget):
    """Draws scenes with GL objects it owns; reusable frame after frame.

    Parameters
    ----------
    ctx : moderngl.Context
        From :mod:`viewer.gl.context`.
    curve_path : {"gpu", "cpu"}
        ``"gpu"``: curves through :class:`viewer.gl.pipeline.CurvePipeline` (tessellation
        shaders), all in one batch. ``"cpu"``: ``curve.sample(per_segment)`` drawn as a
        polyline.
    per_segment : int
        Samples per segment on the CPU path.
    style : OverlayStyle, optional

    Attributes
    ----------
    batch : viewer.gl.batch.CurveBatch or None
        The curves last drawn (GPU path), kept so that the next frame writes only what
        changed.

    Examples
    --------
    >>> renderer = Renderer(ctx)                      # doctest: +SKIP
    >>> fbo.use(); renderer.draw(scene, fbo.size)     # doctest: +SKIP
    >>> renderer.release()                            # doctest: +SKIP
    """

    def __init__(
        self,
        ctx: moderngl.Context,
        *,
        curve_path: str = "gpu",
        per_segment: int = 32,
        style: OverlayStyle | None = None,
    ) -> None:
        if curve_path not in ("gpu", "cpu"):
            raise ValueError(f'curve_path: expected "gpu" or "cpu", got {curve_path!r}')
        if int(per_segment) < 1:
            raise ValueError(f"per_segment: expected a positive integer, got {per_segment!r}")
        self.ctx = ctx
        self.curve_path = curve_path
        self.per_segment = int(per_segment)
        self.style = style or OverlayStyle()
        self.lines = LineRenderer(ctx)
        self.compositor = StrokeCompositor(ctx)
        self.pipeline: Any = None
        self.batch: CurveBatch | None = None
        self._layers_key: tuple | None = None
        # The curve objects found drawable under the last view: a window's frame checks
        # only the curves its edits made.
        self._checked = CheckedCurves()
        # id(curve) -> (curve, low, high): the box of its Bezier points, for scissoring
        # its stroke's resolve pass.
        self._bezier_boxes: dict[int, tuple[Any, np.ndarray, np.ndarray]] = {}
        self._layers: list[Layer] = []
        # NB: made now, not on first use, so that a window's GL objects stay the same in
        # number whatever its scene shows; halos and tubes draw from self.batch.
        self.texts = TextRenderer(ctx)
        self.tubes: TubeRenderer | None = None
        # NB: its programs are compiled on the first surface drawn.
        self.surfaces = SurfaceRenderer(ctx)
        self._fade = (0.0, 0.0, 0.0)
        self._offset = (0.0, 0.0)
        self._synced: tuple | None = None
        # (document, layout, revisions) the batch holds, once a frame of it was drawn.
        self._seen: tuple | None = None
        # (first curve primitive, count) of the layer the batch was last synced for.
        self._held: tuple | None = None
        # The offscreen target of render_image, kept while its size stays.
        self._target: tuple | None = None
        self._background = (1.0, 1.0, 1.0)
        # The colour every pixel still holds (just cleared) until something is drawn;
        # None once anything is.
        self._over: tuple[float, ...] | None = None
        if curve_path == "gpu":
            self.pipeline = CurvePipeline(ctx)
            self.batch = CurveBatch(ctx)
            self.tubes = TubeRenderer(ctx)
        # Runs of a colour per curve, all in one draw (2D strokes of the GPU path).
        self.stroke_layers = StrokeLayers(ctx) if curve_path == "gpu" and \
            stroke_layers_available(ctx) else None

    def draw(
        self,
        scene: Any,
        viewport_size: Sequence[int],
        *,
        curves: Sequence[Any] | None = None,
        changed: Iterable[int] | None = None,
        overlays: Sequence[Layer] = (),
        document: Document | None = None,
    ) -> None:
        """Draw ``scene`` into the bound framebuffer, over the whole ``viewport_size``.

        Parameters
        ----------
        scene : viewer.scene.Scene
        viewport_size : (width, height)
            Pixels of the bound framebuffer.
        curves : sequence of splines.Curve, optional
            ``spec.to_curve()`` of each curve, when the caller has them already.
        changed : iterable of int, optional
            Indices of the curves edited since the last frame (a window's editor knows
            them); only their key records are compared and rewritten, and with none edited
            (and the same ``curves`` objects, view and overlays) the last frame's layers
            are drawn again. None compares everything.
        overlays : sequence of Layer
            More layers drawn on top (the editor's, usually in pixel space).
        document : viewer.document.Document, optional
            The scene's document (instead of ``curves`` and ``changed``): its curves, and
            the revisions that say what changed since this renderer last drew it — the
            keys moved are repacked, nothing is compared, and with nothing changed the
            last frame's layers and records are drawn again.
        """
        width, height = (int(v) for v in viewport_size)
        ctx = self.ctx
        ctx.viewport = (0, 0, width, height)
        background = parse_color(scene.background)
        self._background = background[:3]
        ctx.clear(*background[:3], 0.0, depth=1.0)
        mvp = view_projection(scene.camera, (width, height))
        seen = None
        if document is not None:
            curves = document.curves()
            changed, seen = self._document_changes(document)
            self._seen = None     # until this frame's batch holds them
        layers = self._scene_layers(scene, (width, height), mvp, curves, changed, document)
        # The first stroke is drawn over nothing but the background (StrokeCompositor's
        # one-pass strokes): a whole-view resolve pass less.
        self._over = self._background
        try:
            # NB: nothing after the layers reads the depth buffer.
            self.draw_layers([*layers, *overlays], mvp, (width, height), changed=changed,
                             keep_depth=False)
        finally:
            self._over = None
        self._seen = seen
        if self.batch is not None and self.batch.pieces is not None:
            self.batch.pieces.end_frame()
        self.surfaces.end_frame()
        check_gl_error(ctx, "after drawing the scene")

    def _document_changes(self, document: Document) -> tuple[Any, tuple]:
        """What changed in ``document`` since this renderer's batch last held it: a dict
        curve index → keys moved (or None: the whole curve), or None when the batch holds
        another document or another layout (then every curve is compared); and what to
        remember once this frame is drawn."""
        revisions = document.revisions()
        seen = (document, document.layout, revisions)
        last = self._seen
        if last is None or last[0] is not document or last[1] != document.layout \
                or len(last[2]) != len(revisions):
            return None, seen
        return document.changes_since(last[2]), seen

    def _scene_layers(self, scene: Any, viewport: tuple[int, int], mvp: np.ndarray,
                      curves: Sequence[Any] | None, changed: Iterable[int] | None,
                      document: Document | None = None) -> list[Layer]:
        """The scene's layers; those of the last frame when the caller says nothing changed.

        NB: a window redraws the same scene many times a second; with ``changed`` empty and
        the same curve objects, view and overlays, the layers (and their checks) are the
        ones already built.
        """
        if curves is None:
            return build_layers(scene, viewport, style=self.style)
        if document is not None:
            # Everything the layers read besides the curves; the document's revision
            # stands for every curve's spec.
            key: tuple = (document, document.revision, viewport, mvp.tobytes(),
                          tuple(vars(scene.overlays).items()), scene.background,
                          tuple(vars(scene.camera).items()), tuple(scene.size))
            if key == self._layers_key:
                return self._layers
            layers = build_layers(scene, viewport, curves=curves, style=self.style,
                                  checked=self._checked, cache=document.layer_cache,
                                  revisions=document.revisions())
            self._layers_key, self._layers = key, layers
            return layers
        if changed is not None:
            changed = set(changed)
        key = (id(scene), tuple(map(id, curves)), viewport, mvp.tobytes(),
               tuple(vars(scene.overlays).items()), scene.background,
               tuple((spec.color, spec.width, spec.name) for spec in scene.curves))
        if changed == set() and key == self._layers_key:
            return self._layers
        layers = build_layers(scene, viewport, curves=curves, style=self.style,
                              checked=self._checked)
        self._layers_key, self._layers = key, layers
        return layers

    def draw_layers(
        self,
        layers: Sequence[Layer],
        mvp: np.ndarray,
        viewport: tuple[int, int],
        *,
        changed: Iterable[int] | None = None,
        keep_depth: bool = True,
    ) -> None:
        """Draw layers bottom to top; "pixels" layers through a window-pixel view.

        ``keep_depth=False`` says that nothing drawn after these layers reads the depth
        buffer (:meth:`draw` passes it): a 3D stroke that nothing drawn after it tests
        against then records no depth (:meth:`StrokeCompositor.stroke`, ``record_depth``);
        the picture is the same.
        """
        pixels = orthographic(0, viewport[0], 0, viewport[1])
        read_after = _depth_read_after(layers, keep_depth)
        self._synced: tuple | None = None
        margin = aa_margin_px(self.ctx)
        self.lines.aa_margin_px = margin
        if self.pipeline is not None:
            self.pipeline.aa_margin_px = margin
        for layer, later_reads in zip(layers, read_after, strict=True):
            matrix = pixels if layer.space == "pixels" else mvp
            readers = [i for i, p in enumerate(layer.primitives) if _reads_depth(p)]
            last_reader = readers[-1] if readers and layer.depth_test else -1

            def flush(strokes: list[Any], at: int, layer: Layer = layer, matrix: Any = matrix,
                      later_reads: bool = later_reads, last_reader: int = last_reader) -> None:
                # The strokes' depth is read by a primitive at or after `at` in this
                # layer, or by a later layer.
                self._flush(strokes, matrix, viewport, layer.depth_test,
                            record_depth=later_reads or last_reader >= at)

            self._set_depth_fade(layer.depth_fade)
            self._set_depth_offset(layer.depth_offset)
            curves = [p for p in layer.primitives if isinstance(p, CurvePrimitive)]
            if curves:
                self._draw_curves(curves, matrix, viewport, layer.depth_test, changed)
            strokes: list[Any] = []
            for at, primitive in enumerate(layer.primitives):
                if isinstance(primitive, CurvePrimitive):
                    continue
                if isinstance(primitive, SurfacePrimitive):
                    flush(strokes, at)
                    self._over = None
                    self.surfaces.draw_primitive(primitive, matrix, viewport)
                    continue
                if isinstance(primitive, Text | Rect):
                    flush(strokes, at)
                    self._over = None
                    if isinstance(primitive, Text):
                        self.texts.draw(primitive, viewport)
                    else:
                        self.texts.fill(primitive, matrix, viewport)
                    continue
                if isinstance(primitive, Discs) and primitive.fill_color is not None:
                    flush(strokes, at)
                    self._over = None
                    self._filled_discs(primitive, matrix, viewport)
                    continue
                if strokes and _stroke_color(strokes[-1]) != _stroke_color(primitive):
                    flush(strokes, at)
                strokes.append(primitive)
            flush(strokes, len(layer.primitives))

    def _set_depth_fade(self, fade: Sequence[float] | None) -> None:
        """The layer's depth fade for the line stage (both programs); none is (0, 0, 0)."""
        self._fade = tuple(float(v) for v in fade) if fade is not None else (0.0, 0.0, 0.0)
        self.lines.set_uniform("depth_fade", self._fade)

    def _set_depth_offset(self, offset: Sequence[float] | None) -> None:
        """The layer's depth offset (the halos') for the line stage; none is (0, 0)."""
        self._offset = tuple(float(v) for v in offset) if offset is not None else (0.0, 0.0)
        self.lines.set_uniform("depth_offset", self._offset)

    def _flush(self, strokes: list[Any], mvp: np.ndarray, viewport: tuple[int, int],
               depth_test: bool, *, record_depth: bool = True) -> None:
        """Composite consecutive primitives of one colour as one stroke (recording its
        depth, in 3D, only where something drawn later reads it: ``record_depth``)."""
        if not strokes:
            return
        group = list(strokes)
        strokes.clear()
        common = {"mvp": mvp, "viewport_size": viewport}
        lines = self.lines

        def draw(min_coverage: float, composite_over: Any = None) -> None:
            passed = {"min_coverage": min_coverage, "composite_over": composite_over, **common}
            for p in group:
                if isinstance(p, Polylines):
                    if len(p.paths) == 1:
                        lines.polyline(p.paths[0], closed=p.closed[0], color=p.style.color,
                                       width=p.style.width, dash=p.style.dash, **passed)
                    else:
                        lines.polylines(p.paths, p.closed, color=p.style.color,
                                        width=p.style.width, dash=p.style.dash, **passed)
                elif isinstance(p, Segments):
                    lines.segments(p.starts, p.ends, color=p.style.color, width=p.style.width,
                                   dash=p.style.dash, **passed)
                else:
                    lines.discs(p.centers, color=p.color, diameter=p.diameter, **passed)
        self._stroke(_stroke_color(group[0]), draw, depth_test=depth_test,
                     bounds=lambda: _pixel_bounds(group, mvp, viewport),
                     record_depth=record_depth)

    def _stroke(self, color: Any, draw: Any, *, depth_test: bool, bounds: Any = None,
                record_depth: bool = True) -> None:
        """One stroke through the compositor: in one pass if it is the first thing drawn."""
        over, self._over = self._over, None
        self.compositor.stroke(color, draw, depth_test=depth_test, over=over, bounds=bounds,
                               record_depth=record_depth)

    def _filled_discs(self, discs: Discs, mvp: np.ndarray, viewport: tuple[int, int]) -> None:
        # Opaque rim-and-fill discs in one pass, painted in order (each on top of the ones
        # before) with plain blending that leaves alpha at 0 for the strokes' coverage
        # passes. NB: no depth test: control points stay visible (and pickable) in 3D even
        # where a curve passes in front of its own keys.
        ctx = self.ctx
        ctx.disable(moderngl.DEPTH_TEST)
        ctx.enable(moderngl.BLEND)
        ctx.blend_func = (moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA,
                          moderngl.ZERO, moderngl.ONE)
        try:
            self.lines.discs(discs.centers, color=discs.color, diameter=discs.diameter,
                             fill_color=discs.fill_color, fill_diameter=discs.fill_diameter,
                             mvp=mvp, viewport_size=viewport)
        finally:
            ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA

    def release(self) -> None:
        """Free every GL object this renderer owns."""
        self._release_target()
        self.lines.release()
        self.compositor.release()
        if self.pipeline is not None:
            self.pipeline.release()
            self.pipeline = None
        if self.batch is not None:
            self.batch.release()
            self.batch = None
        self.texts.release()
        self.surfaces.release()
        if self.stroke_layers is not None:
            self.stroke_layers.release()
        if self.tubes is not None:
            self.tubes.release()
            self.tubes = None


def _reads_depth(primitive: Any) -> bool:
    """Whether drawing ``primitive`` (in a depth-tested layer) tests against the depth of
    what was drawn before it: all but rim-and-fill discs, text and rectangles, which are
    painted over everything (:meth:`Renderer._filled_discs`, :mod:`viewer.gl.text`)."""
    if isinstance(primitive, Discs) and primitive.fill_color is not None:
        return False
    return not isinstance(primitive, Text | Rect)


def _depth_read_after(layers: Sequence[Layer], keep_depth: bool) -> list[bool]:
    """Per layer, whether a later layer (or, with ``keep_depth``, whatever the caller
    draws after them all) may read the depth buffer: one that is depth-tested, or holds
    surfaces or curves (which may draw as depth-tested tubes)."""
    reads = keep_depth
    after = []
    for layer in reversed(layers):
        after.append(reads)
        reads = reads or layer.depth_test or any(
            isinstance(p, SurfacePrimitive | CurvePrimitive) for p in layer.primitives)
    return after[::-1]


def _pixel_bounds(group: Sequence[Any], mvp: np.ndarray, viewport: tuple[int, int]
                  ) -> tuple[int, int, int, int] | None:
    """The window pixels ``(x, y, width, height)`` a group of CPU strokes can cover (their
    points' box grown by the widest reach), or None where that is not known (a point
    behind a perspective eye) or is the whole viewport anyway."""
    points, reach = [], 0.0
    for p in group:
        if isinstance(p, Polylines):
            points.extend(p.paths)
            reach = max(reach, 0.5 * p.style.width)
        elif isinstance(p, Segments):
            points.extend((p.starts, p.ends))
            reach = max(reach, 0.5 * p.style.width)
        else:
            points.append(p.centers)
            reach = max(reach, 0.5 * p.diameter)
    points = [np.asarray(q, dtype=np.float64) for q in points if len(q)]
    if not points:
        return None
    return _box_around(np.concatenate(_same_dims(points)), reach, mvp, viewport)


def _same_dims(arrays: Sequence[np.ndarray]) -> list[np.ndarray]:
    """2D and 3D points together: the 2D ones get z = 0."""
    if len({a.shape[1] for a in arrays}) > 1:
        return [np.c_[a, np.zeros(len(a))] if a.shape[1] == 2 else a for a in arrays]
    return list(arrays)


def _box_corners(lows_highs: np.ndarray) -> np.ndarray:
    """The corners of boxes given as rows low, high, low, high, ... ((2k, dim) -> (k 2^dim,
    dim)): under a projection the corners bound what is inside (all in front of the eye)."""
    boxes = lows_highs.reshape(-1, 2, lows_highs.shape[1])
    dim = boxes.shape[2]
    pick = (np.arange(2 ** dim)[:, None] >> np.arange(dim)) & 1      # (2^dim, dim) 0/1
    return boxes[:, pick, np.arange(dim)].reshape(-1, dim)


def _box_around(points: np.ndarray, reach: float, mvp: np.ndarray,
                viewport: tuple[int, int]) -> tuple[int, int, int, int] | None:
    """The window pixels within ``reach`` px of ``points``' projections (:func:`_clip_box`);
    None if a point is behind the eye."""
    pixels, clip_w = project_to_pixels(points, mvp, viewport)
    if not ((clip_w > 0).all() and np.isfinite(pixels).all()):
        return None
    return _clip_box(*points_box(pixels), reach, viewport)


def _clip_box(low: np.ndarray, high: np.ndarray, reach: float,
              viewport: tuple[int, int]) -> tuple[int, int, int, int] | None:
    """The pixel box ``low .. high`` grown by ``reach`` (plus the ramp, the quads' margin
    and a pixel for rounding) and clipped to the viewport, as ``(x, y, width, height)``;
    None when that is the whole viewport."""
    # NB: the ramp's 0.5 px and the quads' margin, and a pixel more for rounding.
    margin = reach + 2.0
    low = np.maximum(np.floor(low - margin), 0)
    high = np.minimum(np.ceil(high + margin), viewport)
    if (high <= low).any():
        return (0, 0, 0, 0)
    if (low <= 0).all() and (high >= viewport).all():
        return None
    return int(low[0]), int(low[1]), int(high[0] - low[0]), int(high[1] - low[1])


def _positions(primitives: Sequence[CurvePrimitive], changed: Iterable[int] | None
               ) -> list[int] | dict[int, Any] | None:
    """Scene curve indices ``changed`` as positions in ``primitives`` (a batch's order);
    a dict (index → keys moved) stays a dict."""
    if changed is None:
        return None
    if isinstance(changed, dict) and all(
            i < len(primitives) and primitives[i].index == i for i in changed):
        return changed
    where = {p.index: position for position, p in enumerate(primitives)}
    if isinstance(changed, dict):
        return {where[i]: keys for i, keys in changed.items() if i in where}
    return [where[i] for i in changed if i in where]


#: Pages of at most this many curves are checked for strokes that do not touch (every
#: pair of runs compared): then one pass over the background paints them all.
_DISJOINT_CURVES = 256


def _disjoint_runs(runs: Sequence[StrokeRun], primitives: Sequence[CurvePrimitive],
                   over: Sequence[float], margin: float, boxes: Any) -> bool:
    """Whether ``runs`` paint what one stroke at a time would in one pass over ``over``
    (the background, nothing drawn yet): their colours take one blend equation
    (:func:`viewer.gl.lines.direct_blend_equation`) and the pixels each run can touch (its
    curves' pixel boxes, ``boxes()``, grown by half their width plus ``margin``) are
    apart from every other run's, so each pixel is reached by one run's capsules only (a
    page of glyphs or contours, a colour each)."""
    if len(primitives) > _DISJOINT_CURVES:
        return False
    equations = {direct_blend_equation(run.color, over) for run in runs}
    if len(equations) != 1 or None in equations:
        return False
    pixels = boxes()
    if np.isnan(pixels).any():
        return False
    starts = np.array([run.first_curve for run in runs])
    reach = np.array([0.5 * p.style.width for p in primitives])[:, None] + margin
    low = np.minimum.reduceat(pixels[:, :2] - reach, starts)
    high = np.maximum.reduceat(pixels[:, 2:] + reach, starts)
    apart = ((high[:, None] < low[None]) | (high[None] < low[:, None])).any(axis=2)
    np.fill_diagonal(apart, True)
    return bool(apart.all())


def _stroke_color(primitive: Any) -> tuple[float, ...]:
    return primitive.style.color if hasattr(primitive, "style") else primitive.color


#: Scenes whose documents the offscreen renderer keeps (a notebook showing a few by turns).
_KEPT_DOCUMENTS = 4


class _Offscreen:
    """The process's one offscreen context and renderer, made on first use.

    NB: kept for the life of the process: EGL context creation is slow and drivers do not
    always give all of a destroyed context's memory back. Framebuffers are per call.
    """

    _lock = threading.Lock()
    _instance: _Offscreen | None = None

    def __init__(self) -> None:
        # NB: creating a context makes it current; the caller's (a test session's, a
        # window's) must stay current after render() returns, so it is put back.
        restore = current_egl_binding()
        try:
            self.ctx = create_offscreen_context()
            with self.ctx:
                self.renderer = Renderer(self.ctx)
        finally:
            restore()
        # The documents of the scenes rendered last, newest first: (weak reference to
        # the scene, its document). NB: weak, so that a scene let go is not kept alive.
        self._documents: list[tuple[Any, Document]] = []

    def document(self, scene: Any) -> Document:
        """The document of ``scene`` (made on its first render), brought up to date with
        what the user changed in it since."""
        for position, (ref, document) in enumerate(self._documents):
            if ref() is scene:
                if position:
                    self._documents.insert(0, self._documents.pop(position))
                document.update()
                return document
        document = Document(scene)
        self._documents = [(weakref.ref(scene), document),
                           *[(r, d) for r, d in self._documents if r() is not None]
                           ][:_KEPT_DOCUMENTS]
        return document

    @classmethod
    def get(cls) -> _Offscreen:
        with cls._lock:
            if cls._instance is None:
                cls._instance = cls()
            return cls._instance


def render(scene: Any, size: Sequence[int] | None = None, *, samples: int | None = None
           ) -> Image.Image:
    """Render ``scene`` offscreen (standalone EGL context) to an RGB image.

    Parameters
    ----------
    scene : viewer.scene.Scene
    size : (width, height), optional
        Image size in pixels; defaults to ``scene.size``.
    samples : int, optional
        Multisampling: 0 for none. Strokes are anti-aliased analytically, so MSAA only
        smooths where depth testing cuts strokes (3D); the default is 4 for 3D scenes and
        0 for 2D ones.

    Returns
    -------
    PIL.Image.Image
        Mode ``"RGB"``, rows top-down.

    Raises
    ------
    viewer.gl.context.GLUnavailableError
        No OpenGL 4.1 context can be made (the message says what to install).

    Examples
    --------
    >>> from viewer.scene import Scene
    >>> render(Scene.demo(), size=(300, 200)).size     # doctest: +SKIP
    (300, 200)
    """
    restore = current_egl_binding()
    offscreen = _Offscreen.get()
    # NB: our context is made current for the call and the caller's put back after it
    # (moderngl's `with ctx:` leaves none current), so that render() is safe in a process
    # with other GL contexts.
    try:
        with offscreen.ctx:
            return offscreen.renderer.render_image(scene, size, samples=samples,
                                                   document=offscreen.document(scene))
    finally:
        restore()
