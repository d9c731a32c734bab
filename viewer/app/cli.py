"""The ``splineview`` command line (also ``python -m viewer``).

::

    splineview [SCENE]                          the window (offscreen PNG without a display)
    splineview render [SCENE] -o out.png --size 1024x768
    splineview export SCENE -o out.svg
    splineview animate SCENE -o out.gif --frames 60 --fps 30
    splineview animate SCENE -o path.glb        (or .csv / .json: time, position, rotation)
    splineview speed SCENE -o speed.png         the velocity graph of the animation
    splineview basis KIND [--tension T --bias B --continuity C] -o basis.png
    splineview compare SCENE [--kinds a,b,c | --tensions 0,0.5,1] -o compare.png
    splineview check SCENE

SCENE is a scene file (JSON, ``docs/scene-format.md``) or a points file (``.csv``,
``.tsv``, ``.txt``, ``.npy``; ``--kind`` picks the curve kind, default catmull-rom, and
``--closed`` makes it periodic). Without SCENE, ``render`` and the window use the built-in
demo scene. What a scene file says about its picture the command line can say too, for
any SCENE: ``--no-points``, ``--overlay hull,tangents,no-graph,...``, ``--legend``,
``--grid``, ``--axes`` (each with a ``--no-`` form) and ``--aspect fill``, so a points file
needs no hand-written JSON::

    splineview render prices.csv --kind natural --no-points --axes --aspect fill -o prices.png

Exit codes: 0 success; 1 ``check`` found a curve below its declared minimum continuity;
2 a user error — unreadable or invalid file, bad option, no OpenGL, a request over one of
the limits (``docs/limits.md``: frames, picture size, points, bytes read, export size;
each names the environment variable that raises it) — reported as one line on stderr,
never a traceback.

Example
-------
>>> main(["basis", "cardinal", "--tension", "0.5", "-o", "basis.png"])  # doctest: +SKIP
wrote basis.png (800 × 500)
0
"""

from __future__ import annotations

import argparse
import importlib.util
import math
import os
import re
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from viewer.app.arguments import parse_size

__all__ = ["main", "build_parser", "parse_size", "EXIT_USAGE"]

EXIT_OK, EXIT_CHECK_FAILED, EXIT_USAGE = 0, 1, 2

#: The built-in commands (``viewer.app.commands_digitize`` adds its own where installed).
COMMANDS = ("render", "export", "animate", "speed", "basis", "compare", "check")
DEFAULT_WINDOW_OUTPUT = "splineview-demo.png"


class _UserError(Exception):
    """A problem the user can fix; reported as one line."""


