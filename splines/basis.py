"""Basis matrices of the cubic kinds and their blending functions.

Every segment of every kind is ``P(u) = U · M · G`` with ``U = [u³ u² u 1]``,
``0 ≤ u ≤ 1``: ``M`` is one of the named matrices below and ``G`` the segment's
geometry (four control points, or two points and two tangents).

The columns of ``U · M`` are the blending functions: the weight each row of ``G``
gets at ``u``.

NB: the matrices are the textbook ones (Hearn & Baker's matrix form). The seed
transcription of the Hermite derivation garbles some indices; the values here are
the ones that satisfy ``P(0) = p_k, P(1) = p_k+1, P'(0) = Dp_k, P'(1) = Dp_k+1``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

#: Hermite basis ``M_H``; geometry ``[p_k, p_k+1, Dp_k, Dp_k+1]``.
HERMITE = np.array(
    [
        [2.0, -2.0, 1.0, 1.0],
        [-3.0, 3.0, -2.0, -1.0],
        [0.0, 0.0, 1.0, 0.0],
        [1.0, 0.0, 0.0, 0.0],
    ]
)

#: Cubic Bezier basis ``M_B``; geometry: the four control points.
BEZIER = np.array(
    [
        [-1.0, 3.0, -3.0, 1.0],
        [3.0, -6.0, 3.0, 0.0],
        [-3.0, 3.0, 0.0, 0.0],
        [1.0, 0.0, 0.0, 0.0],
    ]
)

#: Uniform cubic B-spline basis ``M_BS``; geometry: four consecutive control points.
BSPLINE = (
    np.array(
        [
            [-1.0, 3.0, -3.0, 1.0],
            [3.0, -6.0, 3.0, 0.0],
            [-3.0, 0.0, 3.0, 0.0],
            [1.0, 4.0, 1.0, 0.0],
        ]
    )
    / 6.0
)

#: Power coefficients ``[a, b, c, d]`` → cubic Bezier control points: ``BEZIER⁻¹``.
POWER_TO_BEZIER = np.array(
    [
        [0.0, 0.0, 0.0, 1.0],
        [0.0, 0.0, 1.0 / 3.0, 1.0],
        [0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0],
        [1.0, 1.0, 1.0, 1.0],
    ]
)


def cardinal_matrix(s: float) -> np.ndarray:
    """The cardinal basis ``M_C(s)`` with ``s = (1 − t) / 2`` for tension ``t``.

    Geometry: ``[p_k-1, p_k, p_k+1, p_k+2]``; the tangents are ``s (p_k+1 − p_k-1)``.

    Examples
    --------
    >>> cardinal_matrix(0.5)[0]   # Catmull-Rom's first row
    array([-0.5,  1.5, -1.5,  0.5])
    """
    s = float(s)
    return np.array(
        [
            [-s, 2.0 - s, s - 2.0, s],
            [2.0 * s, s - 3.0, 3.0 - 2.0 * s, -s],
            [-s, 0.0, s, 0.0],
            [0.0, 1.0, 0.0, 0.0],
        ]
    )


def kochanek_bartels_tangent_weights(
    tension: ArrayLike, bias: ArrayLike, continuity: ArrayLike
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Weights of the chords in the Kochanek-Bartels tangents (Kochanek & Bartels 1984).

    At a key with parameters ``t, b, c`` and chords ``d⁻ = p_k − p_k-1``,
    ``d⁺ = p_k+1 − p_k``::

        outgoing = out_prev · d⁻ + out_next · d⁺
        incoming = in_prev · d⁻ + in_next · d⁺

    with ``out_prev = (1−t)(1+b)(1+c)/2``, ``out_next = (1−t)(1−b)(1−c)/2`` and the
    incoming weights swapping the ``(1±c)`` factors. Returns
    ``(out_prev, out_next, in_prev, in_next)``, each shaped like the broadcast inputs.
    """
    if all(isinstance(x, (float, int)) for x in (tension, bias, continuity)):
        t, b, c = float(tension), float(bias), float(continuity)  # NB: no 0-d arrays
    else:
        t, b, c = (np.asarray(x, dtype=float) for x in (tension, bias, continuity))
    half = (1.0 - t) / 2.0
    return (
        half * (1.0 + b) * (1.0 + c),
        half * (1.0 - b) * (1.0 - c),
        half * (1.0 + b) * (1.0 - c),
        half * (1.0 - b) * (1.0 + c),
    )


def kochanek_bartels_matrix(tension: float = 0.0, bias: float = 0.0, continuity: float = 0.0):
    """The four-point basis of a Kochanek-Bartels segment with the same ``t, b, c`` at both keys.

    ``M_KB = M_H · T`` where ``T`` maps ``[p_k-1, p_k, p_k+1, p_k+2]`` to the Hermite
    geometry ``[p_k, p_k+1, D⁺_k, D⁻_k+1]``. With ``t = b = c = 0`` this is Catmull-Rom's
    ``M_C(1/2)``.

    Examples
    --------
    >>> np.allclose(kochanek_bartels_matrix(), cardinal_matrix(0.5))
    True
    """
    out_prev, out_next, in_prev, in_next = (
        float(w) for w in kochanek_bartels_tangent_weights(tension, bias, continuity)
    )
    to_hermite = np.array(
        [
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [-out_prev, out_prev - out_next, out_next, 0.0],
            [0.0, -in_prev, in_prev - in_next, in_next],
        ]
    )
    return HERMITE @ to_hermite


def monomial(u: ArrayLike, nu: int = 0) -> np.ndarray:
    """Rows ``U = [u³ u² u 1]`` (or their ``nu``-th derivative), shape ``(len(u), 4)``.

    Examples
    --------
    >>> monomial([0.5])
    array([[0.125, 0.25 , 0.5  , 1.   ]])
    >>> monomial([0.5], nu=1)
    array([[0.75, 1.  , 1.  , 0.  ]])
    """
    u = np.asarray(u, dtype=float).reshape(-1)
    rows = np.zeros((u.size, 4))
    if nu == 0:
        u2 = u * u
        rows[:, 0] = u2 * u
        rows[:, 1] = u2
        rows[:, 2] = u
        rows[:, 3] = 1.0
    elif nu == 1:
        rows[:, 0] = 3.0 * u * u
        rows[:, 1] = 2.0 * u
        rows[:, 2] = 1.0
    elif nu == 2:
        rows[:, 0] = 6.0 * u
        rows[:, 1] = 2.0
    elif nu == 3:
        rows[:, 0] = 6.0
    else:
        raise ValueError(f"nu: derivative order must be 0, 1, 2 or 3, got {nu!r}")
    return rows
