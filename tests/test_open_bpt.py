"""``splineview model.bpt`` and ``splineview render model.bpt``: a patch model opens as a
scene directly, the same scene ``splineview import`` writes (issue 20)."""

from __future__ import annotations

import shutil

import numpy as np
import pytest
from PIL import Image

from viewer.app.cli import main
from viewer.app.editor.facade import Editor
from viewer.scene import Scene
from viewer.scene.opening import load_scene


def _raw_points(path) -> np.ndarray:
    rows = [line.split() for line in path.read_text().splitlines()]
    return np.array([row for row in rows if len(row) == 3], dtype=float)


def test_a_bpt_file_loads_as_the_scene_import_writes(shared_data, tmp_path, capsys):
    scene = load_scene(str(shared_data / "teapot.bpt"))
    [spec] = scene.surfaces
    assert spec.kinds == ("bezier", "bezier") and spec.name == "teapot"
    np.testing.assert_array_equal(spec.patches.reshape(-1, 3),
                                  _raw_points(shared_data / "teapot.bpt"))
    assert scene.camera.mode == "3d" and scene.camera.up == (0.0, 0.0, 1.0)
    assert main(["import", str(shared_data / "teapot.bpt"), "-o", str(tmp_path / "t.json")]) == 0
    assert Scene.load(tmp_path / "t.json") == scene
    assert "1 surface of 32 Bezier patches (800 × 600)" in capsys.readouterr().out


def test_render_draws_a_bpt_file_as_its_imported_scene(shared_data, tmp_path):
    model = shared_data / "teacup.bpt"
    assert main(["render", str(model), "-o", str(tmp_path / "direct.png"),
                 "--size", "240x180"]) == 0
    assert main(["import", str(model), "-o", str(tmp_path / "teacup.json")]) == 0
    assert main(["render", str(tmp_path / "teacup.json"), "-o", str(tmp_path / "imported.png"),
                 "--size", "240x180"]) == 0
    direct, imported = (np.asarray(Image.open(tmp_path / f"{name}.png").convert("RGB"))
                        for name in ("direct", "imported"))
    assert direct.shape == (180, 240, 3)
    assert np.array_equal(direct, imported)
    background = direct[0, 0]
    assert (direct != background).any(axis=2).mean() > 0.1      # the cup is drawn


def test_the_window_opens_a_bpt_file_and_saves_it_beside_as_json(shared_data, tmp_path):
    model = tmp_path / "teaspoon.bpt"
    shutil.copy(shared_data / "teaspoon.bpt", model)
    editor = Editor(Scene.demo(), tmp_path / "demo.json")
    assert editor.open(model), editor.error
    assert editor.path == tmp_path / "teaspoon.json"
    assert editor.scene.surfaces[0].patches.shape == (16, 4, 4, 3) and not editor.scene.curves
    editor.save()
    assert Scene.load(tmp_path / "teaspoon.json") == load_scene(str(model))
    assert model.read_bytes() == (shared_data / "teaspoon.bpt").read_bytes()


def test_bpt_errors_name_the_file_and_line(tmp_path):
    bad = tmp_path / "bad.bpt"
    bad.write_text("1\n3 3\n" + "0 0 0\n" * 7 + "0 x 0\n" + "0 0 0\n" * 8)
    with pytest.raises(ValueError, match=r"bad\.bpt:10: patch 0 point 7"):
        load_scene(str(bad))
    with pytest.raises(ValueError, match=r"--kind is for points files .*bad\.bpt is a patch "
                                         r"model"):
        load_scene(str(bad), kind="natural")
    assert main(["render", str(bad), "-o", str(tmp_path / "bad.png")]) != 0
    assert not (tmp_path / "bad.png").exists()