class _Parser(argparse.ArgumentParser):
    """argparse that reports a bad option in one line, with exit code 2 (no usage dump:
    the line says where the usage is)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        where = self.prog.removeprefix("splineview").strip()
        message = f"{where}: {message}" if where else message
        self.exit(EXIT_USAGE, f"splineview: error: {' '.join(message.split())} "
                              f"(usage: {self.prog} --help)\n")


#: A value that argparse would take for an option because it starts with "-":
#: ``-0.5,0,0.5``, ``-5x10``, ``-.5``.
_NEGATIVE_VALUE = re.compile(r"-\.?[0-9]")


def _join_negative_values(arguments: list[str], parser: argparse.ArgumentParser) -> list[str]:
    """``--tensions -0.5,0`` → ``--tensions=-0.5,0`` for options that take one value.

    argparse reads a word starting with ``-`` as an option unless it is a plain negative
    number, so ``--tensions -0.5,0,0.5`` and ``--size -5x10`` would fail with "expected one
    argument"; written with ``=`` they parse (and get their own error messages).
    """
    takes_value = {
        option
        for sub in [parser, *_subparsers(parser)]
        for option, action in sub._option_string_actions.items()
        if action.nargs is None and action.option_strings and not isinstance(
            action, argparse._HelpAction | argparse._VersionAction)
    }
    joined: list[str] = []
    index = 0
    while index < len(arguments):
        word = arguments[index]
        following = arguments[index + 1] if index + 1 < len(arguments) else None
        if word in takes_value and following is not None and _NEGATIVE_VALUE.match(following):
            joined.append(f"{word}={following}")
            index += 2
            continue
        if word == "--":
            joined.extend(arguments[index:])
            break
        joined.append(word)
        index += 1
    return joined


def _subparsers(parser: argparse.ArgumentParser) -> list[argparse.ArgumentParser]:
    return [
        sub
        for action in parser._actions
        if isinstance(action, argparse._SubParsersAction)
        for sub in action.choices.values()
    ]


def _finite(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def _positive_float(text: str) -> float:
    value = _finite(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"expected a number > 0, got {text!r}")
    return value


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive whole number, got {text!r}")
    return value


def _word_list(text: str) -> list[str]:
    return [word.strip() for word in text.split(",") if word.strip()]


def _number_list(text: str) -> list[float]:
    return [_finite(word) for word in _word_list(text)]


def _kinds() -> tuple[str, ...]:
    from viewer.scene import KINDS

    return KINDS


#: ``--overlay`` words: short names and the scene's own field names (``-`` or ``_``).
OVERLAY_WORDS = {
    "points": "control_points", "graph": "control_graph", "hull": "convex_hull",
    "tangents": "tangents", "comb": "curvature_comb", "continuity": "continuity_markers",
    "legend": "legend", "grid": "grid", "axes": "axes", "halo": "halo",
    "fade": "depth_fade", "tubes": "tubes",
}  # fmt: skip


def _overlay_words(text: str) -> list[tuple[str, bool]]:
    """``"hull,no-graph"`` → ``[("convex_hull", True), ("control_graph", False)]``."""
    from dataclasses import fields

    from viewer.scene import Overlays

    names = {f.name for f in fields(Overlays)}
    chosen = []
    for word in _word_list(text):
        key = word.lower().replace("-", "_")
        on = not key.startswith("no_")
        key = key.removeprefix("no_")
        name = OVERLAY_WORDS.get(key, key if key in names else None)
        if name is None:
            known = ", ".join(OVERLAY_WORDS)
            raise argparse.ArgumentTypeError(
                f"unknown overlay {word!r}; expected some of {known} (each also as no-NAME)")
        chosen.append((name, on))
    return chosen


def _apply_picture_options(scene: Any, args: argparse.Namespace) -> Any:
    """The scene with what the command line says of its picture: overlays and aspect."""
    from dataclasses import replace

    overlays = {}
    if getattr(args, "no_points", False):
        overlays["control_points"] = False
    for name, on in getattr(args, "overlay", None) or ():
        overlays[name] = on
    for name in ("legend", "grid", "axes"):
        if getattr(args, name, None) is not None:
            overlays[name] = getattr(args, name)
    if overlays:
        scene = replace(scene, overlays=replace(scene.overlays, **overlays))
    aspect = getattr(args, "aspect", None)
    if aspect is not None:
        camera = replace(scene.camera, aspect=aspect)
        if aspect == "fill" and camera.mode == "2d" and getattr(args, "_points_file", False):
            camera = replace(camera, bounds=_data_bounds(scene))
        scene = replace(scene, camera=camera)
    return scene


def _data_bounds(scene: Any) -> tuple[float, float, float, float]:
    """The keys' bounding box with a margin of 6 % a side: a points file's data plot."""
    import numpy as np

    points = np.concatenate([spec.points[:, :2] for spec in scene.curves])
    low, high = points.min(axis=0), points.max(axis=0)
    span = np.where(high > low, high - low, np.maximum(np.abs(high), 1.0))
    low, high = low - 0.06 * span, high + 0.06 * span
    return (float(low[0]), float(low[1]), float(high[0]), float(high[1]))


def _scene(args: argparse.Namespace) -> Any:
    """The command's scene: loaded (``--kind``, ``--closed``) and given the picture options."""
    from viewer.scene.opening import load_scene
    from viewer.scene.points import is_points_file

    scene = load_scene(args.scene, args.kind, getattr(args, "closed", False))
    args._points_file = bool(args.scene) and is_points_file(args.scene)
    return _apply_picture_options(scene, args)


def _check_picture(size: Sequence[int], what: str) -> None:
    """Refuse a picture over the pixel limit before anything is drawn."""
    from viewer.scene.model import check_limit

    width, height = (int(v) for v in size)
    check_limit("image_pixels", width * height, f"{what} {width}x{height}")


def _default_output(path: str | None, suffix: str, extra: str = "") -> str:
    stem = Path(path).stem if path else "demo"
    return f"{stem}{extra}{suffix}"


