"""Key markers' level of detail (viewer.layers.thin_out): its packed-integer sort keeps
exactly the markers of the three-key lexsort it replaced, and the rule itself holds."""

from __future__ import annotations

import numpy as np
import pytest

import viewer.layers as layers
from viewer.layers import thin_out


def lexsort_thin_out(pixels, cell_px, groups=None):
    """The same function with its general path forced (no group fits the packed key)."""
    saved = layers._CELL_GROUPS
    layers._CELL_GROUPS = -1
    try:
        return thin_out(pixels, cell_px, groups)
    finally:
        layers._CELL_GROUPS = saved


@pytest.mark.parametrize("seed", range(40))
def test_the_packed_sort_keeps_what_the_lexsort_keeps(seed):
    rng = np.random.default_rng(seed)
    count = int(rng.integers(0, 500))
    pixels = rng.normal(0.0, [5.0, 60.0, 900.0, 4e6][seed % 4], size=(count, 2))
    if count and seed % 3 == 0:
        pixels[rng.integers(0, count, 4)] = np.nan            # behind a perspective eye
    if count and seed % 5 == 0:
        pixels[: count // 2] = pixels[0]                       # repeated keys
    cell = rng.choice([4.5, 20.0], size=count) if seed % 2 else 4.5
    groups = None if seed % 4 == 0 else rng.integers(0, 30, count)
    kept = thin_out(pixels, cell, groups)
    np.testing.assert_array_equal(kept, lexsort_thin_out(pixels, cell, groups))


def test_one_marker_per_occupied_cell_and_group():
    pixels = np.array([[0.5, 0.5], [1.0, 1.0], [10.0, 0.0], [0.7, 0.2], [0.6, 0.6]])
    groups = np.array([0, 0, 0, 1, 1])
    np.testing.assert_array_equal(thin_out(pixels, 4.5, groups), [0, 2, 3])
    np.testing.assert_array_equal(thin_out(pixels, 4.5), [0, 2])
