"""Stroke quads of GPU curves, captured once and redrawn without tessellating again.

A frame draws a stroke run of curves through the tessellation stages and ``line.geom``,
which turns every line piece into its capsule quad. When the batch (keys, records, view),
the viewport and the line stage's settings are those of the frame before, the quads are
the same: :class:`PieceBuffer` captures them with transform feedback (two triangles per
piece, each vertex with line.geom's outputs, :data:`CAPTURED`) and later frames draw them
straight from that buffer through ``shaders/quad.vert``, a pass-through, into the same
``line.frag``. On llvmpipe the tessellation and geometry stages run on one core before
the raster: they were 57 of the 66 ms of a 10⁴-key curve's frame before the raster
(benchmarks/bench_peers.py).

A run is captured on the second frame that draws it unchanged (:meth:`PieceBuffer.wanted`):
a run that changes every frame — a key being dragged — is drawn directly, and pays nothing
for a capture it would never reuse.

moderngl's ``VertexArray.transform()`` refuses ``PATCHES``, and GL refuses
``glUseProgram`` (which moderngl's render calls) while transform feedback is active; so
:meth:`PieceBuffer.capture` binds the buffer range, begins and ends transform feedback and
draws through the GL library itself (glvnd's ``libOpenGL``, which dispatches to the current
context whether EGL or GLX made it).

Example
-------
>>> pieces = PieceBuffer(ctx)                                          # doctest: +SKIP
>>> first, count = pieces.capture(program, vao, (0, 12), version, settings)   # doctest: +SKIP
>>> pieces.draw(quad_program, first, count)                            # doctest: +SKIP
"""

from __future__ import annotations

import ctypes
from collections.abc import Callable, Hashable
from typing import Any

import moderngl
import numpy as np

__all__ = ["CAPTURED", "PIECE_BYTES", "PieceBuffer", "gl_library"]

#: line.geom's outputs captured per vertex, interleaved in this order, with their float
#: counts: the NDC position and line.frag's flat inputs.
CAPTURED = ("gl_Position", "g_start", "g_end", "g_along", "g_color", "g_width", "g_dash")
_COMPONENTS = (4, 2, 2, 1, 4, 1, 2)
VERTEX_FLOATS = sum(_COMPONENTS)
#: A piece is two captured triangles.
PIECE_BYTES = 6 * VERTEX_FLOATS * 4
#: Captures stop at this many pieces per batch (385 MB); beyond it runs are drawn directly.
MAX_PIECES = 1 << 20
_DRAW_PIECES = 128

_GL_TRANSFORM_FEEDBACK_BUFFER = 0x8C8E
_GL_TRIANGLES = 0x0004
_GL_PATCHES = 0x000E
_GL_UNSIGNED_INT = 0x1405
_GL_RASTERIZER_DISCARD = 0x8C89
_gl: Any = None


def gl_library() -> Any:
    """The GL library, for the calls moderngl does not make (loaded once).

    Raises
    ------
    RuntimeError
        No GL library to load (it names the ones tried).
    """
    global _gl
    if _gl is None:
        for name in ("libOpenGL.so.0", "libGL.so.1"):
            try:
                library = ctypes.CDLL(name)
            except OSError:
                continue
            library.glBindBufferRange.argtypes = [ctypes.c_uint, ctypes.c_uint, ctypes.c_uint,
                                                  ctypes.c_ssize_t, ctypes.c_ssize_t]
            library.glBindBufferBase.argtypes = [ctypes.c_uint, ctypes.c_uint, ctypes.c_uint]
            library.glBeginTransformFeedback.argtypes = [ctypes.c_uint]
            library.glUseProgram.argtypes = [ctypes.c_uint]
            library.glBindVertexArray.argtypes = [ctypes.c_uint]
            library.glDrawElements.argtypes = [ctypes.c_uint, ctypes.c_int, ctypes.c_uint,
                                               ctypes.c_void_p]
            library.glMultiDrawArrays.argtypes = [ctypes.c_uint, ctypes.c_void_p,
                                                  ctypes.c_void_p, ctypes.c_int]
            _gl = library
            break
        else:
            raise RuntimeError("transform feedback: no GL library to call (tried "
                               "libOpenGL.so.0 and libGL.so.1)")
    return _gl


