"""Regenerate every gallery picture with the `splineview` command itself, no post-processing.

    .venv/bin/python scripts/make_gallery.py            # all pictures
    .venv/bin/python scripts/make_gallery.py --scenes   # first rebuild the made scene files
    .venv/bin/python scripts/make_gallery.py --check    # fail if a picture is missing

Each ``docs/gallery/NAME.json`` becomes ``docs/gallery/NAME.png`` by
``splineview render docs/gallery/NAME.json -o docs/gallery/NAME.png`` (legends, axes, grids
and the rest are the scene's own overlays); the blending-function plots
``basis-KIND.png`` come from ``splineview basis``, ``compare-tension.png`` from
``splineview compare``, and ``docs/images/demo.png`` from ``splineview render`` of the
built-in demo. Every command is printed as it runs, and each is run through
:func:`viewer.app.cli.main`, the code the installed ``splineview`` runs.

A few scene files are made from formulas or sample data rather than by hand
(:data:`MADE_SCENES`): the trefoil knot, CSS's easing curves, Google's share price
(matplotlib's ``goog.npz`` sample data, dates as decimal years) and the outline of
scikit-image's horse (a traced contour of 2,645 keys). ``--scenes`` writes them again.
``docs/gallery/README.md`` shows them all.
"""

from __future__ import annotations

import argparse
import shlex
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from viewer.app.cli import main as splineview  # noqa: E402
from viewer.scene import Camera, CurveSpec, Overlays, Scene  # noqa: E402

GALLERY = ROOT / "docs" / "gallery"
IMAGES = ROOT / "docs" / "images"
BASIS_PLOTS = {
    "basis-hermite": ["hermite"],
    "basis-bezier": ["bezier"],
    "basis-b-spline": ["b-spline"],
    "basis-cardinal-t0.5": ["cardinal", "--tension", "0.5"],
    "basis-kochanek-bartels-c-0.5": ["kochanek-bartels", "--continuity", "-0.5"],
}
COMPARE = ["compare", "docs/gallery/cardinal_tension.json", "--tensions", "-0.5,0,0.5,1",
           "--panel-size", "390x240", "--columns", "2", "-o", "docs/gallery/compare-tension.png"]
NO_HELPERS = {"control_points": False, "control_graph": False}


# --------------------------------------------------------------------------- made scenes


def trefoil_scene(tubes: bool = False) -> Scene:
    """A trefoil knot: in 3D with the ground grid, the axis gizmo, halos and depth fade
    (all automatic in 3D); as lit tubes with ``tubes``."""
    t = np.linspace(0.0, 2 * np.pi, 24, endpoint=False)
    keys = np.c_[np.sin(t) + 2 * np.sin(2 * t), np.cos(t) - 2 * np.cos(2 * t), -np.sin(3 * t)]
    name = "trefoil knot: Catmull-Rom, 24 keys" + (", as tubes" if tubes else "")
    return Scene(size=(640, 480), background="#ffffff",
                 camera=Camera(mode="3d", eye=(4.6, -7.8, 6.2), target=(0.0, 0.0, -0.4),
                               up=(0.0, 0.0, 1.0), fov=40.0),
                 overlays=Overlays(control_points=not tubes, control_graph=False, tubes=tubes),
                 curves=[CurveSpec("catmull-rom", keys, closed=True, color="#1f77b4",
                                   width=14.0 if tubes else 4.0, name=name)])


def easing_scene() -> Scene:
    """CSS's easing functions, each one cubic Bezier segment: named curves and 2D axes."""
    easings = {"ease": (0.25, 0.1, 0.25, 1.0), "ease-in": (0.42, 0.0, 1.0, 1.0),
               "ease-out": (0.0, 0.0, 0.58, 1.0), "ease-in-out": (0.42, 0.0, 0.58, 1.0)}
    colors = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728")
    curves = [CurveSpec("bezier", [[0.0, 0.0], [x1, y1], [x2, y2], [1.0, 1.0]], color=color,
                        width=3.0, name=f"{name}: cubic-bezier({x1}, {y1}, {x2}, {y2})")
              for (name, (x1, y1, x2, y2)), color in zip(easings.items(), colors, strict=True)]
    return Scene(size=(560, 600), background="#ffffff",
                 camera=Camera(mode="2d", bounds=(-0.12, -0.1, 1.08, 1.45)),
                 overlays=Overlays(**NO_HELPERS, axes=True), curves=curves)


