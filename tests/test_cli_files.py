"""What the command line writes, and what it says when it cannot (issue 17), through the real
``python -m viewer`` in a subprocess: exit codes, the one stderr line, the files on disk."""

from __future__ import annotations

import json
import os
import pty
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from tests.test_fitting import ampersand_outline, measured_deviation

ROOT = Path(__file__).resolve().parent.parent
KEYS = "x,y\n0,0\n10,20\n30,20\n40,0\n50,10\n"


def run(*args: object, cwd: Path = ROOT) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "viewer", *map(str, args)], cwd=cwd,
                          capture_output=True, text=True, check=False, timeout=120)


def one_error_line(result: subprocess.CompletedProcess) -> str:
    assert result.returncode == 2, (result.returncode, result.stdout, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("splineview: error: "), lines[0]
    return lines[0].removeprefix("splineview: error: ")


@pytest.fixture
def inputs(tmp_path):
    """One input of each digitizing command, and the default output each writes."""
    (tmp_path / "precious.csv").write_text(KEYS)
    (tmp_path / "precious.svg").write_text(
        '<svg xmlns="http://www.w3.org/2000/svg" width="100" height="80">'
        '<path d="M 10 10 C 20 60 60 60 90 10" stroke="black" fill="none"/></svg>')
    image = np.full((60, 80), 255, np.uint8)
    image[20:40, 20:60] = 0
    Image.fromarray(image).save(tmp_path / "precious.png")
    scene = {"version": 1, "curves": [{"kind": "catmull-rom",
                                      "points": [[0, 0], [10, 20], [30, 20], [40, 0]]}]}
    (tmp_path / "scene.json").write_text(json.dumps(scene))
    return tmp_path


COMMANDS = [
    (["fit", "precious.csv", "--tolerance", "1"], "precious.json"),
    (["import", "precious.svg"], "precious.json"),
    (["trace", "precious.png"], "precious.json"),
    (["simplify", "scene.json", "--tolerance", "1"], "scene-simplified.json"),
]


@pytest.mark.parametrize("words, default", COMMANDS, ids=[c[0][0] for c in COMMANDS])
def test_an_existing_default_output_is_kept_unless_forced_or_named(inputs, words, default):
    target = inputs / default
    target.write_text("precious")
    message = one_error_line(run(*words, cwd=inputs))
    assert message == (f"{default} exists already; pass --force to replace it (or name the "
                       "output with -o)")
    assert target.read_text() == "precious"
    forced = run(*words, "--force", cwd=inputs)
    assert forced.returncode == 0, forced.stderr
    assert json.loads(target.read_text())["curves"]
    target.write_text("precious")
    named = run(*words, "-o", default, cwd=inputs)
    assert named.returncode == 0, named.stderr
    assert json.loads(target.read_text())["curves"]


@pytest.mark.parametrize("words, example", [
    (["render", "scene.json"], "scene.png"), (["export", "scene.json"], "scene.svg"),
    (["animate", "scene.json"], "scene.gif"), (["basis", "cardinal"], "picture.png"),
    (["fit", "precious.csv"], "precious.json"), (["simplify", "scene.json", "--tolerance", "1"],
                                                 "scene.json")])
def test_output_naming_a_folder_says_so(inputs, words, example):
    (inputs / "out").mkdir()
    message = one_error_line(run(*words, "-o", "out", cwd=inputs))
    what = "scene file" if words[0] in ("fit", "simplify") else "file"
    assert message == (f"out: that is a folder; name the {what} to write in it "
                       f"(-o {os.path.join('out', example)})")
    assert list((inputs / "out").iterdir()) == []


def test_an_image_output_needs_an_image_extension(inputs):
    message = one_error_line(run("render", "scene.json", "-o", "picture", cwd=inputs))
    assert message == "picture: no extension; name the image file .png, .jpg, ... (-o picture.png)"
    assert not (inputs / "picture").exists()


@pytest.mark.parametrize("typo, command", [("rendr", "render"), ("simplfy", "simplify"),
                                           ("chek", "check")])
def test_a_mistyped_command_is_named_with_a_suggestion(tmp_path, typo, command):
    message = one_error_line(run(typo, "x.json", cwd=tmp_path))
    assert message.startswith(f"unknown command '{typo}'; did you mean '{command}'?")


def test_a_scene_file_named_like_a_command_is_still_opened(tmp_path):
    # A real file wins over a near-miss command name (no display: rendered offscreen).
    (tmp_path / "rendr").write_text(json.dumps(
        {"version": 1, "curves": [{"kind": "bezier", "points": [[0, 0], [1, 1], [2, 1], [3, 0]]}]}))
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    result = subprocess.run([sys.executable, "-m", "viewer", "rendr"], cwd=tmp_path, env=env,
                            capture_output=True, text=True, check=False, timeout=120)
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "splineview-demo.png").exists()


