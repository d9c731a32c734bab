"""The surface fields the layers read: show_net, isocurves, curvature_range (issue 20)."""

from __future__ import annotations

import json
from pathlib import Path

import jsonschema
import numpy as np
import pytest

from viewer.layers import build_layers, surface_style
from viewer.scene import Scene, SceneError, SurfaceSpec

DATA = Path(__file__).parent / "data"
SCHEMA = json.loads((Path(__file__).resolve().parent.parent / "docs" / "scene.schema.json")
                    .read_text())


def _document(**fields) -> dict:
    document = json.loads((DATA / "surfaces.json").read_text())
    document["surfaces"][0].update(fields)
    return document


def test_the_fields_round_trip_and_reach_the_style():
    document = _document(show_net=True, isocurves=[3, 5], curvature_range=[-0.5, 2.0])
    document["surfaces"][1]["curvature_range"] = None
    scene = Scene.loads(json.dumps(document), "scene.json")
    spec = scene.surfaces[0]
    assert spec.show_net is True and spec.isocurves == (3, 5)
    assert spec.curvature_range == (-0.5, 2.0)
    assert scene.surfaces[1].curvature_range is None and scene.surfaces[1].isocurves == (0, 0)
    again = Scene.loads(scene.dumps())
    assert again == scene
    written = json.loads(scene.dumps())["surfaces"]
    assert written[0]["isocurves"] == [3, 5] and written[0]["curvature_range"] == [-0.5, 2.0]
    # defaults are left out, so files without these fields stay as they were
    assert not {"show_net", "isocurves", "curvature_range"} & set(written[1])
    jsonschema.validate(json.loads(scene.dumps()), SCHEMA)
    spec.shading = "gaussian"
    style = surface_style(scene, spec)
    assert style.show_net and style.isocurves == (3, 5)
    assert style.curvature_range == (-0.5, 2.0)


def test_show_net_draws_the_net():
    scene = Scene.loads(json.dumps(_document()))
    assert "surface-nets" not in [layer.name for layer in build_layers(scene, (320, 240))]
    scene = Scene.loads(json.dumps(_document(show_net=True)))
    nets = [layer for layer in build_layers(scene, (320, 240)) if layer.name == "surface-nets"]
    rows, cols = scene.surfaces[0].net.shape[:2]
    assert len(nets[0].primitives[0].paths) == rows + cols


def _load_error(document: dict) -> str:
    with pytest.raises(SceneError) as error:
        Scene.loads(json.dumps(document), "scene.json")
    return str(error.value)


@pytest.mark.parametrize("fields, message", [
    ({"show_net": "yes"}, "scene.json: surfaces[0].show_net: expected true or false"),
    ({"isocurves": [3]}, "scene.json: surfaces[0].isocurves: expected "),
    ({"isocurves": [3, -1]}, "scene.json: surfaces[0].isocurves[1]: expected an integer in "
                            "[0, 64], got -1"),
    ({"isocurves": [3, 65]}, "scene.json: surfaces[0].isocurves[1]: expected an integer in "
                            "[0, 64], got 65"),
    ({"isocurves": [2.5, 1]}, "scene.json: surfaces[0].isocurves[0]: expected an integer"),
    ({"curvature_range": [1, "x"]}, "scene.json: surfaces[0].curvature_range[1]: expected a "
                                    "number"),
    ({"curvature_range": [1.0, 1.0]}, "scene.json: surfaces[0].curvature_range: expected "
                                      "[low, high] with low < high, got [1.0, 1.0]"),
    ({"curvature_range": [2, -1]}, "scene.json: surfaces[0].curvature_range: expected "
                                   "[low, high] with low < high"),
])
def test_errors_are_located(fields, message):
    assert _load_error(_document(**fields)).startswith(message)


def test_a_scene_built_in_python_is_checked_too():
    net = np.random.default_rng(3).random((4, 4, 3))
    scene = Scene(surfaces=[SurfaceSpec("bezier", net, curvature_range=(3.0, -3.0))])
    with pytest.raises(SceneError, match=r"<scene>: surfaces\[0\]\.curvature_range: expected"):
        scene.validate()
    scene.surfaces[0].curvature_range = None
    scene.surfaces[0].isocurves = (4, 100)
    with pytest.raises(SceneError, match=r"surfaces\[0\]\.isocurves\[1\]: expected an integer"):
        scene.validate()
