"""``splineview fit | simplify | import | trace``: drawings and points in, scenes out.

::

    splineview fit POINTS --kind bezier --tolerance 0.5 [--closed] -o scene.json
    splineview simplify SCENE --tolerance T -o out.json
    splineview import drawing.svg -o scene.json
    splineview trace drawing.png --tolerance 1 -o scene.json

``fit`` reads a points file (``.csv .tsv .txt .npy``, :mod:`viewer.scene.points`) and
writes a scene of the one curve :func:`splines.fit` makes of it. ``simplify`` refits every
curve of a scene (or points file, or SVG drawing) with fewer keys, within ``--tolerance``
scene units (:func:`splines.simplify`). ``import`` reads an SVG drawing
(:mod:`viewer.scene.svg_import`), ``trace`` an image (:mod:`viewer.scene.trace`). Each
writes a scene file (JSON) and prints one line saying what it wrote.

The main command line (:mod:`viewer.app.cli`) adds these with :func:`add_parsers`; the
handlers raise ``ValueError`` (``SceneError``) or ``OSError`` for what a user can fix,
which it reports as one line with exit code 2. :func:`main` does the same on its own.

Example
-------
>>> import tempfile, pathlib, numpy as np
>>> folder = pathlib.Path(tempfile.mkdtemp())
>>> a = np.linspace(0, np.pi, 50)
>>> np.savetxt(folder / "arc.csv", np.column_stack([np.cos(a), np.sin(a)]) * 100, delimiter=",")
>>> main(["fit", str(folder / "arc.csv"), "--tolerance", "0.1", "-o", str(folder / "arc.json")])
... # doctest: +ELLIPSIS
wrote .../arc.json: one bezier curve, 7 keys from 50 points, deviation 0.0... ≤ 0.1
0
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

__all__ = [
    "add_parsers",
    "command_fit",
    "command_import",
    "command_simplify",
    "command_trace",
    "main",
]

EXIT_OK, EXIT_USAGE = 0, 2
FORCE_HELP = "replace the default output file if it exists (-o naming a file replaces it anyway)"


# -- argument types ----------------------------------------------------------------------------


def _positive(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"expected a number > 0, got {text!r}")
    return value


def _non_negative(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not (math.isfinite(value) and value >= 0):
        raise argparse.ArgumentTypeError(f"expected a number ≥ 0, got {text!r}")
    return value


def _grey_level(text: str) -> float:
    value = _positive(text)
    if value >= 1:
        raise argparse.ArgumentTypeError(f"expected a grey level in (0, 1), got {text!r}")
    return value


def _corner_angle(text: str) -> float | None:
    if text.lower() == "none":
        return None
    value = _positive(text)
    if value >= 180:
        raise argparse.ArgumentTypeError(f"expected degrees in (0, 180) or 'none', got {text!r}")
    return value


def _size(text: str) -> tuple[int, int]:
    from viewer.app.arguments import parse_size

    return parse_size(text)


def _fit_kinds() -> tuple[str, ...]:
    import splines

    return splines.FIT_KINDS


# -- the parsers -------------------------------------------------------------------------------


def add_parsers(subcommands: Any) -> None:
    """Add ``fit``, ``simplify``, ``import`` and ``trace`` to an argparse subparsers object.

    Each sets ``run`` to its handler (``args.run(args)`` returns the exit code).

    Examples
    --------
    >>> parser = argparse.ArgumentParser(prog="splineview")
    >>> add_parsers(parser.add_subparsers(dest="command"))
    >>> args = parser.parse_args(["fit", "keys.csv", "--tolerance", "0.25", "--closed"])
    >>> args.run is command_fit, args.tolerance, args.closed, args.kind
    (True, 0.25, True, 'bezier')
    """
    for add in (_add_fit, _add_simplify, _add_imported, _add_trace):
        add(subcommands)


def _add_fit(subcommands: Any) -> None:
    """``splineview fit``: a curve with few keys through a points file."""
    kinds = _fit_kinds()
    fit = subcommands.add_parser(
        "fit", help="fit a curve with few keys to a points file, within --tolerance"
    )
    fit.add_argument("points", metavar="POINTS", help="points file (.csv/.tsv/.txt/.npy)")
    fit.add_argument(
        "--kind",
        choices=kinds,
        default="bezier",
        metavar="KIND",
        help="kind of the fitted curve (default bezier): " + ", ".join(kinds),
    )
    fit.add_argument(
        "--tolerance",
        type=_positive,
        default=0.5,
        help="largest distance from a point to the curve, in the points' units (default 0.5)",
    )
    fit.add_argument("--closed", action="store_true", help="fit a closed curve")
    fit.add_argument(
        "--corner-angle",
        type=_corner_angle,
        default=45.0,
        metavar="DEGREES",
        help="turns sharper than this are corners (default 45; 'none': no corners)",
    )
    fit.add_argument("--tension", type=float, default=0.0, help="cardinal tension (default 0)")
    fit.add_argument("-o", "--output", help="scene file (default: POINTS with .json)")
    fit.add_argument("--force", action="store_true", help=FORCE_HELP)
    fit.set_defaults(run=command_fit)


def _add_simplify(subcommands: Any) -> None:
    """``splineview simplify``: the same curves with fewer keys."""
    kinds = _fit_kinds()
    simplify = subcommands.add_parser(
        "simplify", help="the same curves with fewer keys, within --tolerance"
    )
    simplify.add_argument("scene", metavar="SCENE", help="scene (.json), points or .svg file")
    simplify.add_argument(
        "--tolerance",
        type=_positive,
        required=True,
        help="largest distance between old and new shapes, in scene units",
    )
    simplify.add_argument(
        "--kind",
        choices=kinds,
        metavar="KIND",
        help="kind of the new curves (default: each curve's own where it can be fitted, "
        "else bezier)",
    )
    simplify.add_argument("-o", "--output", help="scene file (default SCENE-simplified.json)")
    simplify.add_argument("--force", action="store_true", help=FORCE_HELP)
    simplify.set_defaults(run=command_simplify)


def _add_imported(subcommands: Any) -> None:
    """``splineview import``: an SVG drawing or a .bpt model as a scene."""
    imported = subcommands.add_parser(
        "import", help="an SVG drawing's paths and shapes as Bezier curves, or a .bpt "
        "Bezier patch model as a surface"
    )
    imported.add_argument("drawing", metavar="DRAWING", help="SVG file, or .bpt patch model")
    imported.add_argument(
        "--size", type=_size, help="WIDTHxHEIGHT of the scene's picture (default: the SVG's)"
    )
    imported.add_argument(
        "--arc-tolerance",
        type=_positive,
        default=None,
        metavar="PX",
        help="arcs become cubics within this many pixels (default 0.01)",
    )
    imported.add_argument("-o", "--output", help="scene file (default: DRAWING with .json)")
    imported.add_argument("--force", action="store_true", help=FORCE_HELP)
    imported.set_defaults(run=command_import)


def _add_trace(subcommands: Any) -> None:
    """``splineview trace``: a line drawing or silhouette as fitted curves."""
    kinds = _fit_kinds()
    trace = subcommands.add_parser(
        "trace", help="a line drawing or silhouette image as fitted curves"
    )
    trace.add_argument("image", metavar="IMAGE", help="image file (.png, .jpg ...)")
    trace.add_argument(
        "--tolerance",
        type=_positive,
        default=1.0,
        help="largest distance from the traced outline to a curve, in pixels (default 1)",
    )
    trace.add_argument(
        "--threshold",
        type=_grey_level,
        help="grey level between ink and paper, in (0, 1) (default: Otsu's)",
    )
    trace.add_argument("--invert", action="store_true", help="light ink on dark paper")
    trace.add_argument(
        "--min-length",
        type=_non_negative,
        default=8.0,
        metavar="PX",
        help="drop outlines shorter than this (default 8 px)",
    )
    trace.add_argument(
        "--kind",
        choices=kinds,
        default="bezier",
        metavar="KIND",
        help="kind of the curves (default bezier)",
    )
    trace.add_argument(
        "--corner-angle",
        type=_corner_angle,
        default=45.0,
        metavar="DEGREES",
        help="turns sharper than this are corners (default 45; 'none': no corners)",
    )
    trace.add_argument("-o", "--output", help="scene file (default: IMAGE with .json)")
    trace.add_argument("--force", action="store_true", help=FORCE_HELP)
    trace.set_defaults(run=command_trace)


# -- the handlers ------------------------------------------------------------------------------


def _output(given: str | None, source: str, default_suffix: str, force: bool = False) -> str:
    """``-o``, or the input's name with ``default_suffix``; never the input itself.

    A default output that exists already is refused unless ``force``: only ``-o`` naming
    the file, or ``--force``, replaces one.
    """
    output = given or str(Path(source).with_suffix("")) + default_suffix
    if os.path.isdir(output):
        raise ValueError(f"{output}: that is a folder; name the scene file to write in it "
                         f"(-o {os.path.join(output, Path(source).stem + '.json')})")
    if os.path.exists(output) and os.path.exists(source) and os.path.samefile(output, source):
        raise ValueError(f"{output}: that is the file being read; name the output with -o")
    if not given and not force and os.path.lexists(output):
        raise ValueError(f"{output} exists already; pass --force to replace it (or name the "
                         "output with -o)")
    if Path(output).suffix.lower() != ".json":
        raise ValueError(f"{output}: scenes are written as JSON; name the output file .json")
    return output


def command_fit(args: argparse.Namespace) -> int:
    """``splineview fit POINTS``: one fitted curve, framed, written as a scene file."""
    import splines
    from viewer.scene import Scene
    from viewer.scene.points import load_points

    output = _output(args.output, args.points, ".json", args.force)
    points = load_points(args.points)
    try:
        curve = splines.fit(
            points,
            kind=args.kind,
            tolerance=args.tolerance,
            closed=args.closed,
            corner_angle=args.corner_angle,
            tension=args.tension,
        )
    except ValueError as error:
        raise ValueError(f"{args.points}: {error}") from None
    if not curve.fit_deviation <= args.tolerance:
        raise ValueError(
            f"{args.points}: the {curve.kind} fit misses --tolerance {args.tolerance:g}: a point "
            f"is {curve.fit_deviation:.3g} from the curve; nothing written (a larger "
            "--tolerance, or --kind bezier, fits closer)")
    extra = {"tension": args.tension} if splines.kind_info(args.kind).takes("tension") else {}
    scene = Scene.from_points(
        curve.points, kind=curve.kind, closed=curve.closed, source=args.points, **extra
    )
    scene.save(output)
    print(
        f"wrote {output}: one {curve.kind} curve, {len(curve.points)} keys from "
        f"{len(points)} points, deviation {curve.fit_deviation:.3g} ≤ {args.tolerance:g}"
    )
    return EXIT_OK


def _simplified_spec(spec: Any, tolerance: float, kind: str | None, where: str) -> Any:
    """The spec of ``spec``'s curve simplified: same looks, the new kind's fields only."""
    import numpy as np

    import splines

    original = spec.to_curve()
    try:
        curve = splines.simplify(original, tolerance, kind=kind)
    except ValueError as error:
        raise ValueError(f"{where}: {error}") from None
    if curve.kind == original.kind and np.array_equal(curve.points, original.points):
        return spec  # nothing simpler within the tolerance: the curve as it was, every field
    simpler = replace(
        spec,
        kind=curve.kind,
        points=curve.points.copy(),
        closed=curve.closed,
        ends="natural",
        start_tangent=None,
        end_tangent=None,
        tension=float(getattr(curve, "tension", 0.0))
        if splines.kind_info(curve.kind).takes("tension") else 0.0,
        bias=0.0,
        continuity=0.0,
        alpha=0.0,
        tangents=None,
        tangents_in=None,
        tangents_out=None,
    )
    try:
        simpler.to_curve()  # NB: what a scene file accepts, checked before it is written
    except ValueError:
        return spec
    return simpler


def command_simplify(args: argparse.Namespace) -> int:
    """``splineview simplify SCENE --tolerance T``: every curve with fewer keys."""
    from viewer.scene.opening import load_scene

    output = _output(args.output, args.scene, "-simplified.json", args.force)
    scene = load_scene(args.scene)
    before = sum(len(spec.points) for spec in scene.curves)
    curves = [
        _simplified_spec(spec, args.tolerance, args.kind, f"{args.scene}: curves[{index}]")
        for index, spec in enumerate(scene.curves)
    ]
    simplified = replace(scene, curves=curves)
    simplified.save(output)
    after = sum(len(spec.points) for spec in curves)
    print(
        f"wrote {output}: {len(curves)} curve{'s' * (len(curves) != 1)}, "
        f"{before} keys → {after} within {args.tolerance:g}"
    )
    return EXIT_OK


def command_import(args: argparse.Namespace) -> int:
    """``splineview import DRAWING.svg``: the drawing's paths and shapes as a scene."""
    from viewer.scene.svg_import import ARC_TOLERANCE_PX, dropped_summary, scene_from_svg

    output = _output(args.output, args.drawing, ".json", args.force)
    if Path(args.drawing).suffix.lower() == ".bpt":
        return _import_patches(args, output)
    tolerance = ARC_TOLERANCE_PX if args.arc_tolerance is None else args.arc_tolerance
    dropped: dict[str, int] = {}
    scene = scene_from_svg(args.drawing, size=args.size, arc_tolerance=tolerance,
                           dropped=dropped)
    scene.save(output)
    if dropped_summary(dropped):
        print(f"splineview: note: {args.drawing}: dropped (curves show strokes only): "
              f"{dropped_summary(dropped)}", file=sys.stderr)
    keys = sum(len(spec.points) for spec in scene.curves)
    print(
        f"wrote {output}: {len(scene.curves)} Bezier curve{'s' * (len(scene.curves) != 1)}, "
        f"{keys} keys ({scene.size[0]} × {scene.size[1]})"
    )
    return EXIT_OK