class PieceBuffer:
    """The captured stroke quads of one batch's runs, for one key (view, settings, ...).

    Parameters
    ----------
    ctx : moderngl.Context

    Attributes
    ----------
    captures : int
        Capture passes so far (tests count them).
    """

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        self.capacity = 0          # pieces the buffer holds
        self.buffer: moderngl.Buffer | None = None
        self.used = 0              # pieces written for the current version
        self.captures = 0
        self._version: Hashable = None
        self._runs: dict[Hashable, tuple[int, int]] = {}
        self._seen: set[Hashable] = set()
        self._query = ctx.query(primitives=True)
        self._vaos: dict[int, moderngl.VertexArray] = {}
        # NB: made now, so the number of GL objects stays the same whether a frame
        # captures or not (a grown buffer replaces this one).
        self._reserve(1024)

    def _for_version(self, version: Hashable) -> None:
        if version != self._version:
            self._version, self._runs, self._seen, self.used = version, {}, set(), 0

    def wanted(self, version: Hashable, settings: Hashable, patches: tuple[int, int]) -> bool:
        """Whether to draw ``patches`` from a capture: captured already, or drawn before
        with the same batch ``version`` and ``settings`` (so likely to be drawn again).

        ``version`` is the batch's contents (keys, records with the view folded in);
        ``settings`` everything else the quads depend on (viewport, tolerance, line-stage
        uniforms). A new version drops every capture.
        """
        self._for_version(version)
        key = (settings, patches)
        if key in self._runs:
            return True
        if key in self._seen:
            return self.used < MAX_PIECES
        self._seen.add(key)
        return False

    def _reserve(self, pieces: int) -> None:
        """Room for ``pieces``, keeping what is captured (copied into the bigger buffer)."""
        if pieces <= self.capacity:
            return
        capacity = max(pieces, 2 * self.capacity, 1024)
        grown = self.ctx.buffer(reserve=capacity * PIECE_BYTES)
        if self.buffer is not None:
            if self.used:
                self.ctx.copy_buffer(grown, self.buffer, size=self.used * PIECE_BYTES)
            self.buffer.release()
        self.buffer, self.capacity = grown, capacity

    def capture(
        self,
        program: moderngl.Program,
        vao: moderngl.VertexArray,
        patches: tuple[int, int],
        version: Hashable,
        settings: Hashable,
        chunk: int = 1 << 16,
    ) -> tuple[int, int]:
        """``(first piece, count)`` of the patches ``(first, count)``, captured now unless
        they already are for ``version`` and ``settings`` (as :meth:`wanted`).

        ``program`` is the curve stages with line.geom and :data:`CAPTURED` as varyings,
        its uniforms and textures set; ``vao`` its indexed patch vertex array (4 indices a
        patch; ``patch_vertices`` set).
        """
        self._for_version(version)
        key = (settings, patches)
        found = self._runs.get(key)
        if found is not None:
            return found

        def draw() -> None:
            gl = gl_library()
            gl.glBindVertexArray(vao.glo)
            start, total = patches
            for offset in range(0, total, chunk):
                count = min(chunk, total - offset)
                gl.glDrawElements(_GL_PATCHES, 4 * count, _GL_UNSIGNED_INT,
                                  ctypes.c_void_p(16 * (start + offset)))
            gl.glBindVertexArray(0)

        first = self.used
        self._reserve(first + 1024)   # room for a start; a bigger run grows it below
        count = self._capture_into(program, draw, first)
        if count > self.capacity - first:
            # Transform feedback stopped at the end of the buffer: grow and capture again.
            self._reserve(first + count + count // 4)
            count = self._capture_into(program, draw, first)
        self.used = first + count
        self._runs[key] = (first, count)
        return first, count

    def _capture_into(self, program: moderngl.Program, draw: Callable[[], None],
                      first: int) -> int:
        """Capture from piece ``first`` to the end of the buffer; return the pieces made."""
        gl, ctx = gl_library(), self.ctx
        assert self.buffer is not None
        ctx.enable_direct(_GL_RASTERIZER_DISCARD)
        gl.glBindBufferRange(_GL_TRANSFORM_FEEDBACK_BUFFER, 0, self.buffer.glo,
                             first * PIECE_BYTES, (self.capacity - first) * PIECE_BYTES)
        # NB: transform feedback begins with its program bound, and nothing may bind
        # another (or the same) until it ends: hence the raw draws.
        gl.glUseProgram(program.glo)
        try:
            with self._query:
                gl.glBeginTransformFeedback(_GL_TRIANGLES)
                try:
                    draw()
                finally:
                    gl.glEndTransformFeedback()
        finally:
            gl.glBindBufferBase(_GL_TRANSFORM_FEEDBACK_BUFFER, 0, 0)
            ctx.disable_direct(_GL_RASTERIZER_DISCARD)
        self.captures += 1
        return int(self._query.primitives) // 2   # two triangles a piece

    def draw(self, program: moderngl.Program, first: int, count: int) -> None:
        """Draw the captured pieces ``first .. first + count`` with ``program``
        (quad.vert -> line.frag)."""
        if count <= 0:
            return
        vao = self.vertex_array(program)
        # NB: rebound every draw: the buffer may have grown since.
        offset = 0
        for location, components in enumerate(_COMPONENTS):
            vao.bind(location, "f", self.buffer, f"{components}f", offset=offset,
                     stride=VERTEX_FLOATS * 4)
            offset += 4 * components
        # NB: as many draws of at most _DRAW_PIECES pieces, in one call. llvmpipe's
        # clipper, once any triangle of a draw crosses the viewport's edge, resets a mark
        # on every vertex of that draw each time its vertex queue fills: one draw of the
        # 10⁶ vertices of 1000 curves spanning the view took 1.5× the time of drawing them
        # through the tessellation stages again (benchmarks/bench_peers.py, "spanning").
        step = _DRAW_PIECES
        starts = np.arange(first, first + count, step, dtype=np.int32)
        counts = np.minimum(step, first + count - starts).astype(np.int32)
        starts *= 6
        counts *= 6
        gl = gl_library()
        gl.glUseProgram(program.glo)
        gl.glBindVertexArray(vao.glo)
        gl.glMultiDrawArrays(_GL_TRIANGLES, starts.ctypes.data, counts.ctypes.data, len(starts))
        gl.glBindVertexArray(0)

    def vertex_array(self, program: moderngl.Program) -> moderngl.VertexArray:
        """The vertex array for ``program`` (cached; its buffers are bound when drawing)."""
        vao = self._vaos.get(program.glo)
        if vao is None:
            vao = self._vaos[program.glo] = self.ctx.vertex_array(program, [])
        return vao

    def read(self, first: int, count: int) -> np.ndarray:
        """Captured pieces as float32 ``(count, 6, 16)``: per vertex, :data:`CAPTURED`
        (for tests)."""
        assert self.buffer is not None
        data = self.buffer.read(size=count * PIECE_BYTES, offset=first * PIECE_BYTES)
        return np.frombuffer(data, dtype=np.float32).reshape(count, 6, VERTEX_FLOATS)

    def release(self) -> None:
        """Free the GL objects (idempotent)."""
        for vao in self._vaos.values():
            vao.release()
        self._vaos.clear()
        if self.buffer is not None:
            self.buffer.release()
            self.buffer = None
        self.capacity = self.used = 0
        self._version, self._runs, self._seen = None, {}, set()
