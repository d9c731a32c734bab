"""splines.batched: many curves of one kind built together give the numbers each curve's own
constructor gives (bit for bit), for every kind, open and closed, and those of independent
references (the PyPI ``splines`` package, the cardinal matrix form)."""

from __future__ import annotations

import numpy as np
import pytest

import splines as sp
from splines.batched import batched_kinds, build_many

#: (kind, parameters, key count) per case: every kind, its usual parameters.
CASES = [
    ("catmull-rom", {"alpha": 0.5}, 7),
    ("catmull-rom", {"alpha": 1.0}, 5),
    ("catmull-rom", {"alpha": 0.3}, 6),
    ("catmull-rom", {}, 6),
    ("catmull-rom", {"alpha": 0.5}, 3),
    ("cardinal", {"tension": 0.4}, 6),
    ("cardinal", {"tension": 1.0}, 5),
    ("cardinal", {}, 3),
    ("bezier", {}, 7),
    ("b-spline", {}, 6),
    ("b-spline", {"ends": "open"}, 6),
    ("natural", {}, 6),
    ("kochanek-bartels", {"tension": 0.2, "bias": -0.1, "continuity": 0.3}, 6),
]


def _keys(m: int, n: int, dim: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.cumsum(rng.uniform(0.2, 1.0, size=(m, n, dim)), axis=1) * rng.choice([-1, 1], dim)


def _state(value, depth: int = 0):
    """Every number a curve holds (its attributes, recursively), as comparable values."""
    if isinstance(value, np.ndarray):
        return ("array", value.dtype.str, value.shape, value.tobytes(), value.flags.writeable)
    if isinstance(value, sp.Curve) or type(value).__name__ in ("_CardinalForm", "_HermiteForm"):
        return (type(value).__name__, {name: _state(v, depth + 1) for name, v in
                                       sorted(vars(value).items()) if name != "_cached"})
    if isinstance(value, float):
        return ("float", np.float64(value).tobytes())
    return value


def _compare(ours: sp.Curve, theirs: sp.Curve) -> None:
    assert type(ours) is type(theirs)
    assert _state(ours) == _state(theirs)       # as built, before anything is cached
    for name in ("key_points", "tangents_in", "tangents_out", "explicit_tangents",
                 "geometry", "patch_indices"):
        mine, own = getattr(ours, name, None), getattr(theirs, name, None)
        if callable(mine):
            mine, own = mine(), own()
        if own is not None:
            assert np.asarray(mine).tobytes() == np.asarray(own).tobytes(), name
    assert ours.sample(5).tobytes() == theirs.sample(5).tobytes()
    assert (ours.segments, ours.key_offset) == (theirs.segments, theirs.key_offset)


@pytest.mark.parametrize("closed", [False, True])
@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize(("kind", "parameters", "n"), CASES)
def test_build_many_equals_each_curves_constructor(kind, parameters, n, closed, dim):
    if kind == "bezier":
        n = 6 if closed else 7
    if kind == "b-spline" and parameters.get("ends") == "open" and closed:
        pytest.skip("a closed B-spline has no ends")
    keys = _keys(5, n, dim, seed=n + dim)
    built = build_many(kind, keys, closed=closed, **parameters)
    assert len(built) == len(keys)
    cls = sp.REGISTRY[kind].cls
    for index, curve in enumerate(built):
        _compare(curve, cls(keys[index], closed=closed, **parameters))


def test_the_stacked_kinds_are_not_built_by_their_constructors(monkeypatch):
    """The stacked path is the one taken: a constructor that refuses every call is not
    called for the batched kinds (and is, for the others)."""
    def refuse(*args, **kwargs):
        raise AssertionError("constructor called")

    keys = _keys(3, 7, 2)
    for kind in batched_kinds():
        cls = sp.REGISTRY[kind].cls
        monkeypatch.setattr(cls, "__init__", refuse)
        build_many(kind, keys, **({"alpha": 0.5} if kind == "catmull-rom" else {}))
        monkeypatch.undo()
    monkeypatch.setattr(sp.NaturalCubicSpline, "__init__", refuse)
    with pytest.raises(AssertionError, match="constructor called"):
        build_many("natural", keys)


def test_build_many_refuses_what_the_constructor_refuses():
    keys = _keys(4, 6, 2)
    keys[2, 3] = keys[2, 2]      # coincident consecutive keys: no centripetal knots
    with pytest.raises(ValueError, match=r"points\[2\] and points\[3\] coincide"):
        build_many("catmull-rom", keys, alpha=0.5)
    keys[2, 3, 1] = np.nan
    with pytest.raises(ValueError, match=r"points\[3\]: coordinate 1 is nan"):
        build_many("cardinal", keys)
    with pytest.raises(ValueError, match="3k\\+1 control points, got 6"):
        build_many("bezier", _keys(2, 6, 2))
    with pytest.raises(ValueError, match="shape"):
        build_many("bezier", np.zeros((4, 2)))


def test_a_thousand_centripetal_curves_match_pypi_splines(reference_splines):
    """Independent reference: the PyPI package's centripetal Catmull-Rom, at knot-mapped
    parameters, for a few curves of a group of a thousand."""
    keys = _keys(1000, 6, 2, seed=5)
    built = build_many("catmull-rom", keys, alpha=0.5)
    t = np.linspace(0, 5, 41)
    for index in (0, 517, 999):
        code = ("c = splines.CatmullRom(points, alpha=0.5)\n"
                "g = np.asarray(c.grid, dtype=float)\n"
                "k = np.minimum(t.astype(int), len(g) - 2)\n"
                "result = c.evaluate(g[k] + (t - k) * (g[k + 1] - g[k]))")
        theirs = np.asarray(reference_splines(code, points=keys[index], t=t))
        ours = built[index].evaluate(t)
        assert np.abs(ours - theirs).max() <= 1e-12 * np.abs(theirs).max()


def test_cardinal_group_matches_the_matrix_form():
    """Independent reference: the textbook cardinal matrix on four consecutive keys."""
    keys = _keys(50, 6, 2, seed=9)
    s = (1 - 0.25) / 2
    matrix = np.array([[0, 1, 0, 0], [-s, 0, s, 0], [2 * s, s - 3, 3 - 2 * s, -s],
                       [-s, 2 - s, s - 2, s]])
    u = np.linspace(0, 1, 9)
    powers = np.stack([u ** 0, u, u ** 2, u ** 3], axis=1)
    for curve, points in zip(build_many("cardinal", keys, closed=True, tension=0.25), keys,
                             strict=True):
        for k in range(6):
            window = points[[(k - 1) % 6, k, (k + 1) % 6, (k + 2) % 6]]
            expected = powers @ matrix @ window
            got = curve.evaluate(k + u)
            np.testing.assert_allclose(got, expected, rtol=0, atol=1e-12)