def _not_a_folder(output: str, example: str) -> str:
    """``output``, refused in words when it names a folder (``-o somedir``)."""
    if os.path.isdir(output):
        raise _UserError(f"{output}: that is a folder; name the file to write in it "
                         f"(-o {os.path.join(output, example)})")
    return output


def _output(args: argparse.Namespace, suffix: str, extra: str = "") -> str:
    """The output file: ``-o``, or SCENE's name with the command's suffix; never SCENE."""
    output = args.output or _default_output(args.scene, suffix, extra)
    _not_a_folder(output, _default_output(args.scene, suffix, extra))
    scene = args.scene
    if scene and os.path.exists(output) and os.path.exists(scene) and os.path.samefile(
            output, scene):
        raise _UserError(f"{output}: that is the SCENE being read; name the output with -o")
    return output


def _wrote(path: str, size: Sequence[int] | None = None) -> None:
    detail = f" ({size[0]} × {size[1]})" if size else ""
    print(f"wrote {path}{detail}")


def _image_output(path: str) -> str:
    """``path``, refused before anything is drawn when no image can be written there."""
    from PIL import Image

    _not_a_folder(path, "picture.png")
    suffix = Path(path).suffix.lower()
    if suffix not in Image.registered_extensions():
        what = f"'{suffix}' is no image type Pillow writes" if suffix else "no extension"
        raise _UserError(f"{path}: {what}; name the image file .png, .jpg, ... "
                         f"(-o {Path(path).with_suffix('.png')})")
    return path


def _save_image(image: Any, path: str) -> None:
    _image_output(path)
    try:
        image.save(path)
    except ValueError as error:     # Pillow: unknown extension
        raise _UserError(f"{path}: cannot write an image of this type ({error})") from None
    _wrote(path, image.size)


# ----------------------------------------------------------------------- commands


def _command_render(args: argparse.Namespace) -> int:
    from viewer.gl.renderer import render

    output = _image_output(_output(args, ".png"))
    scene = _scene(args)
    _check_picture(args.size or scene.size, "--size" if args.size else "the scene's size")
    if args.shading:   # every surface in this mode (issue 20)
        for surface in getattr(scene, "surfaces", None) or []:
            surface.shading = args.shading
    image = render(scene, args.size)
    _save_image(image, output)
    return EXIT_OK


def _command_export(args: argparse.Namespace) -> int:
    from viewer.export.mesh import MESH_FORMATS, write_mesh
    from viewer.export.svg import write_svg

    if args.output:
        _not_a_folder(args.output, _default_output(args.scene, ".svg"))
    suffix = Path(args.output).suffix.lower() if args.output else ".svg"
    if suffix in MESH_FORMATS:
        output = _output(args, suffix)
        scene = _scene(args)
        written = write_mesh(scene, output, args.tolerance)
        print(f"wrote {output} ({written['surfaces']} surface(s), {written['vertices']} "
              f"vertices, {written['faces']} triangles, within {written['tolerance']:.3g})")
        if scene.curves:
            print(f"note: {output} holds the surfaces only; curves are not meshes")
        return EXIT_OK
    if args.tolerance is not None:
        raise _UserError("--tolerance: used by the mesh exports (.glb .obj .stl .ply) only")
    if args.output and suffix != ".svg":
        raise _UserError(f"{args.output}: export writes SVG; name the output file .svg (or "
                         ".glb, .obj, .stl, .ply: the surfaces as a mesh; for a picture use "
                         "`splineview render`)")
    output = _output(args, ".svg")
    scene = _scene(args)
    if getattr(scene, "surfaces", None):
        print("note: the SVG export draws only the curves; surfaces need a mesh export "
              "(-o out.glb|.obj|.stl|.ply)")
    write_svg(scene, output, args.size)
    _wrote(output, args.size or scene.size)
    return EXIT_OK


def _command_animate(args: argparse.Namespace) -> int:
    from viewer.export.animate import animate
    from viewer.export.gltf import ANIMATION_SUFFIXES, write_animation
    from viewer.scene.model import check_limit

    check_limit("frames", args.frames, f"--frames {args.frames}")
    output = _output(args, ".gif")
    scene = _scene(args)
    if os.path.splitext(output)[1].lower() in ANIMATION_SUFFIXES:
        # The animation itself for other tools (glTF 2.0, or a table), not pictures.
        print(f"wrote {output} ({write_animation(scene, output)})")
        return EXIT_OK
    positions = animate(scene, output, frames=args.frames, fps=args.fps, size=args.size,
                        progress=True)
    print(f"wrote {output} ({len(positions)} frames at {args.fps:g} fps)")
    return EXIT_OK


