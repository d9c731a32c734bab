"""The document: what changed in a scene's plain data is found exactly, built forms follow
their specs, the loader's validation build is kept, saving checks only what changed, and
the editor's undo holds the specs an edit replaced."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from viewer.app.editor import LEFT, Editor
from viewer.document import Document
from viewer.scene import Camera, CurveSpec, Scene, SceneError


def _scene() -> Scene:
    rng = np.random.default_rng(3)
    return Scene(size=(200, 150), camera=Camera(bounds=(0, 0, 200, 150)), curves=[
        CurveSpec("catmull-rom", rng.uniform(0, 150, (6, 2)), alpha=0.5),
        CurveSpec("kochanek-bartels", rng.uniform(0, 150, (5, 2)),
                  tension=np.array([0.0, 0.2, -0.3, 0.1, 0.0])),
        CurveSpec("hermite", rng.uniform(0, 150, (4, 2)), tangents=rng.normal(0, 20, (4, 2))),
        CurveSpec("bezier", rng.uniform(0, 150, (7, 2)), color="#ff0000"),
    ])


def _same_curve(document: Document, scene: Scene) -> None:
    """Every built curve is the one its spec builds now (its samples, exactly)."""
    assert len(document.curves()) == len(scene.curves)
    for built, spec in zip(document.curves(), scene.curves, strict=True):
        np.testing.assert_array_equal(built.sample(8), spec.to_curve().sample(8))


def test_nothing_changed_is_an_empty_dict():
    scene = _scene()
    document = Document(scene)
    assert document.update() == {}
    _same_curve(document, scene)
    revisions = document.revisions()
    assert document.update() == {} and (document.revisions() == revisions).all()


def test_keys_written_in_place_are_found_with_their_indices():
    scene = _scene()
    document = Document(scene)
    before = document.curve(0)
    scene.curves[0].points[4] = (10.0, 20.0)
    scene.curves[3].points[[1, 2], 0] += 1.0
    assert document.update() == {0: (4,), 3: (1, 2)}
    assert document.curve(0) is not before
    _same_curve(document, scene)
    assert document.changes_since(np.zeros(4, dtype=np.int64))[0] is None


def test_every_field_set_is_found():
    scene = _scene()
    document = Document(scene)
    edits = [
        (0, "alpha", 0.0), (0, "color", "#00ff00"), (1, "bias", 0.4), (2, "closed", True),
        (3, "width", 7.0), (0, "points", scene.curves[0].points[:5].copy()),
        (3, "kind", "b-spline"), (0, "name", "a"),
    ]
    for index, name, value in edits:
        setattr(scene.curves[index], name, value)
        assert document.update() == {index: None}, name
        _same_curve(document, scene)


def test_arrays_beside_the_keys_written_in_place_are_found():
    scene = _scene()
    document = Document(scene)
    scene.curves[1].tension[2] = 0.9
    assert document.update() == {1: None}
    scene.curves[2].tangents[0, 1] = -5.0
    assert document.update() == {2: None}
    _same_curve(document, scene)


def test_list_edits_are_found_and_unchanged_curves_stay_built():
    scene = _scene()
    document = Document(scene)
    kept = document.curve(3)
    scene.curves.append(CurveSpec("b-spline", [[0, 0], [50, 80], [100, 0], [150, 80]]))
    assert document.update() == {4: None}
    scene.curves.insert(0, CurveSpec("natural", [[0, 0], [40, 40], [80, 0]]))
    changes = document.update()
    assert set(changes) == {0, 1, 2, 3, 4, 5} and all(v is None for v in changes.values())
    assert document.curve(4) is kept        # moved, not rebuilt
    del scene.curves[2]
    scene.curves.reverse()
    document.update()
    _same_curve(document, scene)
    scene.curves[1] = copy.deepcopy(scene.curves[1])
    scene.curves[1].points[0] += 3.0     # written in the new spec as it comes in
    assert document.update() == {1: None}
    scene.curves = [scene.curves[0]]
    document.update()
    _same_curve(document, scene)


def test_a_key_written_in_place_while_the_list_changes_is_found():
    scene = _scene()
    document = Document(scene)
    scene.curves[2].points[1] += 4.0
    scene.curves.append(CurveSpec("bezier", [[0, 0], [1, 2], [3, 2], [4, 0]]))
    assert set(document.update()) == {2, 4}
    _same_curve(document, scene)


def test_nan_keys_are_not_changes_forever():
    scene = _scene()
    document = Document(scene)
    scene.curves[3].points[0, 0] = np.nan
    assert document.update() == {3: (0,)}
    assert document.update() == {}


def test_the_loaders_validation_build_is_kept_unless_the_spec_changed():
    text = _scene().dumps()
    scene = Scene.loads(text)
    document = Document(scene)
    assert all(obj.is_built for obj in document.objects)
    assert all(obj.validated == obj.revision for obj in document.objects)
    _same_curve(document, scene)
    # A field set, or a key written, after loading: that curve is built again.
    scene = Scene.loads(text)
    scene.curves[0].alpha = 1.0
    scene.curves[3].points[2] += 1.0
    document = Document(scene)
    assert [obj.is_built for obj in document.objects] == [False, True, True, False]
    _same_curve(document, scene)


def test_saving_writes_what_the_scene_writes_and_checks_what_changed(tmp_path):
    scene = _scene()
    document = Document(scene)
    document.save(tmp_path / "a.json")
    scene.save(tmp_path / "b.json")
    assert (tmp_path / "a.json").read_bytes() == (tmp_path / "b.json").read_bytes()
    assert all(obj.validated == obj.revision for obj in document.objects)
    scene.curves[2].width = -1.0
    with pytest.raises(SceneError, match=r"curves\[2\]\.width: expected a number > 0"):
        document.save(tmp_path / "a.json")
    scene.curves[2].width = 2.0
    scene.curves[3].points = scene.curves[3].points[:5]   # 3k+1 Bezier points: 5 is not
    with pytest.raises(SceneError, match=r"curves\[3\]"):
        document.dumps()
    scene.curves[3].points = scene.curves[3].points[:4]
    scene.animation.curve = 9
    with pytest.raises(SceneError, match=r"animation\.curve: curve 9 does not exist"):
        document.dumps()
    scene.animation.curve = 3
    assert Scene.loads(document.dumps()) == scene


def test_undo_holds_the_specs_an_edit_replaced():
    scene = Scene(size=(100, 100), camera=Camera(bounds=(0, 0, 100, 100)),
                  curves=[CurveSpec("catmull-rom", [[10, 10], [50, 90], [90, 10]]),
                          CurveSpec("bezier", [[10, 50], [30, 70], [60, 70], [90, 50]])])
    editor = Editor(scene)
    original = scene.curves[0]
    before = original.points.copy()
    editor.mouse_down(50, 10, LEFT, time=0.0)
    for step in range(1, 4):
        editor.mouse_move(50 + 3 * step, 10 + 2 * step)
    editor.mouse_up(59, 16, LEFT)
    moved = scene.curves[0].points.copy()
    assert not np.array_equal(moved, before)
    np.testing.assert_array_equal(original.points, before)   # the held spec is untouched
    assert scene.curves[1] is editor.history.undo_stack[-1].state[0][1]   # shared, not copied
    editor.undo()
    np.testing.assert_array_equal(scene.curves[0].points, before)
    _same_curve(editor.document, scene)
    editor.redo()
    np.testing.assert_array_equal(scene.curves[0].points, moved)
    _same_curve(editor.document, scene)


def test_the_text_kept_per_curve_is_the_scenes_own_after_every_edit():
    scene = _scene()
    document = Document(scene)
    assert document.dumps() == scene.dumps()
    edits = [
        lambda: scene.curves[0].points.__setitem__(2, (1.5, 2.5)),
        lambda: setattr(scene.curves[1], "bias", 0.25),
        lambda: scene.curves[1].tension.__setitem__(0, -0.5),
        lambda: setattr(scene.curves[3], "name", "curve ü"),
        lambda: scene.curves.append(CurveSpec("natural", np.random.default_rng(2).uniform(
            0, 1, (40, 3)))),
        lambda: scene.curves.pop(0),
        lambda: setattr(scene, "background", "#000000"),
    ]
    for edit in edits:
        edit()
        assert document.dumps() == scene.dumps()


def test_surfaces_are_tracked_too_and_move_the_documents_revision():
    from viewer.scene.model import SurfaceSpec

    scene = _scene()
    x, y = np.mgrid[0:4, 0:4].astype(float)
    scene.surfaces.append(SurfaceSpec(net=np.dstack([x, y, x * y])))
    document = Document(scene)
    revision = document.revision
    assert document.update() == {} and document.revision == revision
    scene.surfaces[0].net[1, 2, 2] = 5.0           # written in place
    document.update()
    assert document.revision != revision
    revision = document.revision
    scene.surfaces[0].color = "#ff0000"
    document.update()
    assert document.revision != revision
    surfaces = document._collections["surfaces"].objects[0].built
    assert surfaces[0].patches == (1, 1)
