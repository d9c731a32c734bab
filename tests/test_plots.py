"""Blending-function plots and comparison sheets, rendered by viewer.gl.renderer (EGL llvmpipe)."""

from __future__ import annotations

import numpy as np
import pytest

from viewer.export.plots import (
    FUNCTION_COLORS,
    basis_plot,
    basis_scene,
    compare_image,
    compare_variants,
    geometry_labels,
    nice_ticks,
)
from viewer.scene import KINDS, Scene, parse_color

# Textbook blending functions written out by hand (independent of splines.basis).
HERMITE_BY_HAND = [
    lambda u: 2 * u**3 - 3 * u**2 + 1,
    lambda u: -2 * u**3 + 3 * u**2,
    lambda u: u**3 - 2 * u**2 + u,
    lambda u: u**3 - u**2,
]
BSPLINE_BY_HAND = [
    lambda u: (1 - u) ** 3 / 6,
    lambda u: (3 * u**3 - 6 * u**2 + 4) / 6,
    lambda u: (-3 * u**3 + 3 * u**2 + 3 * u + 1) / 6,
    lambda u: u**3 / 6,
]


def plot_to_value(labels, pixels):
    x0, y0, x1, y1 = labels["plot"]
    lo, hi = labels["y_range"]
    return np.stack([(pixels[:, 0] - x0) / (x1 - x0),
                     lo + (pixels[:, 1] - y0) / (y1 - y0) * (hi - lo)], axis=1)


@pytest.mark.parametrize("kind, by_hand", [("hermite", HERMITE_BY_HAND),
                                           ("b-spline", BSPLINE_BY_HAND)])
def test_plotted_curves_are_exactly_the_blending_functions(kind, by_hand):
    scene, labels = basis_scene(kind)
    functions = scene.curves[-8:-4]          # then the four legend swatches
    t = np.linspace(0, 1, 37)
    for spec, f in zip(functions, by_hand, strict=True):
        u, value = plot_to_value(labels, spec.to_curve().evaluate(t)).T
        np.testing.assert_allclose(value, f(u), atol=1e-12)


def test_y_range_covers_the_functions_with_round_ticks():
    scene, labels = basis_scene("cardinal", tension=-1.0)    # overshoots below 0 and above 1
    lo, hi = labels["y_range"]
    u = np.linspace(0, 1, 201)
    s = 1.0   # (1 - t) / 2 with t = -1
    overshoot = -s * u * (1 - u) ** 2          # the first function's minimum is below 0
    assert lo <= overshoot.min() and hi >= 1.0
    assert [v for v, _ in labels["ticks_y"]][0] == lo


def pixel_near(image, centre, color, radius=2):
    """Smallest colour distance to ``color`` within ``radius`` pixels of ``centre`` (y down)."""
    array = np.asarray(image, dtype=np.float64)
    x, y = int(round(centre[0])), int(round(centre[1]))
    patch = array[y - radius : y + radius + 1, x - radius : x + radius + 1]
    target = np.array(parse_color(color)[:3]) * 255
    return float(np.abs(patch - target).max(axis=2).min())


def test_basis_plot_draws_each_function_in_its_colour_where_it_is():
    image = basis_plot("hermite", size=(600, 400))
    assert image.size == (600, 400)
    _, labels = basis_scene("hermite", (600, 400))
    x0, y0, x1, y1 = labels["plot"]
    lo, hi = labels["y_range"]
    u = 0.8
    for f, color in zip(HERMITE_BY_HAND, FUNCTION_COLORS, strict=True):
        x = x0 + (x1 - x0) * u
        y = y0 + (y1 - y0) * (f(u) - lo) / (hi - lo)
        assert pixel_near(image, (x, 400 - y), color) < 40, color
    # Text: tick labels under the u axis and legend text to the right are dark ink.
    array = np.asarray(image, dtype=np.float64).min(axis=2)
    assert (array[400 - int(y0) + 8 : 400 - int(y0) + 26, int(x0) - 10 : int(x0) + 10]
            < 128).any()
    legend = array[: 400 - int(y1) + 150, int(x1) + 60 :]
    assert (legend < 128).sum() > 200


