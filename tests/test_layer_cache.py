"""Layers cached per curve revision (viewer.layers.LayerCache): after any edit, a build
through the cache gives exactly the layers a fresh build gives, for every layer kind, 2D
and 3D; and a moved key makes the pieces of its own curve only (plus the layers that read
every curve)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from viewer.document import Document
from viewer.layers import ALL_CURVE_LAYERS, PIECEWISE_LAYERS, LayerCache, build_layers
from viewer.scene import Camera, CurveSpec, Overlays, Scene

VIEWPORT = (320, 240)


def _plain(value):
    """A layer or primitive as comparable plain values (arrays by their bytes)."""
    if isinstance(value, np.ndarray):
        return ("array", value.dtype.str, value.shape, value.tobytes())
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return (type(value).__name__, tuple(
            (f.name, ("curve", id(getattr(value, f.name))) if f.name == "curve"
             else _plain(getattr(value, f.name))) for f in dataclasses.fields(value)))
    if isinstance(value, list | tuple):
        return tuple(_plain(v) for v in value)
    if isinstance(value, float):
        return ("float", np.float64(value).tobytes())
    return value


def _scene(three_d: bool) -> Scene:
    rng = np.random.default_rng(5)
    dim = 3 if three_d else 2
    curves = [
        CurveSpec("catmull-rom", rng.uniform(10, 200, (7, dim)), alpha=0.5, name="walk"),
        CurveSpec("hermite", rng.uniform(10, 200, (5, dim)),
                  tangents=rng.uniform(-30, 30, (5, dim)), color="#d62728"),
        CurveSpec("natural", rng.uniform(10, 200, (6, dim)), color="#2ca02c", name="smooth"),
        CurveSpec("bezier", rng.uniform(10, 200, (7, dim)), color="#9467bd", width=2.0),
        CurveSpec("kochanek-bartels", rng.uniform(10, 200, (6, dim)), closed=True, bias=0.3),
        CurveSpec("b-spline", rng.uniform(10, 200, (6, dim)), color="#8c564b"),
    ]
    overlays = Overlays(control_points=True, control_graph=True, convex_hull=True,
                        tangents=True, curvature_comb=True, continuity_markers=True,
                        legend=True, axes=True)
    camera = Camera(mode="3d", eye=(500, -400, 300), target=(100, 100, 100), up=(0, 0, 1),
                    fov=45.0) if three_d else Camera(bounds=(0, 0, 220, 220))
    return Scene(size=VIEWPORT, camera=camera, overlays=overlays, curves=curves)


def _edits(scene: Scene) -> list[tuple[str, object]]:
    def move_key() -> None:
        scene.curves[2].points[3] += 7.0

    def move_two() -> None:
        scene.curves[0].points[0] -= 3.0
        scene.curves[5].points[-1] += 4.0

    return [
        ("a key", move_key),
        ("keys of two curves", move_two),
        ("a colour", lambda: setattr(scene.curves[1], "color", "#17becf")),
        ("a name", lambda: setattr(scene.curves[3], "name", "handles")),
        ("a curve added", lambda: scene.curves.append(CurveSpec(
            "cardinal", scene.curves[0].points[::-1] * 0.5, tension=0.2))),
        ("a curve removed", lambda: scene.curves.pop(1)),
        ("an overlay", lambda: setattr(scene.overlays, "convex_hull", False)),
        ("the background", lambda: setattr(scene, "background", "#101010")),
        ("nothing", lambda: None),
    ]


@pytest.mark.parametrize("three_d", [False, True])
def test_a_cached_build_after_each_edit_equals_a_fresh_one(three_d):
    scene = _scene(three_d)
    document, cache = Document(scene), LayerCache()
    first = build_layers(scene, VIEWPORT, curves=document.curves(), cache=cache,
                         revisions=document.revisions())
    names = {layer.name for layer in first}
    wanted = {"curves", "control-points", "control-graphs", "convex-hulls", "tangents",
              "curvature-combs", "continuity-markers", "legend"}
    wanted |= {"axes"} | ({"halos", "grid"} if three_d else set())
    assert wanted <= names, names
    for what, edit in _edits(scene):
        edit()
        document.update()
        curves = document.curves()
        cached = build_layers(scene, VIEWPORT, curves=curves, cache=cache,
                              revisions=document.revisions())
        fresh = build_layers(scene, VIEWPORT, curves=curves)
        assert [layer.name for layer in cached] == [layer.name for layer in fresh], what
        for ours, theirs in zip(cached, fresh, strict=True):
            assert _plain(ours) == _plain(theirs), f"{what}: layer {ours.name}"


def test_a_moved_key_makes_the_pieces_of_its_curve_only():
    scene = _scene(False)
    document, cache = Document(scene), LayerCache()
    build_layers(scene, VIEWPORT, curves=document.curves(), cache=cache,
                 revisions=document.revisions())
    assert cache.made["curves"] == len(scene.curves)
    scene.curves[4].points[2] += 5.0
    document.update()
    build_layers(scene, VIEWPORT, curves=document.curves(), cache=cache,
                 revisions=document.revisions())
    piecewise = {f.__name__.removesuffix("_layer") for f in PIECEWISE_LAYERS} & set(cache.made)
    assert piecewise >= {"curves", "convex_hull", "tangents", "curvature_comb",
                         "continuity_markers"}
    assert {name: cache.made[name] for name in piecewise} == dict.fromkeys(piecewise, 1)
    every = {f.__name__.removesuffix("_layer") for f in ALL_CURVE_LAYERS} & set(cache.made)
    assert {name: cache.made[name] for name in every} == dict.fromkeys(every, 1)
    assert cache.made["axes"] == 0
    # Nothing changed: nothing is made.
    build_layers(scene, VIEWPORT, curves=document.curves(), cache=cache,
                 revisions=document.revisions())
    assert set(cache.made.values()) == {0}
    # Another view: everything is made again.
    build_layers(scene, (300, 200), curves=document.curves(), cache=cache,
                 revisions=document.revisions())
    assert cache.made["curves"] == len(scene.curves)


def test_revisions_must_match_the_curves():
    scene = _scene(False)
    document = Document(scene)
    with pytest.raises(ValueError, match=r"revisions: expected one per curve \(6\)"):
        build_layers(scene, VIEWPORT, curves=document.curves(), cache=LayerCache(),
                     revisions=document.revisions()[:3])
