"""The splineview command line: every subcommand's output, exit codes, one-line errors."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from viewer.app.cli import main
from viewer.gl.renderer import render
from viewer.scene import Scene

ROOT = Path(__file__).resolve().parent.parent
DATA = Path(__file__).parent / "data"
KEYS = "x,y\n0,0\n10,20\n30,20\n40,0\n"


@pytest.fixture
def keys_csv(tmp_path):
    path = tmp_path / "keys.csv"
    path.write_text(KEYS)
    return path


def test_render_matches_the_library_render(tmp_path, capsys):
    out = tmp_path / "out.png"
    assert main(["render", str(DATA / "hermite.json"), "-o", str(out), "--size", "320x240"]) == 0
    assert f"wrote {out} (320 × 240)" in capsys.readouterr().out
    expected = np.asarray(render(Scene.load(DATA / "hermite.json"), (320, 240)))
    np.testing.assert_array_equal(np.asarray(Image.open(out).convert("RGB")), expected)


def test_render_points_file_with_kind(tmp_path, keys_csv):
    out = tmp_path / "k.png"
    assert main(["render", str(keys_csv), "--kind", "b-spline", "-o", str(out)]) == 0
    points = np.array([[0, 0], [10, 20], [30, 20], [40, 0]], dtype=float)
    expected = render(Scene.from_points(points, kind="b-spline"))
    np.testing.assert_array_equal(np.asarray(Image.open(out).convert("RGB")),
                                  np.asarray(expected))


def test_bare_command_without_display_renders_the_demo(tmp_path, monkeypatch, capsys):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.chdir(tmp_path)
    assert main([]) == 0
    out = capsys.readouterr().out
    assert "no display" in out and "splineview-demo.png" in out
    with Image.open(tmp_path / "splineview-demo.png") as image:
        assert image.size == Scene.demo().size


def test_export_animate_basis_compare_write_their_files(tmp_path, keys_csv, capsys):
    svg, gif = tmp_path / "h.svg", tmp_path / "h.gif"
    basis, compare = tmp_path / "b.png", tmp_path / "c.png"
    assert main(["export", str(DATA / "hermite.json"), "-o", str(svg)]) == 0
    assert svg.read_text().lstrip().startswith("<?xml")
    assert main(["animate", str(keys_csv), "-o", str(gif), "--frames", "5", "--fps", "5",
                 "--size", "120x90"]) == 0
    with Image.open(gif) as image:
        assert (image.n_frames, image.size) == (5, (120, 90))
    assert capsys.readouterr().err == ""   # no progress bar when stderr is no terminal
    assert main(["basis", "kochanek-bartels", "--tension", "0.5", "--continuity", "-1",
                 "-o", str(basis), "--size", "400x300"]) == 0
    assert Image.open(basis).size == (400, 300)
    assert main(["compare", str(keys_csv), "--tensions", "0,0.5,1", "-o", str(compare),
                 "--panel-size", "100x80"]) == 0
    assert Image.open(compare).size == (300, 80)


def test_check_exit_codes(capsys):
    assert main(["check", str(DATA / "continuity_ok.json")]) == 0
    assert main(["check", str(DATA / "continuity_fails.json")]) == 1
    assert "below" in capsys.readouterr().out


@pytest.mark.parametrize("argv, message", [
    (["check", "{missing}"], "cannot read: No such file or directory"),
    (["render", str(DATA / "bad_scenes" / "coordinate_nan.json")],
     "curves[0].points[1][1]: expected a finite number, got NaN"),
    (["render", "-o", "/nonexistent-folder/x.png"], "No such file or directory"),
    (["render", "-o", "{tmp}/x.unknown"], "x.unknown: '.unknown' is no image type Pillow"),
    (["basis", "bezier", "--tension", "0.5"], "--tension: the bezier basis takes no parameters"),
    (["render", str(DATA / "hermite.json"), "--kind", "natural"], "--kind is for points files"),
    (["animate", str(DATA / "hermite.json"), "-o", "{tmp}/x.png"], "expected a .gif or .mp4"),
    (["compare", str(DATA / "hermite.json"), "--kinds", "natural,nurbs"],
     "kinds[1]: unknown kind 'nurbs'"),
    (["render", "{points_bad}"], "keys.csv:3:"),
])
def test_user_errors_are_one_line_with_exit_2(tmp_path, capsys, argv, message):
    bad_points = tmp_path / "keys.csv"
    bad_points.write_text("x,y\n0,0\n1,abc\n")
    argv = [a.format(missing=tmp_path / "missing.json", tmp=tmp_path, points_bad=bad_points)
            for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("splineview: error: "), err
    assert message in err
    assert "Traceback" not in err


@pytest.mark.parametrize("argv", [["render", "--size", "10"], ["animate", "x.json",
                                                                 "--frames", "0"],
                                  ["basis", "spiral"], ["compare", "a.csv", "--kinds", "a",
                                                        "--tensions", "0"]])
def test_bad_options_exit_2_with_usage(capsys, argv):
    with pytest.raises(SystemExit) as exit_info:
        main(argv)
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert "usage:" in err and "error:" in err and "Traceback" not in err


def test_python_dash_m_viewer_runs_the_cli(tmp_path):
    done = subprocess.run([sys.executable, "-m", "viewer", "check",
                           str(DATA / "continuity_fails.json")], cwd=ROOT,
                          capture_output=True, text=True, check=False)
    assert done.returncode == 1 and "below" in done.stdout
    done = subprocess.run([sys.executable, "-m", "viewer", "check", str(tmp_path / "no.json")],
                          cwd=ROOT, capture_output=True, text=True, check=False)
    assert done.returncode == 2 and done.stderr.count("\n") == 1


def test_no_opengl_gives_one_clear_line_and_exit_2(tmp_path):
    """A machine without a usable EGL driver: glvnd finds no vendor library."""
    import os

    environment = dict(os.environ, __EGL_VENDOR_LIBRARY_FILENAMES=str(tmp_path / "none.json"))
    done = subprocess.run(
        [sys.executable, "-m", "viewer", "render", "-o", str(tmp_path / "out.png")],
        capture_output=True,
        text=True,
        env=environment,
        check=False,
    )
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1, done.stderr
    assert "OpenGL" in lines[0] and "apt-get install libegl1" in lines[0]
    assert "Traceback" not in done.stderr
    assert not (tmp_path / "out.png").exists()


# ------------------------------------------------------------------ papercuts (issue 13)


@pytest.mark.parametrize("spelling", [["--tensions", "-0.5,0,0.5"], ["--tensions=-0.5,0,0.5"]])
def test_negative_looking_values_parse(tmp_path, keys_csv, capsys, spelling):
    out = tmp_path / "c.png"
    assert main(["compare", str(keys_csv), *spelling, "-o", str(out),
                 "--panel-size", "100x80"]) == 0
    assert Image.open(out).size == (300, 80)


@pytest.mark.parametrize("spelling", [["--size", "-5x10"], ["--size=-5x10"]])
def test_negative_size_gets_its_own_message(capsys, spelling):
    with pytest.raises(SystemExit) as exit_info:
        main(["render", *spelling])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert err == ("splineview: error: render: argument --size: expected sides of 1 to 16384 "
                   "pixels, got '-5x10' (usage: splineview render --help)\n")


def test_export_refuses_an_output_that_is_not_svg(tmp_path, capsys):
    out = tmp_path / "out.png"
    assert main(["export", str(DATA / "hermite.json"), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "export writes SVG; name the output file .svg" in err
    assert not out.exists()


def test_unknown_extension_lists_the_known_ones(tmp_path, capsys):
    path = tmp_path / "pts.xyz"
    path.write_text("0 0\n1 1\n")
    assert main(["render", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"splineview: error: {path}: unknown file type '.xyz'; expected "
                          ".json (scene), .csv, .tsv, .txt, .npy (points)")
    assert "invalid JSON" not in err


def test_points_file_errors_name_the_file(tmp_path, capsys):
    path = tmp_path / "five.csv"
    path.write_text("0,0\n1,1\n2,0\n3,1\n4,0\n")
    assert main(["check", str(path), "--kind", "bezier"]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"splineview: error: {path}: curves[0].points: a Bezier spline needs")
    assert "<points>" not in err


@pytest.mark.parametrize("argv", [
    ["render", "--size", "10"], ["animate", "x.json", "--frames", "0"], ["basis", "spiral"],
    ["compare", "a.csv", "--kinds", "a", "--tensions", "0"], ["render", "--nope"],
    ["check"], ["export"], ["--nope"], ["render", "--kind"], ["animate", "x", "--fps", "x"],
])
def test_argparse_errors_are_one_line(capsys, argv):
    with pytest.raises(SystemExit) as exit_info:
        main(argv)
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("splineview: error: "), err
    assert "(usage: splineview" in err


@pytest.mark.parametrize("argv", [["export", "{svg}"], ["render", "{json}", "-o", "{json}"],
                                  ["animate", "{json}", "-o", "{json}"]])
def test_the_output_never_overwrites_the_scene(tmp_path, capsys, monkeypatch, argv):
    svg, scene = tmp_path / "drawing.svg", tmp_path / "scene.json"
    svg.write_text('<svg xmlns="http://www.w3.org/2000/svg" width="60" height="40">'
                   '<path d="M5,5 Q30,35 55,5" stroke="red"/></svg>')
    scene.write_bytes((DATA / "hermite.json").read_bytes())
    before = svg.read_bytes(), scene.read_bytes()
    monkeypatch.chdir(tmp_path)
    argv = [a.format(svg=svg.name, json=scene.name) for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "that is the SCENE being read" in err
    assert (svg.read_bytes(), scene.read_bytes()) == before