@pytest.mark.parametrize("content, said", [
    (b"hello, not an image\n", "it is text starting 'hello, not an image'"),
    (b"", "the file is empty"),
    (b"\x89PNG\r\n\x1a\nbroken", "it starts with the bytes 89 50 4e 47 0d 0a 1a 0a"),
])
def test_trace_of_a_file_that_is_no_image_says_so(tmp_path, content, said):
    (tmp_path / "drawing.png").write_bytes(content)
    message = one_error_line(run("trace", "drawing.png", cwd=tmp_path))
    assert message == ("drawing.png: not an image: Pillow recognises none of its image formats "
                       f"in it ({said})")
    assert "BytesIO" not in message
    assert not (tmp_path / "drawing.json").exists()


def test_animate_checks_its_output_can_be_written_before_drawing(tmp_path):
    # A scene no picture can be made of: the output's folder is refused first, so it is
    # checked before anything is rendered.
    scene = tmp_path / "far.json"
    scene.write_text(json.dumps({"version": 1, "size": [60, 40], "curves": [
        {"kind": "catmull-rom", "points": [[0, 0], [1, 1], [2, 0], [1e39, 5]]}]}))
    message = one_error_line(run("animate", scene, "-o", tmp_path / "missing" / "a.gif"))
    assert message == (f"{tmp_path / 'missing' / 'a.gif'}: cannot write there "
                       f"({tmp_path / 'missing'}: No such file or directory)")
    assert not (tmp_path / "missing").exists()
    assert not list(tmp_path.glob("**/.splineview-*"))


def test_animate_progress_bar_only_on_a_terminal(tmp_path):
    (tmp_path / "keys.csv").write_text(KEYS)
    words = ["animate", "keys.csv", "--frames", "4", "--size", "60x40", "-o", "a.gif"]
    piped = run(*words, cwd=tmp_path)
    assert piped.returncode == 0 and piped.stderr == "", piped.stderr
    leader, follower = pty.openpty()
    try:
        result = subprocess.run([sys.executable, "-m", "viewer", *words, "--fps", "4"],
                                cwd=tmp_path, stdout=subprocess.PIPE, stderr=follower,
                                check=False, timeout=120)
        os.close(follower)
        seen = b""
        while True:
            try:
                chunk = os.read(leader, 4096)
            except OSError:  # the terminal's other end is closed: all read
                break
            if not chunk:
                break
            seen += chunk
    finally:
        os.close(leader)
    assert result.returncode == 0
    assert b"a.gif [" in seen and b"] 4/4" in seen
    with Image.open(tmp_path / "a.gif") as image:
        assert image.n_frames == 4


def _glyph_outline(tmp_path: Path) -> tuple[Path, np.ndarray]:
    """DejaVu Serif Italic "&" (tests.test_fitting.ampersand_outline) as a points file."""
    outline = ampersand_outline()
    csv = tmp_path / "amp.csv"
    np.savetxt(csv, outline, delimiter=",")
    return csv, np.loadtxt(csv, delimiter=",")


def _measured_deviation(points: np.ndarray, scene_file: Path, tolerance: float) -> float:
    from viewer.scene import Scene

    (spec,) = Scene.load(scene_file).curves
    return measured_deviation(spec.to_curve(), points, tolerance)


@pytest.mark.parametrize("kind", ["bezier", "catmull-rom", "cardinal", "b-spline"])
def test_fit_of_a_glyph_reports_its_true_deviation_or_fails(tmp_path, kind):
    csv, outline = _glyph_outline(tmp_path)
    result = run("fit", csv, "--closed", "--kind", kind, "--tolerance", "2",
                 "-o", tmp_path / "amp.json")
    if result.returncode == 0:
        reported = float(result.stdout.split("deviation ")[1].split(" ")[0])
        measured = _measured_deviation(outline, tmp_path / "amp.json", 2.0)
        assert measured <= 2.0 + 1e-6
        assert abs(reported - measured) <= 0.01 * 2.0, (reported, measured)
    else:
        message = one_error_line(result)
        assert message.startswith(f"{csv}: the {kind} fit misses --tolerance 2: a point is ")
        assert not (tmp_path / "amp.json").exists()
    if kind == "bezier":
        assert result.returncode == 0, result.stderr