_KIND_PARAMETERS = {
    "cardinal": ("tension",),
    "kochanek-bartels": ("tension", "bias", "continuity"),
}


def _command_speed(args: argparse.Namespace) -> int:
    from viewer.export.plots import speed_plot

    scene = _scene(args)
    image = speed_plot(scene, args.size or (800, 400))
    _save_image(image, _output(args, ".png", "-speed"))
    return EXIT_OK


def _command_basis(args: argparse.Namespace) -> int:
    from viewer.export.plots import basis_plot

    allowed = _KIND_PARAMETERS.get(args.kind, ())
    parameters = {}
    for name in ("tension", "bias", "continuity"):
        value = getattr(args, name)
        if value is None:
            continue
        if name not in allowed:
            has = ", ".join(f"--{n}" for n in allowed) or "no parameters"
            raise _UserError(f"--{name}: the {args.kind} basis takes {has}")
        parameters[name] = value
    output = _image_output(args.output or f"basis-{args.kind}.png")
    _check_picture(args.size or (800, 500), "--size")
    image = basis_plot(args.kind, args.size or (800, 500), **parameters)
    _save_image(image, output)
    return EXIT_OK


def _command_compare(args: argparse.Namespace) -> int:
    from viewer.export.plots import compare_image

    output = _image_output(_output(args, ".png", "-compare"))
    scene = _scene(args)
    panels = len(args.tensions or args.kinds or _kinds())
    columns = min(args.columns or 4, panels)  # NB: more columns than panels would be empty
    rows = -(-panels // columns)
    width, height = args.panel_size
    _check_picture((width * columns, height * rows), f"{panels} panels of")
    image = compare_image(scene, kinds=args.kinds, tensions=args.tensions,
                          panel_size=args.panel_size, columns=columns)
    _save_image(image, output)
    return EXIT_OK


def _command_check(args: argparse.Namespace) -> int:
    from viewer.export.check import check
    from viewer.scene.opening import load_scene

    return check(load_scene(args.scene, args.kind, args.closed))


def _display_available() -> bool:
    """A display is named and glfw can initialise on it."""
    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        return False
    try:
        import glfw
    except ImportError:
        return False
    try:
        if not glfw.init():
            return False
    except Exception:  # noqa: BLE001 - glfw raises its own error types for a missing display
        return False
    glfw.terminate()
    return True


def _command_window(args: argparse.Namespace) -> int:
    scene = _scene(args)
    if _display_available():
        from viewer.app.window import show

        # NB: the window saves a points file or a drawing (horse.csv, horse.svg) to
        # horse.json beside it, asking before it overwrites one.
        show(scene, args.scene)
        return EXIT_OK
    from viewer.gl.renderer import render

    output = _image_output(args.output or DEFAULT_WINDOW_OUTPUT)
    if args.scene and os.path.exists(output) and os.path.exists(args.scene) and (
            os.path.samefile(output, args.scene)):
        raise _UserError(f"{output}: that is the SCENE being read; name the output with -o")
    _check_picture(scene.size, "the scene's size")
    image = render(scene)
    _save_image(image, output)
    what = args.scene or "the demo scene"
    print(f"no display (DISPLAY/WAYLAND_DISPLAY unset or glfw cannot open one): rendered "
          f"{what} offscreen to {output} instead of opening a window")
    return EXIT_OK


# ----------------------------------------------------------------------- parsers


def _add_scene(parser: argparse.ArgumentParser, optional: bool, picture: bool = True) -> None:
    help_text = "scene file (.json) or points file (.csv/.tsv/.txt/.npy)"
    if optional:
        parser.add_argument("scene", nargs="?", metavar="SCENE",
                            help=help_text + "; the built-in demo when left out")
    else:
        parser.add_argument("scene", metavar="SCENE", help=help_text)
    parser.add_argument("--kind", choices=_kinds(), metavar="KIND",
                        help="curve kind for a points file (default catmull-rom): "
                        + ", ".join(_kinds()))
    parser.add_argument("--closed", action="store_true",
                        help="a closed (periodic) curve through a points file's points")
    if not picture:
        return
    group = parser.add_argument_group("picture (what the scene's overlays and camera say)")
    group.add_argument("--no-points", action="store_true", help="no key markers")
    group.add_argument("--overlay", type=_overlay_words, metavar="LIST",
                       help="comma-separated overlays to show, or to hide as no-NAME: "
                       + ", ".join(OVERLAY_WORDS))
    for name, what in (("legend", "the curves' names with colour swatches"),
                       ("grid", "a ground grid (3D)"),
                       ("axes", "axes with ticks and labels (2D), an axis gizmo (3D)")):
        group.add_argument(f"--{name}", action=argparse.BooleanOptionalAction, default=None,
                           help=f"{what} (default: the scene's, else automatic)")
    group.add_argument("--aspect", choices=("equal", "fill"),
                       help="2D: keep one unit as long in x as in y (equal), or stretch the "
                       "view to the picture (fill: data plots; a points file is then "
                       "framed by its own extent)")


def build_parser() -> tuple[argparse.ArgumentParser, argparse.ArgumentParser]:
    """The parser of the subcommands and the one of the bare ``splineview [SCENE]``."""
    description = "GPU-rendered cubic splines: view, render, export, animate, plot, check."
    parser = _Parser(prog="splineview", description=description,
                     epilog="Run `splineview [SCENE]` with no command to open the window.")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    for add in _COMMAND_PARSERS:
        add(commands)

    if importlib.util.find_spec("viewer.app.commands_digitize") is not None:
        from viewer.app import commands_digitize

        commands_digitize.add_parsers(commands)

    window = _Parser(prog="splineview", description="Open the interactive window on SCENE "
                     f"(without a display: render it to {DEFAULT_WINDOW_OUTPUT}). Commands: "
                     + ", ".join(commands.choices) + " (splineview COMMAND --help).")
    _add_scene(window, optional=True)
    window.add_argument("-o", "--output",
                        help=f"image file when there is no display (default "
                        f"{DEFAULT_WINDOW_OUTPUT})")
    window.set_defaults(run=_command_window)
    return parser, window


def _add_render(commands: Any) -> None:
    """``splineview render``: a scene offscreen to an image."""
    render = commands.add_parser("render", help="render a scene offscreen to an image")
    _add_scene(render, optional=True)
    render.add_argument("-o", "--output", help="image file (.png, .jpg ...)")
    render.add_argument("--size", type=parse_size, help="WIDTHxHEIGHT (default: the scene's)")
    from viewer.layers import SHADING_MODES

    render.add_argument("--shading", choices=SHADING_MODES,
                        help="draw every surface in this mode (default: each surface's own)")
    render.set_defaults(run=_command_render)


def _add_export(commands: Any) -> None:
    """``splineview export``: SVG, or the surfaces as a mesh."""
    export = commands.add_parser("export", help="exact vector export (cubic Bezier SVG), or "
                                 "the surfaces as a mesh (.glb .obj .stl .ply)")
    _add_scene(export, optional=False)
    export.add_argument("-o", "--output", help="SVG file, or a .glb .obj .stl .ply mesh")
    export.add_argument("--tolerance", type=_positive_float, default=None,
                        help="meshes: largest chordal distance to the surface, scene units "
                        "(default 1/1000 of the surfaces' size)")
    export.add_argument("--size", type=parse_size, help="WIDTHxHEIGHT (default: the scene's)")
    export.set_defaults(run=_command_export)


def _add_animate(commands: Any) -> None:
    """``splineview animate``: a marker travelling a curve, or the animation for other tools."""
    animate = commands.add_parser("animate", help="a marker travelling a curve: GIF or MP4")
    _add_scene(animate, optional=False)
    animate.add_argument("-o", "--output", help=".gif, or .mp4 with imageio-ffmpeg installed; "
                         ".glb (glTF 2.0), .csv or .json: the animation for other tools")
    animate.add_argument("--frames", type=_positive_int, default=60, help="default 60")
    animate.add_argument("--fps", type=_finite, default=30.0, help="default 30")
    animate.add_argument("--size", type=parse_size, help="WIDTHxHEIGHT (default: the scene's)")
    animate.set_defaults(run=_command_animate)


def _add_speed(commands: Any) -> None:
    """``splineview speed``: the animation's velocity graph."""
    speed = commands.add_parser("speed", help="the animation's velocity graph: speed over time")
    _add_scene(speed, optional=False)
    speed.add_argument("-o", "--output", help="image file (default SCENE-speed.png)")
    speed.add_argument("--size", type=parse_size, help="WIDTHxHEIGHT (default 800x400)")
    speed.set_defaults(run=_command_speed)


def _add_basis(commands: Any) -> None:
    """``splineview basis``: a kind's blending functions."""
    basis = commands.add_parser("basis", help="plot a kind's four blending functions")
    basis.add_argument("kind", choices=_kinds(), metavar="KIND", help=", ".join(_kinds()))
    for name, who in (("tension", "cardinal, kochanek-bartels"),
                      ("bias", "kochanek-bartels"), ("continuity", "kochanek-bartels")):
        basis.add_argument(f"--{name}", type=_finite, help=who)
    basis.add_argument("-o", "--output", help="image file (default basis-KIND.png)")
    basis.add_argument("--size", type=parse_size, help="WIDTHxHEIGHT (default 800x500)")
    basis.set_defaults(run=_command_basis)


def _add_compare(commands: Any) -> None:
    """``splineview compare``: the same keys under several kinds or tensions."""
    compare = commands.add_parser("compare", help="the same keys under several kinds or "
                                  "tensions, side by side")
    _add_scene(compare, optional=False)
    group = compare.add_mutually_exclusive_group()
    group.add_argument("--kinds", type=_word_list, help="comma-separated kinds (default all)")
    group.add_argument("--tensions", type=_number_list,
                       help="comma-separated tensions of a cardinal spline")
    compare.add_argument("-o", "--output", help="image file")
    compare.add_argument("--panel-size", type=parse_size, default=(400, 300),
                         help="WIDTHxHEIGHT per panel (default 400x300)")
    compare.add_argument("--columns", type=_positive_int, help="panels per row (default ≤ 4)")
    compare.set_defaults(run=_command_compare)


def _add_check(commands: Any) -> None:
    """``splineview check``: the continuity of every joint."""
    check = commands.add_parser("check", help="continuity of every joint; exit 1 when a "
                                "curve's min_continuity is not met")
    _add_scene(check, optional=False, picture=False)
    check.set_defaults(run=_command_check)


#: The subcommands' parser builders, in the order ``--help`` lists them.
_COMMAND_PARSERS = (_add_render, _add_export, _add_animate, _add_speed, _add_basis,
                    _add_compare, _add_check)


def _mistyped_command(word: str, commands: set[str]) -> str | None:
    """The command ``word`` looks like a typo of, when it cannot be a SCENE (no such file,
    no suffix, no folder in it): ``rendr`` → ``render``."""
    import difflib

    if word.startswith("-") or os.path.exists(word) or Path(word).suffix or os.sep in word:
        return None
    close = difflib.get_close_matches(word.lower(), sorted(commands), n=1, cutoff=0.6)
    return close[0] if close else None


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code (0, 1 for ``check``, 2 user error).

    Examples
    --------
    >>> main(["check", "missing.json"])     # doctest: +SKIP
    splineview: error: missing.json: cannot read: No such file or directory
    2
    """
    from viewer.gl.context import GLUnavailableError
    from viewer.layers import PictureError
    from viewer.scene.opening import error_line

    arguments = list(sys.argv[1:] if argv is None else argv)
    parser, window = build_parser()
    commands = {name for action in parser._actions
                if isinstance(action, argparse._SubParsersAction) for name in action.choices}
    if arguments and (arguments[0] in commands or arguments[0] in ("-h", "--help")):
        args = parser.parse_args(_join_negative_values(arguments, parser))
    elif arguments and (guess := _mistyped_command(arguments[0], commands)):
        print(f"splineview: error: unknown command {arguments[0]!r}; did you mean {guess!r}? "
              f"(commands: {', '.join(sorted(commands))}; usage: splineview --help)",
              file=sys.stderr)
        return EXIT_USAGE
    else:
        args = window.parse_args(_join_negative_values(arguments, window))
    try:
        return int(args.run(args))
    except (_UserError, ValueError, OSError, GLUnavailableError) as error:
        # NB: SceneError is a ValueError; its message already starts with the file name.
        message = error_line(error)
        if isinstance(error, PictureError):
            # The layer model knows the scene path of the culprit, not the file it came from.
            message = f"{getattr(args, 'scene', None) or '<demo scene>'}: {message}"
        print(f"splineview: error: {message}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("splineview: interrupted", file=sys.stderr)
        return 130