def test_parameters_change_the_plot():
    plain = np.asarray(basis_plot("kochanek-bartels", size=(400, 300)), dtype=np.int16)
    tense = np.asarray(basis_plot("kochanek-bartels", size=(400, 300), tension=0.8),
                       dtype=np.int16)
    assert (np.abs(plain - tense).max(axis=2) > 100).sum() > 300


def test_labels_and_errors():
    assert geometry_labels("bezier") == ("b_0", "b_1", "b_2", "b_3")
    assert nice_ticks(0.0, 1.0).tolist() == [0.0, 0.2, 0.4, 0.6, 0.8, 1.0]
    with pytest.raises(ValueError, match="unknown kind 'spiral'"):
        basis_scene("spiral")
    with pytest.raises(ValueError, match="size"):
        basis_scene("bezier", size=(100, 100))


def test_compare_variants_every_kind_and_tensions():
    keys = np.array([[0, 0], [1, 2], [3, 2], [4, 0], [5, 1]], dtype=float)
    panels = compare_variants(keys)
    assert [label for label, _, _ in panels] == list(KINDS)
    bezier = dict((label, (spec, note)) for label, spec, note in panels)["bezier"]
    assert bezier == (None, "needs 3k+1 keys, got 5")
    tensions = compare_variants(keys, tensions=[0.0, 0.5])
    assert [spec.tension for _, spec, _ in tensions] == [0.0, 0.5]
    with pytest.raises(ValueError, match="not both"):
        compare_variants(keys, kinds=["natural"], tensions=[0.0])
    with pytest.raises(ValueError, match=r"kinds\[1\]: unknown kind"):
        compare_variants(keys, kinds=["natural", "nurbs"])


def test_compare_image_lays_out_labelled_panels():
    keys = np.array([[0, 0], [1, 2], [3, 2], [4, 0]], dtype=float)
    sheet = compare_image(keys, tensions=[0.0, 1.0], panel_size=(200, 150))
    assert sheet.size == (400, 150)
    array = np.asarray(sheet, dtype=np.int16)
    left, right = array[44:, :200], array[44:, 200:]
    # Tension 1 is the control polygon, tension 0 a rounder curve: the panels differ.
    assert (np.abs(left - right).max(axis=2) > 100).sum() > 100
    assert (array[:30, :120].min(axis=2) < 100).any()        # the label
    demo_sheet = compare_image(Scene.demo(), kinds=["natural", "bezier", "b-spline"],
                               panel_size=(160, 140), columns=2)
    assert demo_sheet.size == (320, 280)


def _runs(mask: np.ndarray) -> int:
    """Number of runs of True in a 1D mask."""
    mask = np.asarray(mask, dtype=np.int8)
    return int((np.diff(np.concatenate([[0], mask])) == 1).sum())


@pytest.mark.parametrize("kind", ["hermite", "b-spline"])
def test_basis_plot_has_one_legend(kind):
    # Issue 17: the scene's own legend (the functions are named) was drawn over the
    # plot's. Right of the plot, each function's colour is one swatch, in one column.
    image = basis_plot(kind)
    _, labels = basis_scene(kind)
    x0, y0, x1, y1 = labels["plot"]
    array = np.asarray(image, dtype=np.float64)
    margin = array[:, int(x1) + 8 :]
    for color in FUNCTION_COLORS:
        target = np.array(parse_color(color)[:3]) * 255
        rows = (np.abs(margin - target).max(axis=2) < 30).sum(axis=1) >= 10
        assert _runs(rows) == 1, color
    # And no framed box anywhere: the scene legend's grey frame is absent.
    frame = np.array(parse_color("#bfbfbf")[:3]) * 255
    assert ((np.abs(array - frame).max(axis=2) < 12).sum(axis=1) > 60).sum() == 0