def prices_scene() -> Scene:
    """Google's daily adjusted close 2004-2008 (matplotlib's sample data), as a data plot:
    ``camera.aspect: "fill"`` and 2D axes."""
    import matplotlib

    data = np.load(Path(matplotlib.get_data_path()) / "sample_data" / "goog.npz")["price_data"]
    days = data["date"].astype("datetime64[D]")
    years = days.astype("datetime64[Y]")
    year = years.astype(int) + 1970
    length = (years + 1).astype("datetime64[D]") - years.astype("datetime64[D]")
    x = year + (days - years.astype("datetime64[D]")).astype(float) / length.astype(float)
    points = np.c_[np.round(x, 6), data["adj_close"]]
    low, high = points.min(axis=0), points.max(axis=0)
    margin = np.array([0.07, 0.12]) * (high - low)
    bounds = (*(low - margin), *(high + margin))
    return Scene(size=(800, 360), background="#ffffff",
                 camera=Camera(mode="2d", bounds=tuple(float(v) for v in bounds), aspect="fill"),
                 overlays=Overlays(**NO_HELPERS, axes=True),
                 curves=[CurveSpec("natural", points, color="#1f77b4", width=1.5,
                                   name=f"GOOG adjusted close, {len(points)} days")])


def horse_scene() -> Scene:
    """The outline of scikit-image's horse, traced by marching squares: a dense contour
    with the automatic control points and graph, which leave it without markers so that
    it reads as a curve."""
    from skimage import data, measure

    contour = max(measure.find_contours(data.horse().astype(float), 0.5), key=len)
    points = contour[:-1, ::-1] * [1.0, -1.0]       # (x, y up); the last repeats the first
    scene = Scene.from_points(points, kind="catmull-rom", size=(520, 440), closed=True,
                              name=f"skimage horse contour, {len(points)} keys")
    return scene


#: Scene files made by this script (``--scenes``), by name.
MADE_SCENES: dict[str, Callable[[], Scene]] = {
    "trefoil_knot": trefoil_scene,
    "trefoil_tubes": lambda: trefoil_scene(tubes=True),
    "easing_legend_axes": easing_scene,
    "goog_prices": prices_scene,
    "horse_contour": horse_scene,
}


# --------------------------------------------------------------------------- pictures


def run(arguments: list[str]) -> None:
    """``splineview ARGUMENTS``, printed, from the repository's root; stop on an error."""
    print("$ splineview " + shlex.join(arguments))
    code = splineview(arguments)
    if code != 0:
        raise SystemExit(f"splineview {shlex.join(arguments)} exited with {code}")


def commands() -> list[list[str]]:
    """Every command that makes a picture of the gallery and the README."""
    found = [["render", f"docs/gallery/{p.name}", "-o", f"docs/gallery/{p.stem}.png"]
             for p in sorted(GALLERY.glob("*.json"))]
    found += [["basis", *words, "-o", f"docs/gallery/{name}.png"]
              for name, words in BASIS_PLOTS.items()]
    found += [COMPARE, ["render", "-o", "docs/images/demo.png"]]
    return found


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true",
                        help="only check that every picture exists")
    parser.add_argument("--scenes", action="store_true",
                        help="first write the made scene files again (MADE_SCENES)")
    args = parser.parse_args(argv)
    import os

    os.chdir(ROOT)
    if args.check:
        missing = [c[c.index("-o") + 1] for c in commands()
                   if not (ROOT / c[c.index("-o") + 1]).exists()]
        for path in missing:
            print(f"missing: {path}", file=sys.stderr)
        return 1 if missing else 0
    if args.scenes:
        for name, make in MADE_SCENES.items():
            target = GALLERY / f"{name}.json"
            make().save(target)
            print(f"wrote {target.relative_to(ROOT)}")
    IMAGES.mkdir(parents=True, exist_ok=True)
    for arguments in commands():
        run(arguments)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
