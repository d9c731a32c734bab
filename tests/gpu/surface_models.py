"""Bezier patch models for the surface GPU tests, and the tests' own independent references.

The Bernstein evaluation and the rasterizer (PIL's polygon fill) are written here from
their definitions, so the GPU's pictures and read-backs are checked against something the
library did not compute (the .bpt files are read by ``splines.read_bpt``).
"""

from __future__ import annotations

from math import comb
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw

# The cubic Bernstein values at the samples 0, 1/3, 2/3, 1: B[s, k] = b_k(t_s).
_T = np.array([0.0, 1 / 3, 2 / 3, 1.0])
BERNSTEIN_AT_THIRDS = np.array([[comb(3, k) * t**k * (1 - t) ** (3 - k) for k in range(4)]
                                for t in _T])


def read_bpt(path: Path) -> np.ndarray:
    """The patches of a .bpt file (PROVENANCE.md's format), read by ``splines.read_bpt``:
    (N, 4, 4, 3) float64."""
    import splines

    return np.stack([surface.to_bezier()[0, 0] for surface in splines.read_bpt(path)])


def bernstein(t: np.ndarray, nu: int = 0) -> np.ndarray:
    """(len(t), 4): the cubic Bernstein polynomials (or their nu-th derivative) at t."""
    t = np.asarray(t, dtype=np.float64)[:, None]
    k = np.arange(4)
    if nu == 0:
        return np.array([comb(3, i) for i in k]) * t**k * (1 - t) ** (3 - k)
    # d/dt of b_k = 3 (b^2_{k-1} - b^2_k), with the quadratic Bernstein b^2.
    j = np.arange(3)
    quad = np.array([comb(2, i) for i in j]) * t**j * (1 - t) ** (2 - j)
    padded = np.concatenate([np.zeros((len(t), 1)), quad, np.zeros((len(t), 1))], axis=1)
    return 3 * (padded[:, :-1] - padded[:, 1:])


def evaluate(patch: np.ndarray, weights: np.ndarray | None, u: np.ndarray, v: np.ndarray
             ) -> np.ndarray:
    """Points of one (rational) bicubic Bezier patch at the parameter pairs (u, v)."""
    w = np.ones(patch.shape[:2]) if weights is None else weights
    bu, bv = bernstein(u), bernstein(v)
    homogeneous = np.einsum("ni,nj,ijc->nc", bu, bv,
                            np.concatenate([patch * w[..., None], w[..., None]], axis=-1))
    return homogeneous[:, :3] / homogeneous[:, 3:]


def tessellate(patches: np.ndarray, weights: np.ndarray | None = None, per_patch: int = 24
               ) -> np.ndarray:
    """A dense CPU tessellation: (triangles, 3, 3) points."""
    t = np.linspace(0, 1, per_patch + 1)
    u, v = (a.ravel() for a in np.meshgrid(t, t, indexing="ij"))
    triangles = []
    n = per_patch + 1
    i, j = np.meshgrid(np.arange(per_patch), np.arange(per_patch), indexing="ij")
    a = (i * n + j).ravel()
    quads = np.stack([a, a + n, a + n + 1, a + 1], axis=1)
    for index, patch in enumerate(patches):
        grid = evaluate(patch, None if weights is None else weights[index], u, v)
        triangles.append(grid[quads[:, [0, 1, 2]]])
        triangles.append(grid[quads[:, [0, 2, 3]]])
    return np.concatenate(triangles)


