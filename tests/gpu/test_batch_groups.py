"""CurveBatch packs curves of one topology together (pack_many): the buffers hold exactly
what packing each curve on its own gives, for every kind, open and closed, mixed in one
scene order, and the picture of a page of grouped curves equals the picture of the same
curves drawn one by one."""

from __future__ import annotations

import numpy as np
import pytest

import splines as sp
from splines.batched import build_many
from viewer.gl.batch import (
    CurveBatch,
    CurveStyle,
    _patch_indices,
    curve_origin,
    pack_keys,
    pack_many,
)

BLUE = (0.0, 0.0, 1.0, 1.0)

#: (kind, parameters, keys): every kind; enough curves of each to make a group.
KINDS = [
    ("catmull-rom", {"alpha": 0.5}, 6), ("catmull-rom", {}, 5), ("cardinal", {"tension": 0.3}, 5),
    ("bezier", {}, 7), ("b-spline", {}, 6), ("natural", {}, 5),
    ("kochanek-bartels", {"tension": 0.2, "bias": 0.1, "continuity": -0.2}, 6),
    ("hermite", {}, 5),
]


def _mixed_curves(seed: int = 0) -> list[sp.Curve]:
    rng = np.random.default_rng(seed)
    curves: list[sp.Curve] = []
    for kind, parameters, n in KINDS:
        for closed in (False, True):
            if kind == "bezier" and closed:
                n = 6
            m = 20 if kind != "hermite" else 3
            keys = np.cumsum(rng.uniform(1, 10, size=(m, n, 2)), axis=1) + rng.uniform(
                -1e5, 1e5, size=(m, 1, 2))
            if kind == "hermite":
                curves += [sp.HermiteSpline(k, tangents=rng.uniform(-1, 1, size=(n, 2)),
                                            closed=closed) for k in keys]
            else:
                curves += build_many(kind, keys, closed=closed, **parameters)
    order = rng.permutation(len(curves))
    return [curves[i] for i in order]


def _one_by_one(curves: list[sp.Curve]) -> tuple[np.ndarray, np.ndarray]:
    keys, indices, start = [], [], 0
    for index, curve in enumerate(curves):
        packed = pack_keys(curve, index, curve_origin(curve.points))
        keys.append(packed)
        indices.append(_patch_indices(curve) + start)
        start += len(packed)
    return np.concatenate(keys), np.concatenate(indices).astype(np.int32)


def test_pack_many_equals_pack_keys_for_every_kind():
    for curve_list in (_mixed_curves(1),):
        by_kind: dict[tuple, list[int]] = {}
        for i, c in enumerate(curve_list):
            by_kind.setdefault((c.kind, c.closed, len(c.key_points), c.key_offset), []).append(i)
        for members in by_kind.values():
            chosen = [curve_list[i] for i in members]
            packed, origins = pack_many(chosen, np.asarray(members))
            for row, (i, curve) in enumerate(zip(members, chosen, strict=True)):
                assert packed[row].tobytes() == pack_keys(curve, i, origins[row]).tobytes()
                assert origins[row].tobytes() == curve_origin(curve.points).tobytes()


def test_the_batch_of_mixed_groups_holds_what_each_curve_packs(gl_ctx):
    curves = _mixed_curves()
    batch = CurveBatch(gl_ctx)
    try:
        batch.sync(curves, [CurveStyle(BLUE, 1.0)] * len(curves))
        keys, indices = _one_by_one(curves)
        assert batch._keys.tobytes() == keys.tobytes()
        assert batch._indices.tobytes() == indices.tobytes()
        assert np.frombuffer(batch.keys.read(), np.uint8).tobytes() == keys.tobytes()
        assert np.frombuffer(batch.indices.read(), np.int32).tobytes() == indices.tobytes()
        for index, curve in enumerate(curves):
            assert np.array_equal(batch.origins[index], curve_origin(curve.points))
        # An edit that relayouts from the middle (one more key) packs the rest alike.
        middle = len(curves) // 2
        grown = sp.CatmullRomSpline(np.vstack([curves[middle].points,
                                               curves[middle].points[-1:] + 3.0]))
        curves[middle] = grown
        batch.sync(curves, [CurveStyle(BLUE, 1.0)] * len(curves))
        keys, indices = _one_by_one(curves)
        assert batch._keys.tobytes() == keys.tobytes()
        assert batch._indices.tobytes() == indices.tobytes()
    finally:
        batch.release()


def test_a_non_finite_curve_in_a_group_is_named_by_its_own_packing(gl_ctx):
    curves = build_many("b-spline", np.cumsum(np.ones((40, 5, 2)), axis=1))
    with np.errstate(over="ignore"):   # the phantom key 2 p0 - p1 overflows
        curves[23] = sp.BSpline([[1.5e308, 0], [-1.5e308, 0], [0, 1], [1, 1], [2, 2]])
    batch = CurveBatch(gl_ctx)
    try:
        with pytest.raises(ValueError, match=r"points\[0\]: not finite"):
            batch.sync(curves, [CurveStyle(BLUE, 1.0)] * len(curves))
    finally:
        batch.release()


def test_styles_and_stroke_runs_of_many_curves(gl_ctx):
    """Every curve's colour, kind uniforms, width and dashes in its record, and runs where
    consecutive curves share colour and dashes, as the scene's order gives them."""
    import itertools

    from viewer.gl.batch import kind_uniforms

    curves = _mixed_curves(2)
    rng = np.random.default_rng(4)
    palette = [(1.0, 0.0, 0.0, 1.0), (0.0, 0.5, 0.0, 0.5), BLUE]
    dashes = [None, (4.0, 2.0)]
    styles = []
    for _ in range(len(curves)):
        if not styles or rng.uniform() < 0.3:
            look = (palette[rng.integers(3)], dashes[rng.integers(2)], float(rng.integers(1, 4)))
        styles.append(CurveStyle(look[0], look[2], look[1]))
    batch = CurveBatch(gl_ctx)
    try:
        for turn in range(2):      # a fresh batch, then the same curves restyled
            stamps = batch.patch_stamps.copy()
            batch.sync(curves, styles)
            if turn:    # the patches of the curves whose look changed have new stamps
                differ = np.array([a != b for a, b in zip(styles, styles[::-1], strict=True)])
                moved = batch.patch_stamps != stamps
                for index in range(len(curves)):
                    start, count = batch.slot(index)
                    assert moved[start:start + count].all() == differ[index]
            expected, start, patch = [], 0, 0
            for (color, dash), group in itertools.groupby(
                    zip(styles, curves, strict=True), key=lambda sc: (sc[0].color, sc[0].dash)):
                members = list(group)
                patches = sum(c.segments for _, c in members)
                expected.append((color, dash, start, len(members), patch, patches))
                start, patch = start + len(members), patch + patches
            assert [(r.color, r.dash, r.first_curve, r.curves, r.first_patch, r.patches)
                    for r in batch.runs] == expected
            for index, (curve, style) in enumerate(zip(curves, styles, strict=True)):
                record = batch._records[index]
                assert tuple(record[4]) == tuple(np.float32(style.color))
                assert tuple(record[5]) == tuple(np.float32((*kind_uniforms(curve),
                                                             style.width)))
                assert tuple(record[6]) == tuple(np.float32((*(style.dash or (0, 0)), 0, 0)))
            styles = styles[::-1]
    finally:
        batch.release()
