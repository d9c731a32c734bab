"""The natural cubic spline's tridiagonal solve, vectorized with numpy.

With one unit of parameter per segment, C² continuity at the interior keys gives the
constant-coefficient system ``D[k-1] + 4 D[k] + D[k+1] = 3 (p[k+1] − p[k-1])`` for the
tangents ``D``; the ends add one row each (natural, clamped) or wrap (periodic).

Thomas' algorithm would be a Python loop over the keys. Instead the constant interior
operator is factored, ``T = (1/μ)(I + μL)(I + μU)`` with ``μ = 2 − √3`` and ``L``, ``U``
the down- and up-shifts, so ``T⁻¹`` is two first-order recurrences with factor ``−μ``.
Because ``μ³² ≈ 5e-19``, each recurrence equals a 32-tap filter to float64 rounding, and a
filter over blocks of 32 samples is one small matrix product plus the state carried in from
the neighbouring block: the whole solve is a few BLAS calls over all keys and coordinates
at once, O(n). The end rows are met exactly by
adding multiples of the two homogeneous solutions ``(−μ)^k`` and ``(−μ)^(n−1−k)``;
periodic systems are solved on a periodically padded sequence.
"""

from __future__ import annotations

import numpy as np

#: The decay factor of the interior operator's inverse: the root of z² − 4z + 1 below 1.
MU = 2.0 - np.sqrt(3.0)
#: Filter length: the first dropped weight, μ³², is below float64 rounding.
_TAPS = 32
_WEIGHTS = (-MU) ** np.arange(2 * _TAPS)
_LAG = np.arange(_TAPS)[:, None] - np.arange(_TAPS)[None, :]  # row − column inside a block
#: (block, block) weights of a sample on the samples of its own block, from zero state.
_WITHIN = np.where(_LAG >= 0, _WEIGHTS[np.clip(_LAG, 0, None)], 0.0)
#: The forward recurrence's product, μ included.
_FORWARD = MU * _WITHIN.T
#: How a recurrence's state at the end of one block reaches each sample of the next.
_CARRY_IN = _WEIGHTS[1 : _TAPS + 1].copy()


def _blocks(values: np.ndarray) -> tuple[np.ndarray, int]:
    """(k, m) → (k, blocks + 2, 32): zero-padded, with one spare zero block on either side."""
    k, m = values.shape
    count = -(-m // _TAPS)
    padded = np.zeros((k, (count + 2) * _TAPS))
    padded[:, _TAPS : _TAPS + m] = values
    return padded.reshape(k, count + 2, _TAPS), m


def _decay_inverse(values: np.ndarray) -> np.ndarray:
    """``(I + μU)⁻¹ μ (I + μL)⁻¹`` applied to each row of a (k, m) array: ``F⁻¹``.

    ``F`` is the interior operator except that its first diagonal entry is ``1/μ``; both
    recurrences start from zero state. Returns (k, m).
    """
    padded, m = _blocks(values)
    k, count = padded.shape[0], padded.shape[1] - 2
    # All blocks of all rows as one (blocks, 32) matrix: the spare zero block at either end
    # of each row keeps the one-block carries below from leaking between rows. NB: two
    # buffers take turns (input, product, carry scratch): fresh memory costs page faults.
    first = padded.reshape(-1, _TAPS)
    second = np.empty_like(first)
    # Forward recurrence z_i = μ v_i − μ z_{i−1}: each block from zero state (one product),
    # then the state carried in from the previous block's last sample. NB: that sample is
    # taken before its own carry, which would add only μ³² of it.
    np.matmul(first, _FORWARD, out=second)
    np.multiply(second[:-1, -1:], _CARRY_IN, out=first[1:])
    second[1:] += first[1:]
    rows = second.reshape(k, -1)
    rows[:, :_TAPS] = 0.0
    rows[:, _TAPS + m :] = 0.0  # the system ends at m: zero state past it
    # Backward recurrence x_i = z_i − μ x_{i+1}, likewise from the block after.
    np.matmul(second, _WITHIN, out=first)
    np.multiply(first[1:, :1], _CARRY_IN[::-1], out=second[:-1])
    first[:-1] += second[:-1]
    return first.reshape(k, (count + 2) * _TAPS)[:, _TAPS : _TAPS + m]


def _edge_decay(count: int) -> np.ndarray:
    """(−μ)^i for i < count, exactly zero past the filter's reach (no underflow)."""
    decay = np.zeros(count)
    reach = min(count, 2 * _TAPS)
    decay[:reach] = _WEIGHTS[:reach]
    return decay


def natural_spline_tangents(
    points: np.ndarray,
    *,
    closed: bool = False,
    start_tangent: np.ndarray | None = None,
    end_tangent: np.ndarray | None = None,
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

    Returns
    -------
    (n, dim) array

    Examples
    --------
    >>> natural_spline_tangents(np.array([[0.0], [1.0], [2.0]]))
    array([[1.],
           [1.],
           [1.]])
    """
    n = len(points)
    if closed:
        rhs = 3.0 * (np.roll(points, -1, axis=0) - np.roll(points, 1, axis=0))
        # The periodic solution is the bi-infinite one for the periodically repeated
        # right-hand side; 2·32 samples of padding put the padding's own ends past reach.
        pad = 2 * _TAPS
        extended = rhs[np.arange(-pad, n + pad) % n]
        return _decay_inverse(extended.T)[:, pad : pad + n].T.copy()

    rhs = np.empty_like(points)
    rhs[1:-1] = 3.0 * (points[2:] - points[:-2])
    # End rows as (coefficient on the end key, coefficient on its neighbour).
    if start_tangent is None:
        first_row = (2.0, 1.0)
        rhs[0] = 3.0 * (points[1] - points[0])
    else:
        first_row = (1.0, 0.0)
        rhs[0] = start_tangent
    if end_tangent is None:
        last_row = (2.0, 1.0)
        rhs[-1] = 3.0 * (points[-1] - points[-2])
    else:
        last_row = (1.0, 0.0)
        rhs[-1] = end_tangent

    # Any solution of the interior rows, then the two homogeneous solutions that decay from
    # either end, mixed so that the first and last rows hold too.
    particular = _decay_inverse(rhs.T).T
    from_start = _edge_decay(n)
    from_end = from_start[::-1]

    def end_rows(x: np.ndarray) -> np.ndarray:
        first = first_row[0] * x[0] + first_row[1] * x[1]
        last = last_row[0] * x[-1] + last_row[1] * x[-2]
        return np.stack([first, last])

    system = np.stack([end_rows(from_start), end_rows(from_end)], axis=1)  # (2, 2)
    residual = np.stack([rhs[0], rhs[-1]]) - end_rows(particular)  # (2, dim)
    weights = np.linalg.solve(system, residual)  # (2, dim)
    reach = min(n, 2 * _TAPS)
    tangents = particular
    tangents[:reach] += from_start[:reach, None] * weights[0]
    tangents[n - reach :] += from_end[n - reach :, None] * weights[1]
    return tangents