def _import_patches(args: argparse.Namespace, output: str) -> int:
    """``splineview import model.bpt``: one patch-set surface and a 3D camera framing it."""
    from viewer.scene.bpt_import import scene_from_bpt

    if args.arc_tolerance is not None:
        raise ValueError("--arc-tolerance: used by SVG drawings only")
    size = tuple(args.size) if args.size else None
    scene = scene_from_bpt(args.drawing, size)
    scene.save(output)
    patches = scene.surfaces[0].patches
    size = scene.size
    print(f"wrote {output}: 1 surface of {len(patches)} Bezier patches "
          f"({size[0]} × {size[1]})")
    return EXIT_OK


def command_trace(args: argparse.Namespace) -> int:
    """``splineview trace IMAGE``: the outlines of the ink as fitted curves."""
    from viewer.scene.trace import scene_from_image

    output = _output(args.output, args.image, ".json", args.force)
    scene = scene_from_image(
        args.image,
        tolerance=args.tolerance,
        threshold=args.threshold,
        invert=args.invert,
        min_length=args.min_length,
        kind=args.kind,
        corner_angle=args.corner_angle,
    )
    scene.save(output)
    keys = sum(len(spec.points) for spec in scene.curves)
    print(
        f"wrote {output}: {len(scene.curves)} {args.kind} curve"
        f"{'s' * (len(scene.curves) != 1)}, {keys} keys within {args.tolerance:g} px"
    )
    return EXIT_OK


# -- standalone --------------------------------------------------------------------------------


class _Parser(argparse.ArgumentParser):
    """One-line argument errors with exit code 2, as the main command line has them."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(
            EXIT_USAGE,
            f"splineview: error: {' '.join(message.split())} (usage: {self.prog} --help)\n",
        )


def main(argv: Sequence[str] | None = None) -> int:
    """Run one of these commands; errors a user can fix are one line and exit code 2.

    Examples
    --------
    >>> main(["trace", "missing.png"])   # stderr: splineview: error: missing.png: cannot read: ...
    2
    """
    from viewer.scene.opening import error_line

    parser = _Parser(prog="splineview")
    add_parsers(parser.add_subparsers(dest="command", required=True, parser_class=_Parser))
    args = parser.parse_args(list(sys.argv[1:] if argv is None else argv))
    try:
        return int(args.run(args))
    except (ValueError, OSError) as error:
        print(f"splineview: error: {error_line(error)}", file=sys.stderr)
        return EXIT_USAGE
