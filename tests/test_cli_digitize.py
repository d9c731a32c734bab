"""``splineview fit | simplify | import | trace`` through a small argparse parser of our own
(the handlers and ``add_parsers`` of viewer.app.commands_digitize), and its ``main``."""

from __future__ import annotations

import argparse
import json

import numpy as np
import pytest
from PIL import Image

from tests.test_fitting import polyline_distance
from viewer.app.commands_digitize import add_parsers, main
from viewer.scene import Scene


def parser() -> argparse.ArgumentParser:
    top = argparse.ArgumentParser(prog="splineview")
    add_parsers(top.add_subparsers(dest="command", required=True))
    return top


def run(*words: str) -> int:
    args = parser().parse_args([str(w) for w in words])
    return args.run(args)


@pytest.fixture
def circle_csv(tmp_path):
    a = np.linspace(0, 2 * np.pi, 400, endpoint=False)
    points = np.column_stack([np.cos(a), np.sin(a)]) * 100 + [150, 120]
    path = tmp_path / "circle.csv"
    np.savetxt(path, points, delimiter=",", header="x,y", comments="")
    return path, points


def test_fit_writes_a_scene_of_the_fitted_curve(circle_csv, tmp_path, capsys):
    path, points = circle_csv
    out = tmp_path / "fitted.json"
    assert run("fit", path, "--tolerance", "0.05", "--closed", "-o", out) == 0
    assert capsys.readouterr().out.startswith(f"wrote {out}: one bezier curve, 12 keys")
    (spec,) = Scene.load(out).curves
    assert spec.kind == "bezier" and spec.closed and len(spec.points) == 12
    assert polyline_distance(points, spec.to_curve().sample(256)).max() <= 0.05 + 1e-6


@pytest.mark.parametrize("kind", ["catmull-rom", "cardinal", "b-spline"])
def test_fit_other_kinds_and_the_default_output_name(circle_csv, kind):
    path, points = circle_csv
    extra = ["--tension", "0.3"] if kind == "cardinal" else []
    assert run("fit", path, "--kind", kind, "--tolerance", "0.1", "--closed", *extra) == 0
    (spec,) = Scene.load(path.with_suffix(".json")).curves
    assert spec.kind == kind and spec.closed
    if kind == "cardinal":
        assert spec.tension == 0.3
    assert polyline_distance(points, spec.to_curve().sample(256)).max() <= 0.1 + 1e-6


def test_fit_reads_npy_and_keeps_corners(tmp_path):
    square = np.array([[0, 0], [100, 0], [100, 100], [0, 100], [0, 0]], dtype=float)
    u = np.linspace(0, 1, 40, endpoint=False)[:, None]
    points = np.vstack([a + u * (b - a) for a, b in zip(square[:-1], square[1:], strict=True)])
    path = tmp_path / "square.npy"
    np.save(path, points)
    assert run("fit", path, "--closed", "--tolerance", "0.1") == 0
    (spec,) = Scene.load(tmp_path / "square.json").curves
    assert spec.to_curve().segments == 4
    assert (
        run(
            "fit",
            path,
            "--closed",
            "--tolerance",
            "0.5",
            "--corner-angle",
            "none",
            "-o",
            tmp_path / "round.json",
        )
        == 0
    )
    assert Scene.load(tmp_path / "round.json").curves[0].to_curve().segments > 4


def test_simplify_every_curve_keeps_the_looks(tmp_path, capsys):
    a = np.linspace(0, 2 * np.pi, 60, endpoint=False)
    ring = np.column_stack([np.cos(a), np.sin(a)]) * 80 + 100
    wave = np.column_stack([np.linspace(0, 300, 80), 40 * np.sin(np.linspace(0, 6, 80))])
    scene = Scene.from_points(ring, kind="catmull-rom", closed=True, color="#ff0000", width=5)
    scene.curves.append(replace_kind(scene.curves[0], wave))
    source = tmp_path / "scene.json"
    scene.save(source)
    assert run("simplify", source, "--tolerance", "0.2") == 0
    assert "140 keys →" in capsys.readouterr().out
    result = Scene.load(tmp_path / "scene-simplified.json")
    for old, new in zip(scene.curves, result.curves, strict=True):
        assert (new.color, new.width) == (old.color, old.width)
        assert len(new.points) < len(old.points)
        distance = polyline_distance(old.to_curve().sample(64), new.to_curve().sample(64))
        assert distance.max() <= 0.2 + 1e-6
    assert result.curves[1].kind == "bezier"  # a natural spline comes back as Bezier


