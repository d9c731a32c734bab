"""Many strokes of many colours in a fixed number of passes: per-pixel layers of stroke keys.

:class:`viewer.gl.lines.StrokeCompositor` composites one stroke (a run of curves of one
colour) at a time — a coverage pass and a resolve pass each — so a page of 10⁴ curves of
a colour each is 2·10⁴ passes. :class:`StrokeLayers` draws all the runs of a batch in one
draw and one resolve, with the same rules: painter's order between strokes, and within a
stroke the largest coverage at a pixel wins (a translucent stroke is blended once however
many of its capsules overlap there).

How: every fragment of the one draw (``line.frag`` with ``STROKE_LAYERS``) makes a key
``(stroke index + 1) << 8 | round(255 · alpha)`` and inserts it into its pixel's list of
the :data:`LAYERS` largest keys, one r32ui layer of a texture array each, with
``imageAtomicMax`` (a stroke drawn later has a larger key, and a stroke's larger coverage
replaces its smaller one), and writes depth 0. The resolve (``stroke_layers_resolve.frag``),
one triangle over the view at depth 1 with the test GREATER, so that it runs only where a
stroke wrote depth (the 2D frame's depth buffer holds 1), composites each pixel's list
over the framebuffer, each stroke's colour from a table, puts the depth back to 1 and
clears the list for the next frame. The result is that of the one-stroke-at-a-time
passes (up to the framebuffer's 8-bit rounding, once instead of per stroke) wherever at
most :data:`LAYERS` strokes cover a pixel; where more do, the bottom ones are dropped.

Example
-------
>>> layers = StrokeLayers(ctx)                                         # doctest: +SKIP
>>> layers.paint(batch.runs, batch_curves, (800, 600),
...              lambda extra: pipeline.draw_run(batch, everything, mvp=mvp,
...                                              viewport=(800, 600), uniforms=extra,
...                                              stroke_layers=LAYERS))  # doctest: +SKIP
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import moderngl
import numpy as np

from viewer.gl.glsl import build_program, set_uniforms
from viewer.gl.lines import _write_masks

__all__ = ["LAYERS", "MAX_BYTES", "StrokeLayers", "stroke_layers_available"]

#: Strokes kept per pixel, for 4 bytes a pixel each (8: 15 MB at 800×600). NB: on the
#: benchmark pages no pixel has more than 2; 100 curves of 1 px each spanning the view
#: put up to 9 over a pixel (10 pixels over 8), 1000 of them up to 32 (benchmarks/
#: RESULTS-api.md: there 8 layers differ from one stroke at a time by up to 78/255 on 4 %
#: of the pixels, 16 layers by 3/255, 4 layers already by 146/255 with 100 curves).
LAYERS = 8
#: The most memory the layers may take (bytes): a larger viewport (above 16 Mpixels with
#: 8 layers) is drawn one stroke at a time instead.
MAX_BYTES = 1 << 29
#: Texture units: the batch's records are on 0 (viewer.gl.pipeline).
_STROKE_OF_CURVE_UNIT = 1
_STROKE_COLORS_UNIT = 2
_STROKE_KEYS_UNIT = 3        # the layers again, as a sampler for the resolve's reads
_IMAGE_UNIT = 0
_TABLE_WIDTH = 4096
_GL_SHADER_IMAGE_ACCESS_BARRIER_BIT = 0x00000020


def stroke_layers_available(ctx: moderngl.Context) -> bool:
    """Whether the context has image load/store and atomics (GL 4.2, or the extension).

    Examples
    --------
    >>> stroke_layers_available(ctx)          # doctest: +SKIP
    True
    """
    return ctx.version_code >= 420 or "GL_ARB_shader_image_load_store" in ctx.extensions


def _table(values: np.ndarray, components: int, ctx: moderngl.Context,
           held: moderngl.Texture | None) -> moderngl.Texture:
    """``values`` (n, components) float32 in a row-major texture of :data:`_TABLE_WIDTH`
    texels a row (``held`` reused when its size fits)."""
    count = max(len(values), 1)
    width = min(count, _TABLE_WIDTH)
    height = -(-count // width)
    data = np.zeros((height * width, components), dtype=np.float32)
    data[: len(values)] = values
    if held is None or held.size != (width, height):
        if held is not None:
            held.release()
        held = ctx.texture((width, height), components, dtype="f4")
        held.filter = moderngl.NEAREST, moderngl.NEAREST
    held.write(data.tobytes())
    return held


class StrokeLayers:
    """Draw a batch's stroke runs, a colour each, in one draw and one resolve pass.

    Parameters
    ----------
    ctx : moderngl.Context
        With image load/store (:func:`stroke_layers_available`).
    layers : int
        Strokes kept per pixel (:data:`LAYERS`).

    Attributes
    ----------
    layers : int

    Examples
    --------
    >>> stroke_layers = StrokeLayers(ctx)                  # doctest: +SKIP
    >>> stroke_layers.paint(batch.runs, 100, (800, 600), draw_all)   # doctest: +SKIP
    >>> stroke_layers.release()                            # doctest: +SKIP
    """

    def __init__(self, ctx: moderngl.Context, layers: int = LAYERS) -> None:
        if int(layers) < 1:
            raise ValueError(f"layers: expected a positive integer, got {layers!r}")
        self.ctx = ctx
        self.layers = int(layers)
        self._program = build_program(ctx, vertex="stroke_resolve.vert",
                                      fragment="stroke_layers_resolve.frag",
                                      defines={"STROKE_LAYERS": self.layers})
        set_uniforms(self._program, {"stroke_layers": _IMAGE_UNIT,
                                     "stroke_colors": _STROKE_COLORS_UNIT,
                                     "resolve_depth": 1.0,
                                     "stroke_keys": _STROKE_KEYS_UNIT})
        self._vao = ctx.vertex_array(self._program, [])
        self._image: Any = None
        self._stroke_of_curve: moderngl.Texture | None = None
        self._stroke_colors: moderngl.Texture | None = None
        self._runs: Sequence[Any] | None = None     # the runs the tables were made for
        self._curves = -1

    def suits(self, viewport: tuple[int, int]) -> bool:
        """Whether the bound framebuffer can be painted through the layers: single-sampled
        (NB: the lists are per pixel, the depth marks per sample; on a 4-sample target the
        picture differed from one stroke at a time along one curve of a test page, by up to
        189/255, cause not found), and the layers for ``viewport`` within
        :data:`MAX_BYTES`."""
        fbo = self.ctx.fbo
        return fbo is not None and fbo.samples == 0 and \
            4 * self.layers * int(viewport[0]) * int(viewport[1]) <= MAX_BYTES

    def uniforms(self) -> dict[str, int]:
        """What the strokes' programs (line.frag with ``STROKE_LAYERS``) need set."""
        return {"stroke_of_curve": _STROKE_OF_CURVE_UNIT, "stroke_layers": _IMAGE_UNIT}

    def paint(self, runs: Sequence[Any], curves: int, viewport: tuple[int, int],
              draw: Callable[[dict[str, int]], None]) -> None:
        """Paint ``runs`` (``CurveBatch.runs``: consecutive curves, a colour each) over the
        bound framebuffer.

        ``draw(uniforms)`` must draw every curve of the runs once, through programs built
        with ``STROKE_LAYERS = self.layers`` (``CurvePipeline.draw_run(...,
        stroke_layers=)``), with ``uniforms`` set; ``curves`` is the batch's curve count.
        Colour writes are off meanwhile: the strokes reach the framebuffer in the resolve.
        """
        ctx = self.ctx
        self._tables(runs, curves)
        self._target(viewport)
        fbo = ctx.fbo
        self._image.bind_to_image(_IMAGE_UNIT, read=True, write=True)
        self._image.use(_STROKE_KEYS_UNIT)
        self._stroke_of_curve.use(_STROKE_OF_CURVE_UNIT)
        self._stroke_colors.use(_STROKE_COLORS_UNIT)
        # The strokes write depth 0 where they reach (the 2D frame's depth buffer holds 1):
        # the resolve runs there only.
        ctx.disable(moderngl.BLEND)
        ctx.enable(moderngl.DEPTH_TEST)
        ctx.depth_func = "1"
        _write_masks(fbo, color=(False, False, False, False), depth=True)
        try:
            draw(self.uniforms())
        finally:
            _write_masks(fbo, color=(True, True, True, True))
            # NB: the resolve runs whatever happened, so the layers are clear again.
            # NB: all barriers: the resolve reads the layers through a sampler too.
            ctx.memory_barrier()
            ctx.depth_func = ">"
            ctx.enable(moderngl.BLEND)
            ctx.blend_equation = moderngl.FUNC_ADD
            ctx.blend_func = (moderngl.ONE, moderngl.ONE_MINUS_SRC_ALPHA,
                              moderngl.ZERO, moderngl.ONE)
            self._vao.render(moderngl.TRIANGLES, vertices=3)
            ctx.memory_barrier(_GL_SHADER_IMAGE_ACCESS_BARRIER_BIT)
            ctx.disable(moderngl.DEPTH_TEST)
            ctx.depth_func = "<"
            ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA

    def _tables(self, runs: Sequence[Any], curves: int) -> None:
        """Each curve's stroke and each stroke's colour, remade when the runs are new."""
        if runs is self._runs and curves == self._curves:
            return
        counts = np.fromiter((run.curves for run in runs), dtype=np.int64, count=len(runs))
        stroke = np.zeros(curves, dtype=np.float32)
        stroke[: counts.sum()] = np.repeat(np.arange(len(runs), dtype=np.float32), counts)
        colors = np.array([run.color for run in runs], dtype=np.float32).reshape(-1, 4)
        self._stroke_of_curve = _table(stroke[:, None], 1, self.ctx, self._stroke_of_curve)
        self._stroke_colors = _table(colors, 4, self.ctx, self._stroke_colors)
        self._runs, self._curves = runs, curves

    def _target(self, viewport: tuple[int, int]) -> None:
        """The layers, one r32ui texture-array layer each, at least the viewport's size,
        zero (the resolve leaves them so); NEAREST, as an integer texture must be to be
        sampled."""
        width, height = (int(v) for v in viewport)
        if self._image is not None:
            have = self._image.size[:2]
            if have[0] >= width and have[1] >= height:
                return
            self._image.release()
            width, height = max(width, have[0]), max(height, have[1])
        self._image = self.ctx.texture_array((width, height, self.layers), 1, dtype="u4")
        self._image.write(bytes(4 * width * height * self.layers))
        self._image.filter = moderngl.NEAREST, moderngl.NEAREST

    def release(self) -> None:
        """Free the GL objects (idempotent)."""
        for obj in (self._image, self._stroke_of_curve, self._stroke_colors):
            if obj is not None:
                obj.release()
        self._image = self._stroke_of_curve = self._stroke_colors = None
        self._runs, self._curves = None, -1
        if self._vao is not None:
            self._vao.release()
            self._program.release()
            self._vao = None