def test_simplify_never_adds_keys_and_keeps_what_it_cannot_improve(tmp_path):
    rng = np.random.default_rng(17)
    walk = np.cumsum(rng.normal(size=(42, 2)) * 20, axis=0)
    scene = {"version": 1, "curves": [
        {"kind": "kochanek-bartels", "points": walk.tolist(), "tension": 0.3, "bias": -0.2},
        {"kind": "catmull-rom", "points": [[0, 0], [1e-9, 0], [1, 1]]},
        # Renders; its samples at tolerance / 10 are its 3 keys, 2 of them one point (the
        # refit refused it: "only 2 distinct of 3 points").
        {"kind": "catmull-rom", "closed": True, "points": [[10, 10], [10, 10], [10.01, 10.01]]}]}
    (tmp_path / "walk.json").write_text(json.dumps(scene))
    assert run("render", "walk.json", "-o", "walk.png", cwd=tmp_path).returncode == 0
    result = run("simplify", "walk.json", "--tolerance", "0.5", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    out = json.loads((tmp_path / "walk-simplified.json").read_text())
    for before, after in zip(scene["curves"], out["curves"], strict=True):
        assert len(after["points"]) <= len(before["points"])
    assert out["curves"][2]["points"] == scene["curves"][2]["points"]
    # Kept as it was, every field: the tension and bias too.
    assert out["curves"][0]["kind"] == "kochanek-bartels"
    assert out["curves"][0]["tension"] == 0.3 and out["curves"][0]["bias"] == -0.2


TENSION_1E300 = ("curves[0].tension: 1e+300 makes the curve's tangents 2.5e+302 units long, "
                 "beyond the GPU's float32 range (1e+36)")


@pytest.mark.parametrize("command, suffix, curve, camera, expected", [
    ("render", ".png", {"kind": "cardinal", "tension": 1e300}, None, TENSION_1E300),
    ("export", ".svg", {"kind": "cardinal", "tension": 1e300}, None, TENSION_1E300),
    ("render", ".png", {"kind": "kochanek-bartels", "tension": 1e300, "bias": 1e300}, None,
     "curves[0].tension: 1e+300 makes the curve's tangents overflow float64"),
    ("render", ".png", {"kind": "kochanek-bartels", "bias": [0, 0, 1e40, 0]}, None,
     "curves[0].bias[2]: 1e+40 makes the curve's tangents"),
    ("render", ".png", {"kind": "catmull-rom", "scale": 1e-300}, [0, 0, 8e-300, 6e-300],
     "camera.bounds: the view frames so small a part of the scene that it scales it by"),
    ("export", ".svg", {"kind": "catmull-rom", "scale": 1e-300}, [0, 0, 8e-300, 6e-300],
     "camera.bounds: the view frames so small a part of the scene that it scales it by"),
])
def test_unrepresentable_parameters_and_views_are_refused_naming_the_field(
        tmp_path, command, suffix, curve, camera, expected):
    curve = dict(curve)
    scale = curve.pop("scale", 1.0)
    points = (np.array([[100, 100], [300, 450], [500, 150], [600, 5]]) * scale).tolist()
    scene = {"version": 1, "size": [120, 90], "curves": [{**curve, "points": points}]}
    if camera:
        scene["camera"] = {"mode": "2d", "bounds": camera}
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(scene))
    output = tmp_path / f"out{suffix}"
    message = one_error_line(run(command, path, "-o", output))  # no warning line either
    assert message.startswith(f"{path}: {expected}"), message
    assert not output.exists()


def test_a_large_but_drawable_tension_still_renders(tmp_path):
    path = tmp_path / "scene.json"
    path.write_text(json.dumps({"version": 1, "size": [60, 40], "curves": [
        {"kind": "cardinal", "tension": 1e7, "points": [[0, 0], [1, 1], [2, 0], [3, 1]]}]}))
    result = run("render", path, "-o", tmp_path / "out.png")
    assert result.returncode == 0 and result.stderr == "", result.stderr
