"""Sampling a bicubic B-spline surface: ``splines.Surface.sample`` against scipy and geomdl.

A 64 × 64 uniform B-spline net (``ends="open"``: 61 × 61 patches, the same surface as
scipy's ``NdBSpline`` over uniform knots), sampled at 16 steps per patch (977 × 977 points):

- ``build+sample``: ``Surface(...)`` then ``sample(16)``, against building ``NdBSpline`` and
  evaluating it at the same grid of parameters (its only input form: an (N, 2) array);
- ``sample``: the same on objects built before the clock starts;
- ``geomdl``: geomdl's ``BSpline.Surface`` (pure Python) is too slow for the full grid, so
  it evaluates 2 steps per patch (123 × 123 parameters, ``evaluate_list``) against ours
  sampling the same grid.

Every comparison runs quiet and with one busy core, interleaved round by round (the
``Spinner`` and timing of ``bench_splines.py``); each figure is the minimum over the rounds
and the ratio is peer / ours (> 1: ours is faster). The results agree to 1e-12 before
anything is timed.

    .venv/bin/python benchmarks/bench_surfaces.py [--repeat 5]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from scipy.interpolate import NdBSpline

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_splines import CONDITIONS, Comparison, Spinner, run  # noqa: E402

import splines as sp  # noqa: E402

NET = 64
PER_PATCH = 16
GEOMDL_PER_PATCH = 2


def _net(rng: np.random.Generator) -> np.ndarray:
    x, y = np.meshgrid(np.arange(NET, dtype=float), np.arange(NET, dtype=float), indexing="ij")
    return np.stack([x, y, rng.normal(size=x.shape)], axis=-1)


def _ndbspline(net: np.ndarray) -> NdBSpline:
    knots = np.arange(NET + 4, dtype=float) - 3.0
    return NdBSpline((knots, knots), net, 3)


def _grid(patches: int, per: int) -> np.ndarray:
    t = np.linspace(0.0, patches, patches * per + 1)
    u, v = np.meshgrid(t, t, indexing="ij")
    return np.stack([u.ravel(), v.ravel()], axis=-1)


def cases(rng: np.random.Generator) -> list[Comparison]:
    net = _net(rng)
    surface = sp.Surface("b-spline", net, ends="open")
    patches = surface.patches[0]
    xi = _grid(patches, PER_PATCH)
    peer = _ndbspline(net)
    ours = surface.sample(PER_PATCH)
    np.testing.assert_allclose(ours.reshape(-1, 3), peer(xi), atol=1e-12)
    found = [
        Comparison("NdBSpline", "build+sample 64x64 net, 16/patch",
                   lambda: sp.Surface("b-spline", net, ends="open").sample(PER_PATCH),
                   lambda: _ndbspline(net)(xi), "scipy NdBSpline"),
        Comparison("NdBSpline", "sample 64x64 net, 16/patch (built)",
                   lambda: surface.sample(PER_PATCH), lambda: peer(xi), "scipy NdBSpline"),
    ]
    try:
        from geomdl import BSpline as GeomdlBSpline
    except ImportError:
        print("geomdl is not installed (pip install geomdl): its row is left out",
              file=sys.stderr)
        return found
    g = GeomdlBSpline.Surface()
    g.degree_u = g.degree_v = 3
    g.ctrlpts2d = net.tolist()
    knots = list(np.arange(NET + 4, dtype=float) - 3.0)
    g.knotvector_u = g.knotvector_v = knots
    count = patches * GEOMDL_PER_PATCH + 1
    # NB: geomdl normalizes the knots to [0, 1]: our u is knot u, normalized (u + 3) / (n + 3).
    params = [tuple(p) for p in (_grid(patches, GEOMDL_PER_PATCH) + 3.0) / (NET + 3.0)]

    def geomdl_sample():
        return g.evaluate_list(params)

    points = np.array(geomdl_sample()).reshape(count, count, 3)
    np.testing.assert_allclose(points, surface.sample(GEOMDL_PER_PATCH), atol=1e-9)
    found.append(Comparison("geomdl", "sample 64x64 net, 2/patch (built)",
                            lambda: surface.sample(GEOMDL_PER_PATCH), geomdl_sample,
                            "geomdl BSpline.Surface"))
    return found


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    comparisons = cases(np.random.default_rng(19))
    spinner = Spinner()
    try:
        run(comparisons, args.repeat, spinner)
    finally:
        spinner.close()
    print(f"{'case':<40} {'peer':<24} " + " ".join(
        f"{c + ' ours ms':>14} {c + ' peer ms':>14} {c + ' ratio':>11}" for c in CONDITIONS))
    for c in comparisons:
        cells = []
        for condition in CONDITIONS:
            ours, theirs = c.times[condition]
            cells.append(f"{1e3 * min(ours):>14.2f} {1e3 * min(theirs):>14.2f} "
                         f"{c.ratio(condition):>10.1f}x")
        print(f"{c.case:<40} {c.peer:<24} " + " ".join(cells))


if __name__ == "__main__":
    main()
