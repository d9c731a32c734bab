"""The command line of animation: ``animate -o path.glb|.csv|.json`` writes the animation
for other tools, ``speed`` draws the velocity graph (its line where the speed is, in
pixels: the DESIGN.md Catmull-Rom velocity at the keys, a constant-speed path flat)."""

from __future__ import annotations

import csv

import numpy as np
import pytest

from viewer.app.cli import main
from viewer.export.plots import SPEED_COLOR, speed_scene
from viewer.scene import Animation, Camera, CurveSpec, Scene, parse_color

KEYS = np.array([[0.0, 0.0], [1.0, 2.0], [3.0, 2.5], [4.0, 0.0], [6.0, 1.0]])
TIMES = np.array([0.0, 1.0, 1.5, 3.0, 4.0])


def timed_scene() -> Scene:
    return Scene(curves=[CurveSpec("catmull-rom", KEYS, times=TIMES)],
                 animation=Animation(rate=10.0))


def line_rows(image: np.ndarray, column: int) -> np.ndarray:
    """Rows (y up, pixel centres) where the graph's colour is in ``column``."""
    colour = np.array(parse_color(SPEED_COLOR)[:3]) * 255
    close = np.abs(image[:, column].astype(float) - colour).max(axis=1) < 60
    rows = np.nonzero(close)[0]
    return image.shape[0] - (rows + 0.5)


def test_speed_graph_passes_through_the_key_velocities(tmp_path):
    scene_file = tmp_path / "timed.json"
    timed_scene().save(scene_file)
    out = tmp_path / "speed.png"
    assert main(["speed", str(scene_file), "-o", str(out), "--size", "640x360"]) == 0
    from PIL import Image

    image = np.asarray(Image.open(out).convert("RGB"))
    _, labels = speed_scene(timed_scene(), (640, 360))
    velocity = (KEYS[2:] - KEYS[:-2]) / (TIMES[2:] - TIMES[:-2])[:, None]   # DESIGN.md
    for seconds, speed in zip(TIMES[1:-1], np.linalg.norm(velocity, axis=1), strict=True):
        x, y = labels["to_pixels"](seconds, speed)
        rows = line_rows(image, int(x))
        assert len(rows) and np.abs(rows - y).min() < 2.0, (seconds, rows, y)


def test_constant_speed_graph_is_flat(tmp_path):
    scene = Scene(curves=[CurveSpec("bezier", [[0, 0], [0, 90], [100, 90], [100, 0]])],
                  animation=Animation(duration=2.0))
    scene_file = tmp_path / "c.json"
    scene.save(scene_file)
    out = tmp_path / "c.png"
    assert main(["speed", str(scene_file), "-o", str(out)]) == 0
    from PIL import Image

    image = np.asarray(Image.open(out).convert("RGB"))
    graph, labels = speed_scene(scene)
    length = scene.curves[0].to_curve().arc_length()
    _, y = labels["to_pixels"](0.0, length / 2.0)
    x0, _, x1, _ = labels["plot"]
    for column in np.linspace(x0 + 5, x1 - 5, 9).astype(int):
        rows = line_rows(image, column)
        assert len(rows) and np.abs(rows - y).min() < 1.5


@pytest.mark.parametrize("suffix", [".glb", ".csv", ".json"])
def test_animate_writes_the_animation_for_other_tools(tmp_path, suffix, capsys):
    pytest.importorskip("pygltflib")
    scene = timed_scene()
    scene.curves.append(CurveSpec("b-spline", [[0, 0], [0.2, 0], [0.2, 0.2], [0, 0.2]],
                                  closed=True))
    scene.animation.object = {"curve": 1}
    scene.camera = Camera(mode="3d")
    scene_file = tmp_path / "s.json"
    scene.save(scene_file)
    out = tmp_path / f"path{suffix}"
    assert main(["animate", str(scene_file), "-o", str(out)]) == 0
    assert out.exists()
    if suffix == ".csv":
        with open(out, newline="") as stream:
            assert len(list(csv.reader(stream))) == 1 + 41      # 4 s at 10 per second
    assert f"wrote {out}" in capsys.readouterr().out


def test_animate_refuses_to_overwrite_its_scene(tmp_path, capsys):
    scene_file = tmp_path / "s.json"
    timed_scene().save(scene_file)
    assert main(["animate", str(scene_file), "-o", str(scene_file)]) == 2
    assert "that is the SCENE being read" in capsys.readouterr().err
