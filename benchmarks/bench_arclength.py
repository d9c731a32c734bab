"""Timings and accuracy of splines.analysis on long random curves.

Run:  PYTHONPATH=. .venv/bin/python benchmarks/bench_arclength.py [segments ...]
(default: 1000 100000)

For each size and two 3D curves (a Catmull-Rom path through random keys, and a stress
case: Hermite segments with random tangents, many near-cusps): arc length (adaptive
Gauss–Legendre), 1000 parameters equally spaced by arc length, one closest-point query,
and rotation-minimizing frames at 1000 parameters; the best of five runs each (two for
frames). Accuracy: segment lengths against scipy.integrate.quad on 200 random segments,
and the spacing of the arc-length parameters against quad.
"""

from __future__ import annotations

import sys
import time

import numpy as np
from scipy.integrate import quad

from splines import analysis


def random_curve(segments: int, seed: int = 0) -> np.ndarray:
    """C1 Hermite chain in 3D through random keys with random tangents (segments, 4, 3)."""
    rng = np.random.default_rng(seed)
    keys = rng.uniform(-10, 10, (segments + 1, 3))
    return hermite(keys, rng.normal(0, 6, (segments + 1, 3)))


def catmull_rom_curve(segments: int, seed: int = 0) -> np.ndarray:
    """Uniform Catmull-Rom through random keys in 3D (segments, 4, 3)."""
    keys = np.random.default_rng(seed).uniform(-10, 10, (segments + 3, 3))
    return hermite(keys[1:-1], (keys[2:] - keys[:-2]) / 2)


def hermite(keys: np.ndarray, tangents: np.ndarray) -> np.ndarray:
    p0, p1, m0, m1 = keys[:-1], keys[1:], tangents[:-1], tangents[1:]
    return np.stack([2 * p0 - 2 * p1 + m0 + m1, -3 * p0 + 3 * p1 - 2 * m0 - m1, m0, p0], axis=1)


def best_of(function, repeats: int = 5) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times)


def quad_length(coeffs: np.ndarray, k: int, upper: float = 1.0) -> float:
    a, b, c, _ = coeffs[k]
    return quad(
        lambda u: float(np.linalg.norm(3 * a * u * u + 2 * b * u + c)),
        0.0,
        upper,
        epsabs=1e-13,
        epsrel=1e-13,
        limit=200,
    )[0]


def measure(name: str, coeffs: np.ndarray) -> None:
    segments = len(coeffs)
    query = np.array([0.5, -0.25, 1.0])
    t_frames = np.linspace(0, segments, 1000)
    timings = {
        "arc_length": best_of(lambda: analysis.arc_length(coeffs)),
        "arc_length_parameters(1000)": best_of(
            lambda: analysis.arc_length_parameters(coeffs, 1000)
        ),
        "closest_parameter": best_of(lambda: analysis.closest_parameter(coeffs, query)),
        "frames(1000 t)": best_of(lambda: analysis.frames(coeffs, t_frames), repeats=2),
    }
    lengths = analysis.segment_lengths(coeffs)
    total = float(lengths.sum())
    picked = np.random.default_rng(1).choice(segments, size=min(200, segments), replace=False)
    length_error = max(abs(lengths[k] - quad_length(coeffs, k)) for k in picked) / total
    worst_relative = max(abs(lengths[k] / quad_length(coeffs, k) - 1) for k in picked)

    # Spacing: quad inside the segments a few parameters fall in, plus the segment totals.
    cumulative = np.concatenate([[0.0], np.cumsum(lengths)])
    t = analysis.arc_length_parameters(coeffs, 1000)
    spacing_error = 0.0
    for i in np.linspace(1, 998, 25).astype(int):
        k = min(int(t[i]), segments - 1)
        travelled = cumulative[k] + quad_length(coeffs, k, t[i] - k)
        spacing_error = max(spacing_error, abs(travelled - total * i / 999) / total)

    print(f"{name}, segments = {segments}, length = {total:.6g}")
    for label, seconds in timings.items():
        print(f"  {label:30s} {seconds * 1e3:9.2f} ms")
    print(f"  segment length vs quad (200): max error / total {length_error:.1e}, ", end="")
    print(f"max relative error per segment {worst_relative:.1e}")
    print(f"  arc-length spacing vs quad (25): max error / total {spacing_error:.1e}")


def main(sizes: list[int]) -> None:
    for segments in sizes:
        measure("catmull-rom", catmull_rom_curve(segments))
        measure("random tangents", random_curve(segments))


if __name__ == "__main__":
    main([int(x) for x in sys.argv[1:]] or [1000, 100000])
