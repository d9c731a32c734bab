"""Scene files of many curves: curves of one kind and shape are checked and built together,
and the result is the one of checking each curve on its own — the same specs, the same
curves (kept for the document), and the same error, naming the curve and the field, at
10⁵ curves too."""

from __future__ import annotations

import json

import numpy as np
import pytest

import viewer.scene.model as model
from viewer.document import Document
from viewer.scene import Scene, SceneError


def _curve_json(kind: str, keys: np.ndarray, **fields) -> str:
    return json.dumps({"kind": kind, "points": keys.tolist(), **fields})


def _page(count: int, keys: int = 8, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.cumsum(rng.uniform(0.5, 2.0, size=(count, keys, 2)), axis=1)


def _file(curves: list[str]) -> str:
    return ('{"version": 1, "camera": {"mode": "2d", "bounds": [0, 0, 800, 600]}, "curves": ['
            + ", ".join(curves) + "]}")


def _one_by_one(text: str) -> Scene:
    """The scene as each curve's own check reads it (the loader before stacking)."""
    stacked = model._stacked_curves
    model._stacked_curves = lambda documents: None
    try:
        return Scene.loads(text)
    finally:
        model._stacked_curves = stacked


def _mixed(count: int = 60) -> str:
    keys = _page(count, 7)
    rng = np.random.default_rng(3)
    kinds = [("catmull-rom", {"alpha": 0.5}), ("catmull-rom", {}), ("cardinal", {"tension": 0.2}),
             ("bezier", {}), ("b-spline", {"ends": "open"}), ("natural", {"closed": True}),
             ("kochanek-bartels", {"bias": 0.3}), ("catmull-rom", {"alpha": 1.0, "closed": True})]
    curves = []
    for index in range(count):
        kind, fields = kinds[index % len(kinds)]
        looks = {"color": f"#{int(rng.integers(0, 1 << 24)):06x}", "width": float(index % 3 + 1),
                 "name": f"c{index % 5}"} if index % 2 else {}
        curves.append(_curve_json(kind, keys[index], **fields, **looks))
    curves.append(_curve_json("hermite", keys[0], tangents=keys[1].tolist()))
    curves.append(_curve_json("catmull-rom", keys[2], times=list(range(7)), ease_to=[0.5] * 7))
    curves += [_curve_json("catmull-rom", keys[3], ease_from=0.25, min_continuity="C1")] * 20
    return _file(curves)


def test_stacked_load_gives_the_specs_and_curves_of_one_by_one():
    text = _mixed()
    scene, reference = Scene.loads(text), _one_by_one(text)
    assert scene == reference
    for spec, own in zip(scene.curves, reference.curves, strict=True):
        assert vars(spec).keys() == vars(own).keys()
        assert all(type(vars(spec)[k]) is type(vars(own)[k]) for k in vars(own))
        mine, theirs = spec.to_curve(), own.to_curve()
        assert mine.sample(4).tobytes() == theirs.sample(4).tobytes()


def test_stacked_loads_builds_are_kept_for_the_document(monkeypatch):
    text = _file([_curve_json("catmull-rom", k, alpha=0.5) for k in _page(50)])
    scene = Scene.loads(text)

    def refuse(self):
        raise AssertionError("built again")

    monkeypatch.setattr(model.CurveSpec, "to_curve", refuse)
    document = Document(scene)
    curves = document.curves()
    assert all(o.validated == o.revision for o in document.objects)
    assert curves[17].points.tobytes() == scene.curves[17].points.tobytes()
    # The specs are the user's: a key written in place is seen, in that curve only.
    monkeypatch.undo()
    scene.curves[17].points[3, 0] += 1.0
    assert document.update() == {17: (3,)}
    assert scene.curves[16].points.tobytes() == _page(50)[16].tobytes()


@pytest.mark.parametrize(("change", "place", "problem"), [
    (lambda c: c.update(points=c["points"][:3] + [[1.0, 2.0, 3.0]] + c["points"][4:]),
     "curves[8123].points[3]", "expected 2 numbers"),
    (lambda c: c.update(color="#12345"), "curves[8123].color", ""),
    (lambda c: c.update(points=c["points"][:4] + [c["points"][3]] + c["points"][5:]),
     "curves[8123]", "coincide"),
])
def test_an_error_among_many_curves_names_the_curve_and_the_field(change, place, problem):
    count = 2_000
    keys = _page(count, 8)
    curves = [{"kind": "catmull-rom", "points": k.tolist(), "alpha": 0.5} for k in keys]
    bad = min(8123, count - 1)
    change(curves[bad])
    text = _file([json.dumps(c) for c in curves])
    with pytest.raises(SceneError) as stacked:
        Scene.loads(text)
    with pytest.raises(SceneError) as alone:
        _one_by_one(text)
    assert str(stacked.value) == str(alone.value)
    assert place.replace("8123", str(bad)) in str(stacked.value)
    assert problem in str(stacked.value)


def test_an_error_in_curve_8123_of_100000_is_named():
    keys = _page(1, 8)[0]
    good = _curve_json("catmull-rom", keys, alpha=0.5)
    wrong = keys.tolist()
    wrong[3] = [1.0, 2.0, 3.0]
    curves = [good] * 100_000
    curves[8123] = json.dumps({"kind": "catmull-rom", "points": wrong, "alpha": 0.5})
    with pytest.raises(SceneError, match=r"curves\[8123\]\.points\[3\]: expected 2 numbers"):
        Scene.loads(_file(curves))
