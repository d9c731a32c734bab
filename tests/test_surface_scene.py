"""Surfaces in scene files: the three forms, round trips, located errors, limits, schema."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import jsonschema
import numpy as np
import pytest

import splines as sp
from viewer.scene import Scene, SceneError, SurfaceSpec

DATA = Path(__file__).parent / "data"
SCHEMA = json.loads((Path(__file__).resolve().parent.parent / "docs" / "scene.schema.json")
                    .read_text())


def _document() -> dict:
    return json.loads((DATA / "surfaces.json").read_text())


def test_the_three_forms_load_and_round_trip_exactly():
    scene = Scene.load(DATA / "surfaces.json")
    assert [s.kinds for s in scene.surfaces] == [("b-spline", "catmull-rom"), ("bezier",) * 2,
                                                 ("bezier",) * 2, ("bezier",) * 2]
    assert scene.surfaces[0].shading == "zebra" and scene.surfaces[0].min_continuity == "G1"
    assert Scene.loads(scene.dumps()) == scene
    jsonschema.validate(json.loads(scene.dumps()), SCHEMA)
    # files without surfaces stay as they were: no "surfaces" key written
    assert "surfaces" not in Scene().to_dict()


def test_bezier_patches_of_each_form_are_the_libraries_surfaces():
    scene = Scene.load(DATA / "surfaces.json")
    document = _document()
    net = np.array(document["surfaces"][0]["net"])
    patches, weights = scene.surfaces[0].bezier_patches(scene)
    expected = sp.Surface(("b-spline", "catmull-rom"), net).to_bezier().reshape(-1, 4, 4, 3)
    assert weights is None and np.array_equal(patches, expected)
    patches, weights = scene.surfaces[1].bezier_patches(scene)
    assert np.array_equal(patches[0], np.array(document["surfaces"][1]["patches"][0]))
    assert np.array_equal(weights[0], np.array([[1.0, 2, 2, 1]] * 4))
    # revolve of curve 0 by 270°: three rational arcs, every point at the curve's radius
    patches, weights = scene.surfaces[2].bezier_patches(scene)
    surface = scene.surfaces[2].to_surfaces(scene)[0]
    assert surface.patches == (2, 3) and weights is not None and weights.shape == (6, 4, 4)
    curve = scene.curves[0].to_curve()
    t = np.linspace(0, 2, 9)
    radius = curve.evaluate(t)[:, 0]
    points = surface.evaluate(t[:, None], np.linspace(0, 3, 7)[None, :])
    distance = np.hypot(points[..., 0], points[..., 1])
    np.testing.assert_allclose(distance, np.broadcast_to(radius[:, None], distance.shape),
                               atol=1e-13)


def test_built_surfaces_follow_their_curves():
    scene = Scene.load(DATA / "surfaces.json")
    before, _ = scene.surfaces[3].bezier_patches(scene)
    scene.curves[1].points = scene.curves[1].points + [0.0, 0.0, 2.0]
    after, _ = scene.surfaces[3].bezier_patches(scene)
    np.testing.assert_allclose(after - before, np.broadcast_to([0.0, 0.0, 2.0], after.shape),
                               atol=1e-14)


def _load_error(document: dict) -> str:
    with pytest.raises(SceneError) as error:
        Scene.loads(json.dumps(document), "scene.json")
    return str(error.value)


@pytest.mark.parametrize("change, message", [
    (lambda d: d["surfaces"][0]["net"][3].__setitem__(1, [1, "x", 2]),
     'scene.json: surfaces[0].net[3][1][1]: expected a number, got "x"'),
    (lambda d: d["surfaces"][0]["net"][3].__setitem__(1, [1, 2]),
     "scene.json: surfaces[0].net[3][1]: expected 3 numbers, got a list of 2 items"),
    (lambda d: d["surfaces"][0]["net"][2].pop(),
     "scene.json: surfaces[0].net[2]: expected 5 points (as row 0 has), got 4"),
    (lambda d: d["surfaces"][0].__setitem__("kind", "bezier"),
     "scene.json: surfaces[0].net: 5 columns along v (bezier): a Bezier spline needs 3k+1 "
     "columns, got 5"),
    (lambda d: d["surfaces"][0].__setitem__("kind", "hermite"),
     "scene.json: surfaces[0].kind: unknown surface kind 'hermite'"),
    (lambda d: d["surfaces"][0].__setitem__("colour", "red"),
     "scene.json: surfaces[0].colour: unknown field; did you mean 'color'?"),
    (lambda d: d["surfaces"][0].__setitem__("shading", "zebras"),
     "scene.json: surfaces[0].shading: unknown shading 'zebras'; did you mean 'zebra'?"),
    (lambda d: d["surfaces"][0].__setitem__("weights", [[1] * 5] * 3 + [[1, 1, -1, 1, 1]]),
     "scene.json: surfaces[0].weights[3][2]: expected a number > 0, got -1.0"),
    (lambda d: d["surfaces"][0].__setitem__("weights", [[1] * 5] * 3),
     "scene.json: surfaces[0].weights: expected 4 rows (one per net row), got 3"),
    (lambda d: d["surfaces"][1]["patches"][0].__setitem__(2, [[0, 0, 0]] * 3),
     "scene.json: surfaces[1].patches[0][2]: expected a row of 4 points, got a list of 3 items"),
    (lambda d: d["surfaces"][1].__setitem__("kind", "b-spline"),
     'scene.json: surfaces[1].kind: a patch set is bicubic Bezier: kind "bezier"'),
    (lambda d: d["surfaces"][2]["source"].__setitem__("curves", [5]),
     "scene.json: surfaces[2].source.curves[0]: curve 5 does not exist (the scene has 2)"),
    (lambda d: d["surfaces"][2]["source"].__setitem__("op", "twirl"),
     "scene.json: surfaces[2].source.op: unknown surface operation 'twirl'"),
    (lambda d: d["surfaces"][3]["source"].pop("vector"),
     "scene.json: surfaces[3].source.vector: missing; extrude needs a vector"),
    (lambda d: d["surfaces"][3].__setitem__("net", [[[0, 0, 0]]]),
     "scene.json: surfaces[3]: give exactly one of net, patches or source, got net, source"),
])
def test_errors_are_located(change, message):
    document = _document()
    change(document)
    assert _load_error(document).startswith(message)


def test_nan_in_a_net_is_located_on_both_paths():
    text = (DATA / "surfaces.json").read_text()
    document = _document()
    document["surfaces"][0]["net"][2][1][0] = "NaN-marker"
    text = json.dumps(document).replace('"NaN-marker"', "NaN")
    with pytest.raises(SceneError, match=r"surfaces\[0\]\.net\[2\]\[1\]\[0\]: expected a finite"):
        Scene.loads(text, "scene.json")
    spec = SurfaceSpec("b-spline", np.full((4, 4, 3), np.nan))
    with pytest.raises(ValueError, match=r"net\[0\]\[0\]: coordinate 0 is nan"):
        spec.to_surfaces()


def test_patch_limits(monkeypatch):
    monkeypatch.setenv("SPLINEVIEW_MAX_SURFACE_PATCHES", "3")
    with pytest.raises(SceneError) as error:
        Scene.load(DATA / "surfaces.json")
    assert "surfaces[0]: 12 patches is more than the limit of 3" in str(error.value)
    assert error.value.hint == "raise the limit with SPLINEVIEW_MAX_SURFACE_PATCHES=N"
    monkeypatch.delenv("SPLINEVIEW_MAX_SURFACE_PATCHES")
    monkeypatch.setenv("SPLINEVIEW_MAX_SCENE_PATCHES", "14")
    with pytest.raises(SceneError, match=r"surfaces: 19 patches in all is more than the limit"):
        Scene.load(DATA / "surfaces.json")


def test_a_scene_built_in_python_validates_its_surfaces():
    net = np.random.default_rng(3).random((4, 7, 3))
    scene = Scene(surfaces=[SurfaceSpec("bezier", net, weights=np.ones((4, 7)))])
    assert Scene.loads(scene.dumps()) == scene
    broken = copy.deepcopy(scene)
    broken.surfaces[0].weights[1, 2] = 0.0
    with pytest.raises(SceneError, match=r"<scene>: surfaces\[0\]\.weights\[1\]\[2\]: expected a "
                                         r"number > 0, got 0"):
        broken.validate()


def test_kind_parameters_per_direction_in_files():
    x, y = np.mgrid[0:5, 0:6].astype(float)
    scene = Scene(surfaces=[SurfaceSpec(("cardinal", "b-spline"), np.dstack([x, y, x * y]),
                                        tension=(0.25, 0.25), ends=["natural", "open"])])
    spec = scene.surfaces[0]
    assert spec.tension == 0.25 and spec.ends == ("natural", "open")   # equal halves: one
    written = json.loads(scene.dumps())
    jsonschema.validate(written, SCHEMA)
    assert written["surfaces"][0]["tension"] == 0.25
    assert written["surfaces"][0]["ends"] == ["natural", "open"]
    again = Scene.loads(scene.dumps())
    assert again == scene
    assert again.surfaces[0].to_surfaces()[0].patches == (4, 3)       # v open: 6 - 3
    document = copy.deepcopy(written)
    document["surfaces"][0]["tension"] = [0.1, 0.2, 0.3]
    with pytest.raises(SceneError, match=r"surfaces\[0\]\.tension"):
        Scene.loads(json.dumps(document))
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(document, SCHEMA)
    document["surfaces"][0]["tension"] = [0.1, "x"]
    with pytest.raises(SceneError, match=r"surfaces\[0\]\.tension"):
        Scene.loads(json.dumps(document))
