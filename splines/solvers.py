"""Linear algebra of the reference: the natural spline's tridiagonal solve, and small products.

With one unit of parameter per segment, C² continuity at the interior keys gives the
constant-coefficient system ``D[k-1] + 4 D[k] + D[k+1] = 3 (p[k+1] − p[k-1])`` for the
tangents ``D``; the ends add one row each (natural, clamped) or wrap (periodic).

Thomas' algorithm would be a Python loop over the keys. Instead the solve uses the inverse
of the bi-infinite operator ``[1 4 1]``, the Toeplitz matrix ``g[i − j]`` with
``g[k] = (−μ)^|k| / √12`` and ``μ = 2 − √3``. Because ``μ³³ ≈ 1e-19`` is below float64
rounding, the inverse is banded: cut into blocks of 32 samples, block ``b`` of the
solution is ``A₀ v_b`` plus one contribution from each neighbouring block, and those are
rank one (a single exponential), so a block's whole input fits in 34 numbers: its own 32
and one summary of each neighbour. The solve is then O(n): one small product over all
blocks for the summaries, and one ``(dim, 34) @ (34, 32)`` product per block, every
coordinate at once, reading and writing the keys' own ``(n, dim)`` layout. The end rows
are met exactly by adding multiples of the two homogeneous solutions ``(−μ)^k`` and
``(−μ)^(n−1−k)``; periodic systems are solved on a periodically padded sequence. Curves
of up to 256 keys take one product with the dense inverse of their whole system instead,
computed once per size and end condition.

The products run through :func:`small_products`, which hands BLAS row blocks small enough
that it stays on one thread: on a machine whose other cores are busy, a threaded BLAS
waits for its slowest thread (issue 12 measured 4× slower sampling with one busy core).
"""

from __future__ import annotations

import threading
from functools import lru_cache
from math import prod

import numpy as np

#: The decay factor of the interior operator's inverse: the root of z² − 4z + 1 below 1.
MU = 2.0 - np.sqrt(3.0)
#: Block length: the first weight left out, μ³³, is below float64 rounding.
_TAPS = 32
_DECAY = (-MU) ** np.arange(2 * _TAPS + 1)
_LAG = np.abs(np.arange(_TAPS)[:, None] - np.arange(_TAPS)[None, :])
#: The block's own weights, then the weights of its two neighbour summaries (rows 32, 33),
#: all times 3 for the ``3 (p[k+1] − p[k-1])`` of the right-hand side.
_BANDED = np.vstack([_DECAY[_LAG], _DECAY[None, :_TAPS], _DECAY[None, _TAPS:0:-1]]) * (
    3.0 / np.sqrt(12.0)
)
#: Summaries a block hands its neighbours: column 0 to the next block, column 1 to the
#: previous one (the neighbour's weights factored out of the rank-one blocks).
_SUMMARIES = np.stack([_DECAY[_TAPS:0:-1], _DECAY[:_TAPS]], axis=1)

#: Multiply-adds per BLAS call, at most. NB: OpenBLAS goes multi-threaded above 2¹⁸
#: multiply-adds per call (65536 × its GEMM_MULTITHREAD_THRESHOLD of 4); half of that
#: leaves a margin, and products this small run in its small-matrix kernels, which were
#: faster here than one big single-threaded call (2.2 against 4.1 ms for 10⁵ × 16 in 3D).
_PRODUCT_SIZE = 1 << 17


