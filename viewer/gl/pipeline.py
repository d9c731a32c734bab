"""The GPU curve pipeline: tessellate batched curves in GLSL, draw them, read them back.

Curves go to the GPU as they are in :mod:`splines`, all of a scene in one
:class:`viewer.gl.batch.CurveBatch`: one vertex per entry of each ``curve.key_points`` and
one 4-index patch per segment from ``curve.patch_indices()``. The tessellation control
stage (``shaders/curve.tesc``) reads the patch's curve record, assembles the segment's
geometry ``G`` (computing cardinal, Catmull-Rom and Kochanek-Bartels tangents there) and
picks the level; the evaluation stage (``shaders/curve.tese``) computes ``U · M · G``. The
only per-key data computed on the CPU are what is global: the natural spline's tangents,
the open ends' tangents and phantom points, all of which ``splines`` already provides.

Key vertex layout (:data:`KEY_DTYPE`, 52 bytes): position (vec3 relative to the curve's
origin, z = 0 for 2D), tangent_in, tangent_out (vec3; ``curve.tangents_in/out`` where the
GPU takes them from the buffer, else 0), params (vec4: tension, bias, continuity, flags).

:class:`GpuCurve` is a batch of one curve, for read-back and single-curve drawing.

Example
-------
>>> import splines as sp
>>> from viewer.gl.context import create_offscreen_context
>>> ctx = create_offscreen_context()
>>> pipeline = CurvePipeline(ctx)
>>> gpu_curve = pipeline.upload(sp.CatmullRomSpline([[0, 0], [1, 2], [3, 2], [4, 0]]))
>>> samples = pipeline.read_back(gpu_curve, mvp=np.eye(4), viewport=(64, 64),
...                              fixed_level=8)
>>> samples.shape
(3, 9, 3)
>>> pipeline.release(); ctx.release()
"""

from __future__ import annotations

import math
import weakref
from collections.abc import Mapping, Sequence
from typing import Any

import moderngl
import numpy as np

from viewer.gl.batch import (
    KEY_BYTES,
    KEY_DTYPE,
    KIND_IDS,
    CurveBatch,
    CurveStyle,
    StrokeRun,
    kind_uniforms,
    pack_keys,
)
from viewer.gl.context import max_tess_gen_level
from viewer.gl.defines import spline_defines
from viewer.gl.glsl import build_program, set_uniforms
from viewer.gl.pieces import CAPTURED, PieceBuffer

__all__ = [
    "KIND_IDS",
    "KEY_DTYPE",
    "KEY_BYTES",
    "kind_uniforms",
    "pack_keys",
    "GpuCurve",
    "CurvePipeline",
]

_READBACK_WIDTH = 4096
# NB: llvmpipe restarts gl_PrimitiveID every 256 patches within one draw call (measured with
# Mesa 22.3), so read-back, which uses it as the segment index, draws 256 patches at a time.
_READBACK_BATCH_PATCHES = 256  # texels per row of the read-back target (a linear layout)
# Segments whose Bezier hull lies farther than this plus half the line width off screen
# are culled.
_CULL_MARGIN_PX = 2.0
_RECORDS_UNIT = 0  # texture unit of the curve records
# The uniforms of the tessellation and geometry stages: captured quads are valid for one
# set of their values.
_QUAD_SETTINGS = ("viewport_size", "tolerance_px", "fixed_level", "cull_margin_px",
                  "aa_margin_px", "depth_offset", "halo")


