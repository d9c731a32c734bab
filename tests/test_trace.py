"""Tracing real images that ship with scikit-image, against the images' own edges.

The reference is computed here from the pixels alone, not from find_contours: the edge of
the ink is the set of points halfway between an ink pixel and a 4-neighbour of paper
(where the true boundary of a thresholded image lies, to half a pixel). Every point of
every traced curve must lie within ``tolerance + 0.75`` px of that edge (the tolerance of
the fit, plus what marching squares may cut off at a diagonal step), and every edge point
within the same distance of a curve (coverage). The ink's area is compared with the area
the closed curves enclose.
"""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image
from scipy.spatial import cKDTree

from tests.conftest import require
from viewer.scene import SceneError
from viewer.scene.trace import ink_mask, outlines, scene_from_image

try:
    from skimage import data as skimage_data
except ImportError:  # tracing needs scikit-image: skipped here, a failure in CI
    skimage_data = None


@pytest.fixture(autouse=True)
def _needs_scikit_image():
    require(skimage_data is not None, "scikit-image (pip install scikit-image) is missing")

SLACK = 0.75  # px: marching squares cuts a diagonal step by up to 1/√2 − ½ ... rounded up


def save(tmp_path, name: str, pixels: np.ndarray) -> str:
    path = tmp_path / f"{name}.png"
    Image.fromarray(pixels).save(path)
    return str(path)


def edge_points(ink: np.ndarray) -> np.ndarray:
    """Midpoints between ink pixels and their 4-neighbours of paper, in scene (x, y)."""
    padded = np.pad(ink, 1)
    height = ink.shape[0]
    points = []
    for dr, dc in ((0, 1), (0, -1), (1, 0), (-1, 0)):
        neighbour = np.roll(padded, (-dr, -dc), axis=(0, 1))
        rows, cols = np.nonzero(padded & ~neighbour)
        rows, cols = rows - 1 + dr / 2, cols - 1 + dc / 2
        points.append(np.column_stack([cols, height - 1 - rows]))
    return np.vstack(points)


def traced_points(scene, per_segment: int = 256) -> list[np.ndarray]:
    return [spec.to_curve().sample(per_segment) for spec in scene.curves]


def enclosed_area(scene) -> float:
    """Even-odd area of the closed curves: |shoelace| of the outer one minus the holes."""
    areas = []
    for points in traced_points(scene, 64):
        x, y = points[:, 0], points[:, 1]
        areas.append(0.5 * (x @ np.roll(y, -1) - y @ np.roll(x, -1)))
    return abs(float(np.sum(areas)))


def check_against_edges(scene, ink: np.ndarray, tolerance: float) -> None:
    edges = edge_points(ink)
    curves = np.vstack(traced_points(scene))
    near_edge, _ = cKDTree(edges).query(curves)
    assert near_edge.max() <= tolerance + SLACK, f"a curve strays {near_edge.max():.2f} px"
    covered, _ = cKDTree(curves).query(edges)
    assert covered.max() <= tolerance + SLACK, f"an edge is {covered.max():.2f} px from a curve"


@pytest.mark.parametrize("tolerance", [0.5, 1.0, 2.0])
def test_horse_silhouette(tmp_path, tolerance):
    horse = skimage_data.horse()  # True: paper; the horse is black
    path = save(tmp_path, "horse", (horse * 255).astype(np.uint8))
    scene = scene_from_image(path, tolerance=tolerance)
    ink = ~horse
    assert scene.size == (horse.shape[1], horse.shape[0])
    assert all(spec.kind == "bezier" and spec.closed for spec in scene.curves)
    check_against_edges(scene, ink, tolerance)
    # Far fewer keys than the outline has pixels, and the enclosed area is the ink's.
    assert sum(len(spec.points) for spec in scene.curves) < edge_points(ink).shape[0] / 3
    assert enclosed_area(scene) == pytest.approx(ink.sum(), rel=0.01)


def test_camera_thresholded(tmp_path):
    camera = skimage_data.camera()
    path = save(tmp_path, "camera", camera)
    scene = scene_from_image(path, tolerance=1.0, threshold=0.35)
    ink = camera / 255.0 < 0.35
    # Outlines shorter than min_length (8 px) are dropped: specks of ink and pinholes of
    # paper. Any blob or hole of 12 pixels or more has a longer outline, so the edges of
    # the ink without smaller ones must all be covered.
    from skimage import morphology

    kept = morphology.remove_small_objects(ink, max_size=11)
    kept = morphology.remove_small_holes(kept, max_size=11)
    assert len(scene.curves) > 10
    curves = np.vstack(traced_points(scene))
    near_edge, _ = cKDTree(edge_points(ink)).query(curves)
    assert near_edge.max() <= 1.0 + SLACK
    covered, _ = cKDTree(curves).query(edge_points(kept))
    assert covered.max() <= 1.0 + SLACK


def test_light_ink_with_invert_and_transparency(tmp_path):
    rgba = np.zeros((80, 120, 4), dtype=np.uint8)  # transparent black: counts as paper
    rgba[20:60, 30:90] = [255, 255, 255, 255]  # an opaque white box: paper too
    rgba[25:55, 35:85] = [0, 0, 0, 255]  # an opaque black box inside it: the ink
    path = tmp_path / "box.png"
    Image.fromarray(rgba, mode="RGBA").save(path)
    dark = scene_from_image(path, tolerance=0.5)
    assert len(dark.curves) == 1  # the black box; transparent and white are both paper
    light = scene_from_image(path, tolerance=0.5, invert=True)
    assert len(light.curves) == 2  # paper around the box: the image border and the hole
    x, y = np.vstack(traced_points(dark)).T
    assert x.min() == pytest.approx(34.5, abs=0.5) and x.max() == pytest.approx(84.5, abs=0.5)


def test_masks_and_outlines_directly():
    grey = np.ones((10, 10))
    grey[2:8, 3:6] = 0.0
    mask = ink_mask(grey)
    assert mask.sum() == 18
    (outline,) = outlines(mask, min_length=0)
    # The marching-squares outline of a 6 × 3 block: halfway to the paper all round.
    assert outline[:, 0].min() == 1.5 and outline[:, 0].max() == 7.5
    assert outline[:, 1].min() == 2.5 and outline[:, 1].max() == 5.5
    assert outlines(mask, min_length=100) == []


@pytest.mark.parametrize(
    "pixels, options, message",
    [
        (np.full((8, 8), 255, np.uint8), {}, "one grey level"),
        (np.full((8, 8), 0, np.uint8), {"threshold": 0.5}, "the whole image is ink"),
        (np.eye(8, dtype=np.uint8) * 255, {"threshold": 2}, r"threshold: expected a grey"),
        (np.eye(8, dtype=np.uint8) * 255, {"min_length": 1000}, "no outline is 1000 pixels"),
        (np.eye(8, dtype=np.uint8) * 255, {"tolerance": 0}, "tolerance: must be > 0"),
    ],
)
def test_errors_name_the_file(tmp_path, pixels, options, message):
    path = save(tmp_path, "bad", pixels)
    with pytest.raises(SceneError, match=message) as caught:
        scene_from_image(path, **options)
    assert str(caught.value).startswith(path)


def test_not_an_image(tmp_path):
    path = tmp_path / "text.png"
    path.write_text("hello")
    with pytest.raises(SceneError, match="not an image: Pillow recognises none of its image "
                       r"formats in it \(it is text starting 'hello'\)"):
        scene_from_image(path)
    with pytest.raises(SceneError, match="cannot read"):
        scene_from_image(tmp_path / "missing.png")