def replace_kind(spec, points):
    from dataclasses import replace

    return replace(spec, kind="natural", points=points, closed=False, color="#00ff00")


def test_import_svg(tmp_path, capsys):
    drawing = tmp_path / "drawing.svg"
    drawing.write_text(
        '<svg xmlns="http://www.w3.org/2000/svg" width="200" height="100">'
        '<path d="M10,10 C50,90 150,90 190,10" stroke="#336699" stroke-width="3" fill="none"/>'
        '<rect x="20" y="20" width="30" height="30" rx="4" stroke="#000" fill="none"/></svg>'
    )
    assert run("import", drawing, "--size", "400x200") == 0
    assert capsys.readouterr().out.startswith(f"wrote {tmp_path / 'drawing.json'}: 2 Bezier")
    scene = Scene.load(tmp_path / "drawing.json")
    assert scene.size == (400, 200) and len(scene.curves) == 2
    path, rect = scene.curves
    np.testing.assert_allclose(path.points, [[10, 90], [50, 10], [150, 10], [190, 90]])
    assert path.color == "#336699" and path.width == 6.0  # twice the picture, twice as wide
    assert rect.closed


def test_trace_image(tmp_path):
    pixels = np.full((60, 90), 255, dtype=np.uint8)
    yy, xx = np.mgrid[:60, :90]
    pixels[np.hypot(xx - 45, yy - 30) < 20] = 0
    image = tmp_path / "disc.png"
    Image.fromarray(pixels).save(image)
    assert (
        run("trace", image, "--tolerance", "0.5", "--kind", "b-spline", "-o", tmp_path / "t.json")
        == 0
    )
    (spec,) = Scene.load(tmp_path / "t.json").curves
    assert spec.kind == "b-spline" and spec.closed
    radius = np.hypot(*(spec.to_curve().sample(32) - [45, 59 - 30]).T)
    assert np.abs(radius - 19.5).max() < 1.0


def test_the_scene_files_are_valid_json_scenes(circle_csv, tmp_path):
    path, _ = circle_csv
    run("fit", path, "-o", tmp_path / "a.json")
    document = json.loads((tmp_path / "a.json").read_text())
    assert document["version"] >= 1 and document["curves"][0]["kind"] == "bezier"


# -- errors: one line, exit code 2 -------------------------------------------------------------


@pytest.mark.parametrize(
    "words, message",
    [
        (["fit", "missing.csv"], "missing.csv: cannot read"),
        (["fit", "{csv}", "--tolerance", "0"], "argument --tolerance: expected a number > 0"),
        (["fit", "{csv}", "--kind", "natural"], "argument --kind: invalid choice"),
        (["fit", "{csv}", "-o", "{csv}"], "that is the file being read"),
        (["fit", "{csv}", "-o", "out.png"], "scenes are written as JSON"),
        (["fit", "{two}", "--closed"], "two.csv: points: a closed fit needs at least 3"),
        (["simplify", "{csv}"], "the following arguments are required: --tolerance"),
        (["import", "missing.svg"], "missing.svg: cannot read"),
        (["import", "{csv}"], "not valid XML"),
        (["trace", "{csv}"], "not an image: Pillow recognises none of its image formats"),
        (["trace", "{png}", "--threshold", "1.5"], "expected a grey level in (0, 1)"),
        (["trace", "{png}", "--corner-angle", "200"], "expected degrees in (0, 180)"),
    ],
)
def test_errors_are_one_line_with_exit_code_2(circle_csv, tmp_path, capsys, words, message):
    path, _ = circle_csv
    two = tmp_path / "two.csv"
    two.write_text("0,0\n1,1\n")
    png = tmp_path / "blank.png"
    Image.fromarray(np.eye(9, dtype=np.uint8) * 255).save(png)
    names = {"csv": path, "two": two, "png": png}
    words = [w.format(**{k: str(v) for k, v in names.items()}) for w in words]
    try:
        code = main(words)
    except SystemExit as exit_:  # argparse: a bad option
        code = exit_.code
    assert code == 2
    err = capsys.readouterr().err
    assert err.startswith("splineview: error: ") and err.count("\n") == 1
    assert message in err
    assert "Traceback" not in err


def test_usage_errors_exit_2(capsys):
    with pytest.raises(SystemExit) as caught:
        main(["fit"])
    assert caught.value.code == 2
    assert capsys.readouterr().err.count("\n") == 1