def rows_per_product(k: int, n: int) -> int:
    """Rows per BLAS call for ``(rows, k) @ (k, n)`` products: 8 to 128, under the limit.

    Examples
    --------
    >>> rows_per_product(12, 48), rows_per_product(12, 192)
    (128, 56)
    """
    return max(8, min(128, _PRODUCT_SIZE // (k * n)))


#: Scratch buffers kept between calls, in bytes: smaller ones come from malloc's free lists
#: without page faults (and cheaper than the lookup), bigger ones are allocated afresh.
_SCRATCH_FLOOR = 64 << 10
_SCRATCH_LIMIT = 32 << 20
_scratch_buffers = threading.local()


def scratch(name: str, shape: tuple[int, ...], dtype: type = np.float64) -> np.ndarray:
    """A buffer for temporaries, kept per thread and reused by the next call with ``name``.

    NB: fresh memory costs a page fault per 4 KiB on first touch, and glibc hands large
    freed blocks back to the kernel, so a 10⁵-key solve spent a third of its time in page
    faults on its two scratch arrays. The contents are whatever the last user left. What is
    kept is the largest buffer each name has needed, at most 32 MiB apiece (the solve of a
    10⁶-key curve keeps about 50 MB per thread; smaller curves proportionally less).

    Examples
    --------
    >>> scratch("doc", (2, 3)).shape
    (2, 3)
    """
    size = prod(shape)
    nbytes = size * np.dtype(dtype).itemsize
    if nbytes < _SCRATCH_FLOOR or nbytes > _SCRATCH_LIMIT:
        return np.empty(shape, dtype)
    buffers = getattr(_scratch_buffers, "buffers", None)
    if buffers is None:
        buffers = _scratch_buffers.buffers = {}
    buffer = buffers.get(name)
    if buffer is None or buffer.nbytes < nbytes:
        buffer = buffers[name] = np.empty(nbytes, np.uint8)
    return buffer[:nbytes].view(dtype).reshape(shape)


def small_products(a: np.ndarray, b: np.ndarray, out: np.ndarray) -> np.ndarray:
    """``out[:] = a @ b`` as a batch of small products (:func:`rows_per_product` rows each).

    ``a`` is ``(m, k)``, ``b`` ``(k, n)``, ``out`` ``(m, n)``; any row strides, unit column
    strides (what BLAS takes without a copy). The batch is one call into numpy's matmul
    loop, so there is no Python loop over the rows; each product is small enough that
    BLAS runs it on the calling thread.

    Examples
    --------
    >>> a = np.arange(600.0).reshape(300, 2)
    >>> out = np.empty((300, 2))
    >>> bool(np.all(small_products(a, np.eye(2), out) == a))
    True
    """
    m = len(a)
    rows = rows_per_product(*b.shape)
    whole = m - m % rows
    if whole:
        batches = whole // rows
        np.matmul(
            a[:whole].reshape(batches, rows, a.shape[1]),
            b,
            out=out[:whole].reshape(batches, rows, out.shape[1]),
        )
    if whole < m:
        np.matmul(a[whole:], b, out=out[whole:])
    return out


@lru_cache(maxsize=4)
def _block_summaries(dim: int) -> np.ndarray:
    """``kron(_SUMMARIES, I_dim)``: one block of 32 keys, its coordinates interleaved as
    stored (a row of ``32·dim``), times it gives the block's two summaries per coordinate."""
    summaries = np.kron(_SUMMARIES, np.eye(dim))
    summaries.setflags(write=False)
    return summaries


def _banded_particular(sequence: np.ndarray, first_block: int, out: np.ndarray) -> np.ndarray:
    """``out[i] = (3 g * v)[32·first_block + i]``, the bi-infinite inverse convolved with the
    differences ``v_i = sequence[i + 1] − sequence[i − 1]`` (``1 ≤ i ≤ L − 2``, zero elsewhere).

    ``sequence`` is ``(L, dim)`` with contiguous rows, ``out`` ``(n, dim)`` (any strides; the
    fast path needs unit column stride). Work stays in the keys' own layout: block ``b`` is
    a ``(34, dim)`` slab, its 32 differences and then the summaries its neighbours hand it,
    so a block seen transposed (``(dim, 34)``, a column-major matrix BLAS takes as it is)
    times ``_BANDED`` is that block's solution, which BLAS writes, transposed again, straight
    into ``out``. NB: a row per coordinate and block (the previous layout) needs two strided
    copies, the differences read across the keys and the solutions written back: 1.2 ms
    against 0.92 ms for this solve of 10⁵ keys in 3D.
    """
    length, dim = sequence.shape
    blocks = -(-length // _TAPS)
    work = scratch("solve.work", (blocks, _TAPS + 2, dim))
    # The differences at indices 1 .. length - 2, straight into the slabs: the ragged first
    # block, whole blocks through a reshaped view, the ragged last one; zero everywhere else
    # (the scratch holds the last call's numbers).
    last = length - 2
    work[0, 0] = 0.0
    first = min(_TAPS - 1, last)
    np.subtract(sequence[2 : first + 2], sequence[:first], out=work[0, 1 : first + 1])
    full = (last + 1) // _TAPS  # blocks 1 .. full - 1 hold only indices 1 .. last
    if full > 1:
        np.subtract(
            sequence[_TAPS + 1 : full * _TAPS + 1].reshape(full - 1, _TAPS, dim),
            sequence[_TAPS - 1 : full * _TAPS - 1].reshape(full - 1, _TAPS, dim),
            out=work[1:full, :_TAPS],
        )
    tail = max(full, 1) * _TAPS  # first index not written yet
    if tail <= last:
        np.subtract(
            sequence[tail + 1 : last + 2],
            sequence[tail - 1 : last],
            out=work[tail // _TAPS, : last + 1 - tail],
        )
    past = last + 1
    work[past // _TAPS, past % _TAPS : _TAPS] = 0.0
    work[past // _TAPS + 1 :, :_TAPS] = 0.0
    # Each block's summaries (one product over all blocks), handed to its neighbours.
    summaries = scratch("solve.summaries", (blocks, 2 * dim))
    slabs = work.reshape(blocks, (_TAPS + 2) * dim)
    small_products(slabs[:, : _TAPS * dim], _block_summaries(dim), summaries)
    work[0, _TAPS] = work[-1, _TAPS + 1] = 0.0
    work[1:, _TAPS] = summaries[:-1, :dim]
    work[:-1, _TAPS + 1] = summaries[1:, dim:]
    # One (dim, 34) @ (34, 32) product per block, written into out as (dim, 32) blocks.
    n = len(out)
    whole = n // _TAPS
    used = work[first_block : first_block + whole].transpose(0, 2, 1)
    np.matmul(used, _BANDED, out=out[: whole * _TAPS].reshape(whole, _TAPS, dim).swapaxes(1, 2))
    if whole * _TAPS < n:
        rest = work[first_block + whole].T @ _BANDED[:, : n - whole * _TAPS]
        out[whole * _TAPS :] = rest.T
    return out


#: Up to this many keys the solve is one product with a cached dense inverse.
_DENSE_KEYS = 256


@lru_cache(maxsize=16)
def _dense_solution(
    n: int, closed: bool, clamped_start: bool, clamped_end: bool
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(B, a, b)`` with tangents ``D = B @ points + a ⊗ D₀ + b ⊗ D₁`` for n keys.

    ``B`` folds the right-hand side (``3 (p[k+1] − p[k-1])`` and the natural end rows)
    into the inverse of the whole system; ``a`` and ``b`` are its columns for clamped end
    tangents (zero when that end is natural).

    NB: a 100-key curve's banded solve is some forty small numpy calls; the same system
    solved once per size and kept is one (n, n) product per curve.
    """
    system = np.zeros((n, n))
    rhs = np.zeros((n, n))  # right-hand side as a matrix on the points
    index = np.arange(n)
    if closed:
        system[index, index] = 4.0
        system[index, (index - 1) % n] += 1.0
        system[index, (index + 1) % n] += 1.0
        rhs[index, (index + 1) % n] += 3.0
        rhs[index, (index - 1) % n] -= 3.0
    else:
        inner = index[1:-1]
        system[inner, inner] = 4.0
        system[inner, inner - 1] = 1.0
        system[inner, inner + 1] = 1.0
        rhs[inner, inner + 1] = 3.0
        rhs[inner, inner - 1] = -3.0
        if clamped_start:
            system[0, 0] = 1.0
        else:
            system[0, :2] = (2.0, 1.0)
            rhs[0, :2] = (-3.0, 3.0)
        if clamped_end:
            system[-1, -1] = 1.0
        else:
            system[-1, -2:] = (1.0, 2.0)
            rhs[-1, -2:] = (-3.0, 3.0)
    inverse = np.linalg.inv(system)
    start = inverse[:, 0].copy() if clamped_start else np.zeros(n)
    end = inverse[:, -1].copy() if clamped_end else np.zeros(n)
    product = inverse @ rhs
    for array in (product, start, end):
        array.setflags(write=False)
    return product, start, end


def _edge_decay(count: int) -> np.ndarray:
    """(−μ)^i for i < count, exactly zero past the filter's reach (no underflow)."""
    decay = np.zeros(count)
    reach = min(count, 2 * _TAPS)
    decay[:reach] = _DECAY[:reach]
    return decay


def natural_spline_tangents(
    points: np.ndarray,
    *,
    closed: bool = False,
    start_tangent: np.ndarray | None = None,
    end_tangent: np.ndarray | None = None,
    out: np.ndarray | None = None,
) -> np.ndarray:
    """Tangents ``D`` (per unit of the curve parameter) of the C² cubic spline through ``points``.

    Parameters
    ----------
    points : (n, dim) array, n ≥ 2 (≥ 3 when closed)
    closed : bool
        Periodic spline.
    start_tangent, end_tangent : (dim,) arrays or None
        Clamped end tangents; None means a natural end (``P'' = 0``, the row
        ``2 D[0] + D[1] = 3 (p[1] − p[0])``).
    out : (n, dim) float64 array, optional
        Where to write the tangents (any strides), e.g. a column block of a larger array.

    Returns
    -------
    (n, dim) array: ``out`` when given.

    Examples
    --------
    >>> natural_spline_tangents(np.array([[0.0], [1.0], [2.0]]))
    array([[1.],
           [1.],
           [1.]])
    """
    n, dim = points.shape
    tangents = np.empty((n, dim)) if out is None else out
    if n <= _DENSE_KEYS:
        product, start, end = _dense_solution(
            n, closed, start_tangent is not None, end_tangent is not None
        )
        np.matmul(product, points, out=tangents)
        if start_tangent is not None:
            tangents += np.multiply.outer(start, start_tangent)
        if end_tangent is not None:
            tangents += np.multiply.outer(end, end_tangent)
        return tangents
    if closed:
        return _periodic_tangents(points, tangents)
    return _open_tangents(points, start_tangent, end_tangent, tangents)


def _periodic_tangents(points: np.ndarray, tangents: np.ndarray) -> np.ndarray:
    """The closed curve's tangents into ``tangents`` (n, dim), for n above the dense size."""
    n = len(points)
    # The periodic solution is the bi-infinite one for the periodically repeated
    # right-hand side; 63 samples of padding put the padding's own ends past reach
    # (and key 0 at index 64, the start of a block).
    pad = 2 * _TAPS - 1
    if n > pad:
        # NB: slices, not a modular index array: a third of the time at 10⁵ keys.
        extended = np.concatenate([points[n - pad - 1 :], points, points[: pad + 1]])
    else:
        extended = points[np.arange(-pad - 1, n + pad + 1) % n]
    return _banded_particular(extended, (pad + 1) // _TAPS, tangents)


def _open_tangents(points: np.ndarray, start_tangent: np.ndarray | None,
                   end_tangent: np.ndarray | None, tangents: np.ndarray) -> np.ndarray:
    """The open curve's tangents into ``tangents`` (n, dim), for n above the dense size."""
    n = len(points)
    # A particular solution of the interior rows (any values at the two end rows), then
    # the two homogeneous solutions that decay from either end, mixed so that the first and
    # last rows hold too.
    _banded_particular(np.ascontiguousarray(points), 0, tangents)
    coordinates = points.T  # (dim, n) view
    particular = tangents.T  # (dim, n) view
    from_start = _edge_decay(n)
    from_end = from_start[::-1]

    # End rows as (coefficient on the end key, coefficient on its neighbour) and their
    # right-hand sides.
    if start_tangent is None:
        first_row = (2.0, 1.0)
        first_rhs = 3.0 * (coordinates[:, 1] - coordinates[:, 0])
    else:
        first_row = (1.0, 0.0)
        first_rhs = start_tangent
    if end_tangent is None:
        last_row = (2.0, 1.0)
        last_rhs = 3.0 * (coordinates[:, -1] - coordinates[:, -2])
    else:
        last_row = (1.0, 0.0)
        last_rhs = end_tangent

    def first(x: np.ndarray) -> np.ndarray:
        return first_row[0] * x[..., 0] + first_row[1] * x[..., 1]

    def last(x: np.ndarray) -> np.ndarray:
        return last_row[0] * x[..., -1] + last_row[1] * x[..., -2]

    # NB: the 2×2 system by Cramer's rule: np.linalg.solve costs more than the whole solve
    # of a 100-key curve.
    s00, s01 = first(from_start), first(from_end)
    s10, s11 = last(from_start), last(from_end)
    r0 = first_rhs - first(particular)
    r1 = last_rhs - last(particular)
    det = s00 * s11 - s01 * s10
    weight_start = (r0 * s11 - s01 * r1) / det
    weight_end = (s00 * r1 - s10 * r0) / det
    reach = min(n, 2 * _TAPS)
    tangents[:reach] += from_start[:reach, None] * weight_start
    tangents[n - reach :] += from_end[n - reach :, None] * weight_end
    return tangents