class GpuCurve(CurveBatch):
    """One curve's GL buffers: a :class:`~viewer.gl.batch.CurveBatch` of one curve.

    Made by :meth:`CurvePipeline.upload`; :meth:`update` re-uploads only what changed.

    Attributes
    ----------
    keys : moderngl.Buffer
        ``m`` records of :data:`KEY_DTYPE`.
    indices : moderngl.Buffer
        ``(segments, 4)`` int32 patch indices.
    segments : int
    kind_id, cardinal_s, alpha : int, float, float
        The curve's kind uniforms (:func:`kind_uniforms`), as its record holds them.
    origin : (3,) float64
        Its keys are uploaded relative to this point.
    bytes_uploaded : int
        Total key and index bytes written since creation.

    Examples
    --------
    >>> gpu_curve = pipeline.upload(curve)                  # doctest: +SKIP
    >>> gpu_curve.update(curve_with_one_key_moved)          # doctest: +SKIP
    52
    """

    _DEFAULT_STYLE = CurveStyle((0.0, 0.0, 0.0, 1.0), 1.0)

    def __init__(self, ctx: moderngl.Context, curve: Any) -> None:
        super().__init__(ctx)
        self._style = self._DEFAULT_STYLE
        self.update(curve)

    def update(self, curve: Any) -> int:
        """Re-upload what differs from the curve last uploaded; return the bytes written.

        The keys are compared record by record and only the changed runs are written; the
        index buffer is rewritten only when the topology (kind, closed, key and segment
        counts) changes.

        Examples
        --------
        >>> moved = curve.points.copy(); moved[5] += 1.0          # doctest: +SKIP
        >>> gpu_curve.update(sp.CatmullRomSpline(moved))           # doctest: +SKIP
        52
        """
        self._curve = curve
        self.kind_id, self.cardinal_s, self.alpha = kind_uniforms(curve)
        return self.sync([curve], [self._style])

    def restyle(self, color: Sequence[float], width: float) -> None:
        """Set the colour and width its record holds (a single-curve draw's style)."""
        style = CurveStyle(_rgba(color), float(width))
        if style != self._style:
            self._style = style
            self.sync([self._curve], [style], changed=[0])

    @property
    def segments(self) -> int:
        return self.patches

    @property
    def origin(self) -> np.ndarray:
        return self.origins[0]


def _rgba(color: Sequence[float]) -> tuple[float, float, float, float]:
    values = tuple(float(c) for c in color)
    if len(values) == 3:
        values = (*values, 1.0)
    if len(values) != 4:
        raise ValueError(f"color: expected 3 or 4 numbers (r, g, b[, a]), got {color!r}")
    return values  # type: ignore[return-value]


