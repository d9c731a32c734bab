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

Runs are captured in chunks of :data:`CHUNK_PATCHES` patches, each on the second frame
that draws it unchanged (:meth:`PieceBuffer.draw_run`): a chunk that changes every frame —
the one holding a dragged key — is drawn directly and pays nothing for a capture it would
never reuse, while the rest of its curve (and every other curve) comes from the capture.

moderngl's ``VertexArray.transform()`` refuses ``PATCHES``, and GL refuses
``glUseProgram`` (which moderngl's render calls) while transform feedback is active; so
:meth:`PieceBuffer.capture` binds the buffer range, begins and ends transform feedback and
draws through the GL library itself (glvnd's ``libOpenGL``, which dispatches to the current
context whether EGL or GLX made it).

Example
-------
>>> pieces = PieceBuffer(ctx)                                          # doctest: +SKIP
>>> pieces.draw_run((0, 12), batch.patch_stamps, settings, capture=(program, vao),
...                 quads=quad_program, direct=(draw_program, draw_directly),
...                 prepare=set_its_uniforms)                          # doctest: +SKIP
"""

from __future__ import annotations

import ctypes
from collections.abc import Callable, Hashable
from typing import Any

import moderngl
import numpy as np

__all__ = ["CAPTURED", "CHUNK_PATCHES", "PIECE_BYTES", "PieceBuffer", "gl_library"]

#: line.geom's outputs captured per vertex, interleaved in this order, with their float
#: counts: the NDC position and line.frag's flat inputs (g_curve for the stroke layers).
CAPTURED = ("gl_Position", "g_start", "g_end", "g_along", "g_color", "g_width", "g_dash",
            "g_curve")
_COMPONENTS = (4, 2, 2, 1, 4, 1, 2, 1)
VERTEX_FLOATS = sum(_COMPONENTS)
#: A piece is two captured triangles.
PIECE_BYTES = 6 * VERTEX_FLOATS * 4
#: Captures stop at this many pieces per batch (214 MB: a 10⁵-key curve takes 57 MB); the
#: chunks beyond are drawn through the tessellation stages every frame, as before capture.
MAX_PIECES = 1 << 19
_DRAW_PIECES = 128
#: Patches captured (and invalidated) together: a moved key re-tessellates this many.
CHUNK_PATCHES = 256

_GL_TRANSFORM_FEEDBACK_BUFFER = 0x8C8E
_GL_TRIANGLES = 0x0004
_GL_PATCHES = 0x000E
_GL_UNSIGNED_INT = 0x1405
_GL_RASTERIZER_DISCARD = 0x8C89
_gl: Any = None


def gl_library() -> Any:
    """The GL library, for the calls moderngl does not make (loaded once); None where
    there is none to load, and then nothing is captured: runs are drawn directly."""
    global _gl
    if _gl is None:
        _gl = False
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
    return _gl or None


class _RunTable:
    """Per chunk of a run's patches: the stamp its capture was made at (-1: none), where
    its pieces are, and the stamp it had when last drawn."""

    def __init__(self, chunks: int) -> None:
        self.captured = np.full(chunks, -1, dtype=np.int64)
        self.first = np.zeros(chunks, dtype=np.int64)
        self.count = np.zeros(chunks, dtype=np.int64)
        self.seen = np.full(chunks, -1, dtype=np.int64)
        self.drawn = True          # since the last end_frame()


class PieceBuffer:
    """The captured stroke quads of one batch, chunk by chunk of each stroke run.

    A run's patches are taken :data:`CHUNK_PATCHES` at a time. A chunk whose patches'
    stamps (``CurveBatch.patch_stamps``) and settings are those of the frame before is
    captured (then redrawn from the capture while they stay so); a chunk that changed
    since is drawn through the tessellation stages. So a dragged key re-tessellates its
    own chunk only.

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
        self.used = 0              # pieces written (live or superseded)
        self.superseded = 0        # of those, pieces no capture points to any more
        self.captures = 0
        self._tables: dict[Hashable, _RunTable] = {}
        self._query = ctx.query(primitives=True)
        self._vaos: dict[int, moderngl.VertexArray] = {}
        self._bound: dict[int, int] = {}   # vertex array -> the buffer generation it reads
        self._generation = 0               # buffers made so far
        # NB: made now, so the number of GL objects stays the same whether a frame
        # captures or not (a grown buffer replaces this one).
        self._reserve(1024)

    @property
    def live(self) -> int:
        """Pieces a capture still points to."""
        return self.used - self.superseded

    def end_frame(self) -> None:
        """Forget the runs no draw asked for since the last call (a new scene, curves
        regrouped into other runs): their pieces become space to reclaim."""
        for key in [key for key, table in self._tables.items() if not table.drawn]:
            table = self._tables.pop(key)
            self.superseded += int(table.count[table.captured >= 0].sum())
        for table in self._tables.values():
            table.drawn = False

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
        self._generation += 1

    def draw_run(
        self,
        patches: tuple[int, int],
        stamps: np.ndarray,
        settings: Hashable,
        *,
        capture: tuple[moderngl.Program, moderngl.VertexArray],
        quads: moderngl.Program,
        direct: tuple[moderngl.Program, Callable[[int, int], None]],
        prepare: Callable[[moderngl.Program], None],
    ) -> None:
        """Draw the patches ``(first, count)`` of a run: chunks captured and unchanged from
        their quads, chunks unchanged since the frame before captured now, the others by
        ``direct = (program, draw)``, ``draw(first, count)`` (the tessellation stages).

        ``stamps`` are the batch's patch stamps; ``settings`` everything else the quads
        depend on (viewport, tolerance, line-stage uniforms). ``capture`` is the capturing
        program (textures set, ``patch_vertices`` 4) with its indexed patch vertex array;
        ``quads`` the program that redraws them. ``prepare(program)`` sets a program's
        uniforms; it is called for the programs this run uses, before they are.

        NB: the chunks' pieces are drawn in another order than the tessellation's; the
        stroke passes blend with MAX, MIN or a depth test, where order does not matter.
        """
        first, count = patches
        if count <= 0:
            return
        starts = np.arange(first, first + count, CHUNK_PATCHES)
        sizes = np.minimum(CHUNK_PATCHES, first + count - starts)
        chunk_stamps = np.maximum.reduceat(stamps[first:first + count], starts - first)
        key = (settings, first, count)
        table = self._tables.get(key)
        if table is None:
            table = self._tables[key] = _RunTable(len(starts))
        table.drawn = True
        valid = table.captured == chunk_stamps
        stable = ~valid & (table.seen == chunk_stamps)
        table.seen[:] = chunk_stamps
        if stable.any() and self.superseded > self.used // 2 + 4096:
            # Mostly superseded pieces: start the buffer again, this run's unchanged
            # chunks first (the other runs' are captured again as they are drawn).
            self._compact()
            stable |= valid
            valid[:] = False
            table = self._tables[key] = _RunTable(len(starts))
            table.seen[:] = chunk_stamps
        if gl_library() is None:
            stable[:] = False
        if stable.any():
            prepare(capture[0])
        for chunk in np.flatnonzero(stable):
            if self.used >= MAX_PIECES:
                break
            if table.captured[chunk] >= 0:
                self.superseded += int(table.count[chunk])   # its earlier capture
            table.first[chunk], table.count[chunk] = self._capture(
                *capture, int(starts[chunk]), int(sizes[chunk]))
            table.captured[chunk] = chunk_stamps[chunk]
            valid[chunk] = True
        if valid.any():
            prepare(quads)
            self._draw_pieces(quads, table.first[valid], table.count[valid])
        # The rest through the tessellation stages, consecutive chunks in one draw.
        rest = np.flatnonzero(~valid)
        if rest.size:
            prepare(direct[0])
            breaks = np.flatnonzero(np.diff(rest) > 1) + 1
            for group in np.split(rest, breaks):
                start = int(starts[group[0]])
                direct[1](start, int(starts[group[-1]] + sizes[group[-1]]) - start)

    def _compact(self) -> None:
        """Drop every capture (superseded pieces outnumber half of those written): chunks
        are captured again as they are drawn unchanged."""
        self._tables.clear()
        self.used = self.superseded = 0

    def _capture(self, program: moderngl.Program, vao: moderngl.VertexArray, start: int,
                 count: int) -> tuple[int, int]:
        """Capture patches ``start .. start + count`` after the pieces already captured;
        return ``(first piece, pieces)``."""

        def draw() -> None:
            gl = gl_library()
            gl.glBindVertexArray(vao.glo)
            gl.glDrawElements(_GL_PATCHES, 4 * count, _GL_UNSIGNED_INT,
                              ctypes.c_void_p(16 * start))
            gl.glBindVertexArray(0)

        first = self.used
        self._reserve(first + 1024)   # room for a start; a bigger chunk grows it below
        pieces = self._capture_into(program, draw, first)
        if pieces > self.capacity - first:
            # Transform feedback stopped at the end of the buffer: grow and capture again.
            self._reserve(first + pieces + pieces // 4)
            pieces = self._capture_into(program, draw, first)
        self.used = first + pieces
        return first, pieces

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

    def _draw_pieces(self, program: moderngl.Program, firsts: np.ndarray,
                     counts: np.ndarray) -> None:
        """Draw the captured pieces ``firsts[i] .. firsts[i] + counts[i]`` with ``program``
        (quad.vert -> line.frag), in one call."""
        keep = counts > 0
        firsts, counts = firsts[keep], counts[keep]
        if not len(firsts):
            return
        vao = self.vertex_array(program)
        if self._bound.get(vao.glo) != self._generation:
            # NB: bound again whenever the buffer was replaced by a bigger one (counted,
            # not told by its GL name: a name is reused once the old buffer is freed).
            offset = 0
            for location, components in enumerate(_COMPONENTS):
                vao.bind(location, "f", self.buffer, f"{components}f", offset=offset,
                         stride=VERTEX_FLOATS * 4)
                offset += 4 * components
            self._bound[vao.glo] = self._generation
        # NB: as many draws of at most _DRAW_PIECES pieces, in one call. llvmpipe's
        # clipper, once any triangle of a draw crosses the viewport's edge, resets a mark
        # on every vertex of that draw each time its vertex queue fills: one draw of the
        # 10⁶ vertices of 1000 curves spanning the view took 1.5× the time of drawing them
        # through the tessellation stages again (benchmarks/bench_peers.py, "spanning").
        parts = -(-counts // _DRAW_PIECES)
        owner = np.repeat(np.arange(len(firsts)), parts)
        within = np.arange(len(owner)) - np.repeat(np.cumsum(parts) - parts, parts)
        starts = firsts[owner] + within * _DRAW_PIECES
        sizes = np.minimum(_DRAW_PIECES, firsts[owner] + counts[owner] - starts)
        starts = (6 * starts).astype(np.int32)
        sizes = (6 * sizes).astype(np.int32)
        gl = gl_library()
        gl.glUseProgram(program.glo)
        gl.glBindVertexArray(vao.glo)
        gl.glMultiDrawArrays(_GL_TRIANGLES, starts.ctypes.data, sizes.ctypes.data, len(starts))
        gl.glBindVertexArray(0)

    def vertex_array(self, program: moderngl.Program) -> moderngl.VertexArray:
        """The vertex array for ``program`` (cached; its buffers are bound when drawing)."""
        vao = self._vaos.get(program.glo)
        if vao is None:
            vao = self._vaos[program.glo] = self.ctx.vertex_array(program, [])
        return vao

    def release(self) -> None:
        """Free the GL objects (idempotent)."""
        for vao in self._vaos.values():
            vao.release()
        self._vaos.clear()
        self._bound.clear()
        if self.buffer is not None:
            self.buffer.release()
            self.buffer = None
        self.capacity = self.used = self.superseded = 0
        self._tables.clear()
