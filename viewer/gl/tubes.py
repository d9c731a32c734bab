"""Curves as lit tubes: the layers' tube primitives drawn from the curves' own tessellation.

A tube is the curve's stroke made solid: the same batch of patches
(:class:`viewer.gl.batch.CurveBatch`, shared with the strokes) and the same control and
evaluation stages as :mod:`viewer.gl.pipeline` (``curve.vert`` → ``curve.tesc`` →
``curve.tese``, the latter built with ``CURVE_TANGENT`` so that it hands the analytic
tangent on), then ``shaders/tube.geom`` instead of the line stage: every tessellated line
piece becomes a ring segment of :data:`SIDES` quads around the curve, and
``shaders/tube.frag`` lights it (headlight, ambient, highlight), with the scene's depth
fade toward the background. The tube is opaque and writes depth, so it hides and is
hidden by the scene's strokes as solid objects are.

A tube's radius is its curve's stroke width (the record's, in pixels) times
``tube_scale`` (scene units per pixel): :attr:`viewer.layers.CurvePrimitive.tube` makes a
tube as wide as its stroke at the camera target's depth.

Example
-------
>>> tubes = TubeRenderer(ctx)                                               # doctest: +SKIP
>>> tubes.draw(batch, [(0, batch.patches)], mvp, (800, 600), tube_scale=0.01)  # doctest: +SKIP
>>> tubes.release()                                                         # doctest: +SKIP
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import moderngl
import numpy as np

from viewer.gl.batch import CurveBatch
from viewer.gl.defines import spline_defines
from viewer.gl.glsl import build_program, set_uniforms

__all__ = ["TubeRenderer", "SIDES"]

#: Quads around the tube (``TUBE_SIDES`` in tube.geom).
SIDES = 16
_RECORDS_UNIT = 0
_CHUNK_PATCHES = 1 << 16


class TubeRenderer:
    """Draws patch ranges of a curve batch as tubes into the bound framebuffer (it needs a
    depth buffer).

    Parameters
    ----------
    ctx : moderngl.Context
        OpenGL 4.1+ (tessellation and geometry stages).
    tolerance_px : float
        The tessellation's allowed distance of the tube's axis from the curve, in pixels.
    """

    def __init__(self, ctx: moderngl.Context, tolerance_px: float = 0.25) -> None:
        self.ctx = ctx
        self.tolerance_px = float(tolerance_px)
        defines = {**spline_defines(), "CURVE_TANGENT": "1"}
        self.program = build_program(
            ctx, vertex="curve.vert", tess_control="curve.tesc",
            tess_evaluation="curve.tese", geometry="tube.geom", fragment="tube.frag",
            defines=defines)

    def _set(self, name: str, value: Any) -> None:
        set_uniforms(self.program, {name: value})

    def draw(
        self,
        batch: CurveBatch,
        ranges: Sequence[tuple[int, int]],
        mvp: np.ndarray,
        viewport: Sequence[int],
        *,
        tube_scale: float,
        background: Sequence[float] = (1.0, 1.0, 1.0),
        depth_fade: Sequence[float] | None = None,
    ) -> None:
        """Draw the patches ``ranges`` = [(first patch, patches), ...] of ``batch`` as tubes.

        Parameters
        ----------
        batch : CurveBatch
            Synced with the curves (their records give each tube's colour and width).
        mvp : (4, 4) array
            Scene to clip space (float64), folded with each curve's origin by the batch.
        viewport : (width, height)
        tube_scale : float
            Tube radius (scene units) per pixel of stroke width.
        background : RGB
            What the depth fade moves the colour toward.
        depth_fade : (strength, depth_near, depth_far), optional
            :attr:`viewer.layers.Layer.depth_fade`.
        """
        if not ranges:
            return
        batch.set_view(mvp)
        self._set("curve_records", _RECORDS_UNIT)
        self._set("viewport_size", (float(viewport[0]), float(viewport[1])))
        self._set("tolerance_px", self.tolerance_px)
        self._set("fixed_level", 0)
        # NB: never culled: the control stage's reach is the stroke's, not the tube's.
        self._set("cull_margin_px", 1e30)
        self._set("patch_base", 0)
        self._set("tube_scale", float(tube_scale))
        self._set("background", tuple(float(c) for c in background[:3]))
        self._set("depth_fade", tuple(float(v) for v in (depth_fade or (0.0, 0.0, 0.0))))
        ctx = self.ctx
        vao = batch.vertex_array(self.program)
        batch.records.use(_RECORDS_UNIT)
        ctx.patch_vertices = 4
        ctx.enable(moderngl.DEPTH_TEST)
        ctx.depth_func = "<"
        ctx.disable(moderngl.BLEND)
        try:
            for first_patch, patches in ranges:
                for first in range(first_patch, first_patch + patches, _CHUNK_PATCHES):
                    count = min(_CHUNK_PATCHES, first_patch + patches - first)
                    vao.render(moderngl.PATCHES, vertices=4 * count, first=4 * first)
        finally:
            ctx.disable(moderngl.DEPTH_TEST)
            ctx.enable(moderngl.BLEND)
            ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA

    def release(self) -> None:
        """Free the program."""
        self.program.release()