class CurvePipeline:
    """Draws ``splines`` curves through the tessellation shaders; reads back what they computed.

    Programs are compiled on first use. Patches are drawn in batches of
    :attr:`batch_patches` so that very long curves (10⁶ keys) stay within driver limits.

    Parameters
    ----------
    ctx : moderngl.Context
        An OpenGL 4.1+ context (:func:`viewer.gl.context.create_offscreen_context`).

    Examples
    --------
    >>> pipeline = CurvePipeline(ctx)                                     # doctest: +SKIP
    >>> gpu_curve = pipeline.upload(curve)                                # doctest: +SKIP
    >>> pipeline.draw(gpu_curve, mvp=mvp, viewport=(800, 600), color=(0, 0, 1, 1),
    ...               width=3.0)                                          # doctest: +SKIP
    >>> pipeline.release()                                                # doctest: +SKIP
    """

    batch_patches = 1 << 16

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        #: The line stage's quad margin (:func:`viewer.gl.lines.aa_margin_px`); the
        #: renderer sets it for its target.
        self.aa_margin_px = 0.5
        self._programs: dict[str, moderngl.Program] = {}
        self._max_level: int | None = None
        # NB: weak, so curves the caller drops (or releases) do not pile up here.
        self._curves: weakref.WeakSet[GpuCurve] = weakref.WeakSet()

    @property
    def max_level(self) -> int:
        """``GL_MAX_TESS_GEN_LEVEL`` of the context (64 on Mesa)."""
        if self._max_level is None:
            self._max_level = max_tess_gen_level(self.ctx)
        return self._max_level

    def _program(self, name: str, stroke_layers: int = 0) -> moderngl.Program:
        """The programs, compiled on first use.

        - ``draw``: the curve stages -> line.geom -> line.frag; ``capture``: the same
          stages up to line.geom, its quads captured (viewer.gl.pieces.CAPTURED) with no
          raster;
        - ``quads``: quad.vert -> line.frag, redrawing captured quads;
        - ``readback``: the curve stages -> readback.geom -> readback.frag.

        With ``stroke_layers`` > 0, ``draw`` and ``quads`` put their fragments into that
        many stroke layers (line.frag's ``STROKE_LAYERS``, viewer.gl.stroke_layers).
        """
        key = f"{name}/{stroke_layers}" if stroke_layers else name
        program = self._programs.get(key)
        if program is None:
            defines = spline_defines()
            if name != "readback":
                defines["STYLE_FROM_RECORDS"] = "1"
            if stroke_layers:
                defines["STROKE_LAYERS"] = str(int(stroke_layers))
            if name == "quads":
                program = build_program(self.ctx, vertex="quad.vert", fragment="line.frag",
                                        defines=defines)
            else:
                geometry, fragment = {
                    "readback": ("readback.geom", "readback.frag"),
                    "capture": ("line.geom", None),
                }.get(name, ("line.geom", "line.frag"))
                program = build_program(
                    self.ctx, vertex="curve.vert", tess_control="curve.tesc",
                    tess_evaluation="curve.tese", geometry=geometry, fragment=fragment,
                    defines=defines, varyings=CAPTURED if name == "capture" else (),
                )
                set_uniforms(program, {"curve_records": _RECORDS_UNIT})
            self._programs[key] = program
        return program

    def upload(self, curve: Any) -> GpuCurve:
        """Pack and upload a ``splines.Curve``; the pipeline releases it on :meth:`release`.

        Examples
        --------
        >>> gpu_curve = pipeline.upload(sp.BSpline(points))       # doctest: +SKIP
        """
        gpu_curve = GpuCurve(self.ctx, curve)
        self._curves.add(gpu_curve)
        return gpu_curve

    def _render_patches(
        self,
        program: moderngl.Program,
        batch: CurveBatch,
        first_patch: int,
        patches: int,
        chunk: int | None = None,
    ) -> None:
        """Draw patches ``first_patch .. first_patch + patches`` of ``batch``, ``chunk`` at a
        time; ``patch_base`` is each draw's first patch relative to ``first_patch``."""
        if patches <= 0:
            return
        vao = batch.vertex_array(program)
        batch.records.use(_RECORDS_UNIT)
        # NB: patch_vertices is global context state, not part of the vertex array.
        self.ctx.patch_vertices = 4
        chunk = chunk or self.batch_patches
        for offset in range(0, patches, chunk):
            count = min(chunk, patches - offset)
            set_uniforms(program, {"patch_base": offset})
            vao.render(moderngl.PATCHES, vertices=4 * count, first=4 * (first_patch + offset))

    def _check_level(self, fixed_level: int | None) -> int:
        if fixed_level is None:
            return 0
        level = int(fixed_level)
        if level < 1 or level > self.max_level**2:
            raise ValueError(f"fixed_level: expected 1..{self.max_level**2}, got {fixed_level!r}")
        return level

    def prepare(self, batch: CurveBatch, stroke_layers: int = 0) -> None:
        """Make every GL object drawing ``batch`` will need (its vertex arrays for each
        program, those into ``stroke_layers`` layers too, its piece buffer), so that their
        number stays the same from frame to frame whichever path a run takes."""
        for name in ("draw", "capture"):
            batch.vertex_array(self._program(name))
        if batch.pieces is None:
            batch.pieces = PieceBuffer(self.ctx)
        batch.pieces.vertex_array(self._program("quads"))
        if stroke_layers:
            batch.vertex_array(self._program("draw", stroke_layers))
            batch.pieces.vertex_array(self._program("quads", stroke_layers))

    def draw_run(
        self,
        batch: CurveBatch,
        run: StrokeRun,
        *,
        mvp: np.ndarray,
        viewport: Sequence[int],
        tolerance_px: float = 0.25,
        fixed_level: int | None = None,
        uniforms: Mapping[str, Any] | None = None,
        stroke_layers: int = 0,
    ) -> None:
        """Draw one stroke run of a batch: every patch of its curves.

        Each curve's colour, width and dashes come from its record; ``mvp`` is the view's
        scene → clip matrix (float64), folded with each curve's origin by the batch. Chunks
        of the run drawn unchanged before come from their captured quads, the others
        through the tessellation stages (:class:`viewer.gl.pieces.PieceBuffer`): the same
        pixels either way; one call draws the captured chunks, one the changed ones per
        stretch of consecutive chunks. With ``stroke_layers`` > 0 the fragments go into
        that many stroke layers instead of the framebuffer
        (:class:`viewer.gl.stroke_layers.StrokeLayers`, whose uniforms ``uniforms`` holds).

        Examples
        --------
        >>> for run in batch.runs:
        ...     pipeline.draw_run(batch, run, mvp=mvp, viewport=(800, 600))   # doctest: +SKIP
        """
        batch.set_view(mvp)
        values = {
            "viewport_size": tuple(float(v) for v in viewport),
            "tolerance_px": float(tolerance_px),
            "fixed_level": self._check_level(fixed_level),
            "cull_margin_px": _CULL_MARGIN_PX,
            "aa_margin_px": float(self.aa_margin_px),
            "depth_offset": (0.0, 0.0),
            "halo": (0.0, 0.0),
            # Fully covered strokes unless the caller asks otherwise: uniforms keep their
            # values between draws, so set the line stage's optional ones each time.
            "min_coverage": 0.0,
            "composite_over": (0.0, 0.0, 0.0, 0.0),
            "depth_fade": (0.0, 0.0, 0.0),
            **(uniforms or {}),
        }
        if not values["tolerance_px"] > 0:
            raise ValueError(f"tolerance_px: expected > 0, got {tolerance_px!r}")
        # What the quads depend on besides the batch (its patch stamps cover keys, records
        # and the view folded into them); the fragment uniforms are applied when drawn.
        settings = tuple((name, tuple(np.ravel(values[name])))
                         for name in _QUAD_SETTINGS)
        self.prepare(batch, stroke_layers)
        capture = self._program("capture")
        quads = self._program("quads", stroke_layers)
        direct = self._program("draw", stroke_layers)
        batch.records.use(_RECORDS_UNIT)
        self.ctx.patch_vertices = 4
        batch.pieces.draw_run(
            (run.first_patch, run.patches), batch.patch_stamps, settings,
            capture=(capture, batch.vertex_array(capture)), quads=quads,
            direct=(direct, lambda first, count: self._render_patches(direct, batch, first,
                                                                       count)),
            prepare=lambda program: set_uniforms(program, values))

    def draw(
        self,
        gpu_curve: GpuCurve,
        *,
        mvp: np.ndarray,
        viewport: Sequence[int],
        color: Sequence[float],
        width: float,
        tolerance_px: float = 0.25,
        fixed_level: int | None = None,
        uniforms: Mapping[str, Any] | None = None,
    ) -> None:
        """Draw a curve as a screen-space line of ``width`` pixels into the bound framebuffer.

        Parameters
        ----------
        gpu_curve : GpuCurve
        mvp : (4, 4) array
            World to clip space, row-major (:func:`viewer.camera.view_projection`).
        viewport : (width, height)
            Viewport size in pixels.
        color : (r, g, b, a)
            Linear 0..1.
        width : float
            Line width in pixels.
        tolerance_px : float
            Allowed distance, in pixels, between the drawn polyline and the curve.
        fixed_level : int, optional
            Exactly this many line pieces per segment instead of the adaptive level.
        uniforms : mapping, optional
            More uniforms for the line stage (``min_coverage``), set where the program
            has them.

        Examples
        --------
        >>> pipeline.draw(gpu_curve, mvp=mvp, viewport=(800, 600), color=(0, 0, 0, 1),
        ...               width=2.0)                                          # doctest: +SKIP
        """
        if not width > 0:
            raise ValueError(f"width: expected a positive number of pixels, got {width!r}")
        gpu_curve.restyle(color, width)
        for run in gpu_curve.runs:
            self.draw_run(gpu_curve, run, mvp=mvp, viewport=viewport,
                          tolerance_px=tolerance_px, fixed_level=fixed_level, uniforms=uniforms)

    def _read_back_raw(
        self,
        gpu_curve: GpuCurve,
        *,
        mvp: np.ndarray,
        viewport: Sequence[int],
        fixed_level: int,
        tolerance_px: float,
        stride: int,
    ) -> np.ndarray:
        """(segments, stride, 4) texels: (x, y, z, total pieces), positions in the scene's
        coordinates (float64, the curve's origin added back); NaN/-1 where not written."""
        segments = gpu_curve.segments
        total = segments * stride
        width = min(total, _READBACK_WIDTH)
        height = math.ceil(total / width)
        max_size = self.ctx.info["GL_MAX_TEXTURE_SIZE"]
        if height > max_size:
            raise ValueError(
                f"read_back: {segments} segments × {stride} samples exceed the "
                f"{width}×{max_size} read-back target"
            )
        program = self._program("readback")
        target = self.ctx.texture((width, height), 4, dtype="f4")
        # Poison: NaN positions and a negative count mark every texel nobody wrote.
        poison = np.full((height, width, 4), np.nan, dtype=np.float32)
        poison[..., 3] = -1.0
        target.write(poison.tobytes())
        framebuffer = self.ctx.framebuffer(color_attachments=[target])
        try:
            gpu_curve.set_view(mvp)
            set_uniforms(program, {
                "viewport_size": tuple(float(v) for v in viewport),
                "tolerance_px": float(tolerance_px),
                "fixed_level": fixed_level,
                "cull_margin_px": 1e30,  # read-back wants every segment, on screen or not
                "samples_per_patch": stride,
                "target_size": (width, height),
            })
            with self.ctx.scope(framebuffer=framebuffer, enable_only=0):
                framebuffer.viewport = (0, 0, width, height)
                self._render_patches(
                    program, gpu_curve, 0, segments,
                    min(self.batch_patches, _READBACK_BATCH_PATCHES),
                )
            texels = np.frombuffer(target.read(), dtype=np.float32).reshape(-1, 4)
        finally:
            framebuffer.release()
            target.release()
        texels = texels[:total].reshape(segments, stride, 4).astype(np.float64)
        # The evaluation stage works relative to the curve's origin; add it in float64.
        texels[..., :3] += gpu_curve.origin
        return texels

    def read_back(
        self,
        gpu_curve: GpuCurve,
        *,
        mvp: np.ndarray,
        viewport: Sequence[int],
        fixed_level: int,
    ) -> np.ndarray:
        """The world positions the evaluation stage computed, at ``u = i / fixed_level``.

        Each tessellated vertex is rendered as one point into a float32 target that was
        poisoned first, so a sample the GPU never wrote is NaN.

        Parameters
        ----------
        fixed_level : int
            Pieces per segment; 1..max_level, or a product ``a · b`` of two factors
            ≤ max_level (longer segments are split into isolines of equal length).

        Returns
        -------
        (segments, fixed_level + 1, 3) float64
            ``[k, i]`` is the position at ``t = k + i / fixed_level`` (z = 0 for 2D); NaN
            where nothing was written.

        Examples
        --------
        >>> pipeline.read_back(gpu_curve, mvp=np.eye(4), viewport=(64, 64),
        ...                    fixed_level=16).shape                   # doctest: +SKIP
        (3, 17, 3)
        """
        level = self._check_level(fixed_level)
        lines = math.ceil(level / self.max_level)
        if lines * math.ceil(level / lines) != level:
            raise ValueError(
                f"fixed_level: {level} is not lines × pieces with both ≤ {self.max_level}"
            )
        texels = self._read_back_raw(
            gpu_curve, mvp=mvp, viewport=viewport, fixed_level=level, tolerance_px=1.0,
            stride=level + 1,
        )
        return texels[..., :3].copy()

    def read_back_adaptive(
        self,
        gpu_curve: GpuCurve,
        *,
        mvp: np.ndarray,
        viewport: Sequence[int],
        tolerance_px: float = 0.25,
    ) -> list[np.ndarray]:
        """What the evaluation stage computed with the adaptive level, per segment.

        Returns
        -------
        list of (n_k + 1, 3) float64
            Segment k's positions at ``u = i / n_k``, ``n_k`` the level the control stage
            chose. Raises RuntimeError if a sample was not written.

        Examples
        --------
        >>> [len(s) - 1 for s in pipeline.read_back_adaptive(
        ...     gpu_curve, mvp=mvp, viewport=(800, 600))]               # doctest: +SKIP
        [1, 37]
        """
        if not tolerance_px > 0:
            raise ValueError(f"tolerance_px: expected > 0, got {tolerance_px!r}")
        texels = self._read_back_raw(
            gpu_curve, mvp=mvp, viewport=viewport, fixed_level=0, tolerance_px=tolerance_px,
            stride=self.max_level**2 + 1,
        )
        result = []
        for segment, row in enumerate(texels):
            pieces = int(row[0, 3])
            if pieces < 1 or not (row[: pieces + 1, 3] == pieces).all():
                raise RuntimeError(f"read_back_adaptive: segment {segment} was not fully written")
            result.append(row[: pieces + 1, :3].copy())
        return result

    def release(self) -> None:
        """Free the programs and every uploaded curve (idempotent)."""
        for gpu_curve in list(self._curves):
            gpu_curve.release()
        self._curves.clear()
        for program in self._programs.values():
            program.release()
        self._programs.clear()
