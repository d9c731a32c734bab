"""Speed of the numpy reference against scipy (issue 2's figures).

Natural cubic spline, 10⁵ keys in 3D: build + ``sample(per_segment=16)`` against
``scipy.interpolate.CubicSpline`` build + evaluate at the same parameters; the local kinds
(Catmull-Rom, Kochanek-Bartels) against ``CubicHermiteSpline`` given their tangents.

    .venv/bin/python benchmarks/bench_splines.py [--keys 100000] [--repeat 15]

Each figure is the best of ``--repeat`` interleaved runs (the machine is shared; the
minimum is the least disturbed).
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from scipy.interpolate import CubicHermiteSpline, CubicSpline

import splines as sp


def best_of(repeat: int, *functions):
    times = [[] for _ in functions]
    for _ in range(repeat):
        for slot, function in zip(times, functions, strict=True):
            start = time.perf_counter()
            function()
            slot.append(time.perf_counter() - start)
    return [min(slot) * 1e3 for slot in times]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--keys", type=int, default=100_000)
    parser.add_argument("--per-segment", type=int, default=16)
    parser.add_argument("--repeat", type=int, default=15)
    args = parser.parse_args()
    n, per = args.keys, args.per_segment
    points = np.random.default_rng(0).normal(size=(n, 3))
    knots = np.arange(n, dtype=float)
    t = np.arange((n - 1) * per + 1) / per

    def tangents_of(curve):
        return np.vstack([curve.tangents_out[:-1], curve.tangents_in[-1:]])

    cases = {
        "natural": (
            lambda: sp.NaturalCubicSpline(points).sample(per),
            lambda: CubicSpline(knots, points, bc_type="natural")(t),
        ),
        "catmull-rom": (
            lambda: sp.CatmullRomSpline(points).sample(per),
            lambda: CubicHermiteSpline(knots, points, tangents_of(sp.CatmullRomSpline(points)))(t),
        ),
        "kochanek-bartels": (
            lambda: sp.KochanekBartelsSpline(points, tension=0.2, bias=0.1).sample(per),
            lambda: CubicHermiteSpline(
                knots, points, tangents_of(sp.KochanekBartelsSpline(points, tension=0.2, bias=0.1))
            )(t),
        ),
    }
    print(f"{n} keys in 3D, sample(per_segment={per}) -> {len(t)} points; best of {args.repeat}")
    print(f"{'kind':<18}{'splines (ms)':>14}{'scipy (ms)':>12}{'speed-up':>10}")
    for name, (ours, theirs) in cases.items():
        ours_ms, theirs_ms = best_of(args.repeat, ours, theirs)
        print(f"{name:<18}{ours_ms:>14.2f}{theirs_ms:>12.2f}{theirs_ms / ours_ms:>9.1f}x")
    # NB: the scipy column for the local kinds excludes computing their tangents (ours
    # includes it): CubicHermiteSpline is handed them ready-made.


if __name__ == "__main__":
    main()