def rasterize(triangles: np.ndarray, mvp: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """(height, width) bool: the pixels whose centres PIL's polygon fill covers with the
    projected triangles (rows top-down, as images are). Triangles with a corner behind the
    eye are left out.

    NB: PIL fills a polygon's outline too, about half a pixel more than GL's pixel-centre
    rule; filled 5 times finer, the sub-pixel at each pixel's centre is the centre sample.
    """
    width, height = size
    fine = 5
    flat = triangles.reshape(-1, 3)
    clip = np.c_[flat, np.ones(len(flat))] @ np.asarray(mvp).T
    ndc = clip[:, :2] / clip[:, 3:]
    px = np.c_[(ndc[:, 0] + 1) * 0.5 * width, (1 - ndc[:, 1]) * 0.5 * height] * fine
    px = px.reshape(-1, 3, 2)
    in_front = (clip[:, 3].reshape(-1, 3) > 0).all(axis=1)
    image = Image.new("1", (width * fine, height * fine), 0)
    draw = ImageDraw.Draw(image)
    # NB: PIL's pixel (i, j) is the square from (i, j) to (i + 1, j + 1) with its centre at
    # + 0.5, as in GL: the coordinates need no shift.
    for tri in px[in_front] - 0.5:
        draw.polygon([tuple(p) for p in tri], fill=1)
    return np.asarray(image, dtype=bool)[fine // 2::fine, fine // 2::fine]


def bezier_net_of(function, x: tuple[float, float], y: tuple[float, float]) -> np.ndarray:
    """The exact bicubic Bezier patch of z = function(x, y) over the box (bidegree ≤ 3):
    x along u, y along v. (4, 4, 3)."""
    xs = x[0] + (x[1] - x[0]) * _T
    ys = y[0] + (y[1] - y[0]) * _T
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    inverse = np.linalg.inv(BERNSTEIN_AT_THIRDS)
    return np.stack([inverse @ c @ inverse.T for c in (X, Y, function(X, Y))], axis=-1)


def paraboloid(half: float = 1.0) -> np.ndarray:
    """z = x² + y² over [-half, half]², one exact patch: (1, 4, 4, 3)."""
    return bezier_net_of(lambda X, Y: X**2 + Y**2, (-half, half), (-half, half))[None]


def smooth_net(patches: int = 4, seed: int = 3) -> np.ndarray:
    """A patches × patches grid of Bezier patches sharing their edges and control points
    (a wavy height field over [0, patches]²): (patches², 4, 4, 3)."""
    n = 3 * patches + 1
    t = np.linspace(0, patches, n)
    X, Y = np.meshgrid(t, t, indexing="ij")
    rng = np.random.default_rng(seed)
    Z = 0.4 * np.sin(1.3 * X) * np.cos(0.9 * Y) + 0.05 * rng.standard_normal(X.shape)
    net = np.stack([X, Y, Z], axis=-1)
    return np.array([net[3 * a:3 * a + 4, 3 * b:3 * b + 4]
                     for a in range(patches) for b in range(patches)])


def _quarter_arcs(count: int) -> tuple[np.ndarray, np.ndarray]:
    """The unit circle's quarter arcs from angle 0, counter-clockwise, as rational cubics
    (the quadratic arc with weights 1, √2/2, 1, degree-elevated): points (count, 4, 2)
    and weights (count, 4)."""
    points, weights = [], []
    for q in range(count):
        a0 = q * np.pi / 2
        p0 = np.array([np.cos(a0), np.sin(a0)])
        p2 = np.array([np.cos(a0 + np.pi / 2), np.sin(a0 + np.pi / 2)])
        p1 = p0 + p2
        w = np.array([1.0, np.sqrt(0.5), 1.0])
        h = np.c_[np.array([p0, p1, p2]) * w[:, None], w]        # homogeneous quadratic
        cubic = np.array([h[0], (h[0] + 2 * h[1]) / 3, (2 * h[1] + h[2]) / 3, h[2]])
        points.append(cubic[:, :2] / cubic[:, 2:])
        weights.append(cubic[:, 2])
    return np.array(points), np.array(weights)


def revolve(profile: np.ndarray, profile_weights: np.ndarray
            ) -> tuple[np.ndarray, np.ndarray]:
    """Rational patches of a profile (arcs (m, 4, 2): radius, height) turned about z:
    (4 m, 4, 4, 3) and weights (4 m, 4, 4); u along the profile, v around."""
    circle, circle_w = _quarter_arcs(4)
    patches, weights = [], []
    for arc, arc_w in zip(profile, profile_weights, strict=True):
        for turn, turn_w in zip(circle, circle_w, strict=True):
            p = np.empty((4, 4, 3))
            p[..., 0] = arc[:, None, 0] * turn[None, :, 0]
            p[..., 1] = arc[:, None, 0] * turn[None, :, 1]
            p[..., 2] = arc[:, None, 1]
            patches.append(p)
            weights.append(arc_w[:, None] * turn_w[None, :])
    return np.array(patches), np.array(weights)


def sphere(radius: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """An exact sphere from 8 rational patches (two meridian arcs, from the south pole)."""
    arcs, w = _quarter_arcs(4)
    # The arcs from -90° to 90°: quarters 3 and 0, as (radius = x, height = y).
    profile = np.array([arcs[3], arcs[0]]) * radius
    patches, weights = revolve(profile, np.array([w[3], w[0]]))
    return patches, weights


def torus(major: float = 2.0, minor: float = 0.5) -> tuple[np.ndarray, np.ndarray]:
    """An exact torus from 16 rational patches."""
    arcs, w = _quarter_arcs(4)
    profile = arcs * minor + np.array([major, 0.0])
    return revolve(profile, w)


def bspline_patches(net: np.ndarray) -> np.ndarray:
    """The Bezier patches of a uniform bicubic B-spline net (rows, cols, 3): each window of
    4 × 4 points through the textbook's basis change M_B⁻¹ M_BS in both directions. NB:
    neighbouring windows give their shared edge's points from different entries, equal
    only to an ulp or so in float64."""
    m_bezier = np.array([[-1, 3, -3, 1], [3, -6, 3, 0], [-3, 3, 0, 0], [1, 0, 0, 0]], float)
    m_bspline = np.array([[-1, 3, -3, 1], [3, -6, 3, 0], [-3, 0, 3, 0], [1, 4, 1, 0]]) / 6
    change = np.linalg.solve(m_bezier, m_bspline)
    rows, cols = net.shape[:2]
    i = np.arange(rows - 3)[:, None] + np.arange(4)
    j = np.arange(cols - 3)[:, None] + np.arange(4)
    windows = net[i[:, None, :, None], j[None, :, None, :]]
    return np.einsum("ai,bj,uvijc->uvabc", change, change, windows).reshape(-1, 4, 4, 3)
