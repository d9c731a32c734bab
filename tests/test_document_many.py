"""The document's per-frame change check over many objects: arrays beside the keys are
compared one by one for every curve that has one, also a curve that got one through the
owner after the document was made."""

from __future__ import annotations

import numpy as np

from viewer.document import Document
from viewer.scene import CurveSpec, Scene


def test_a_per_key_array_given_after_the_document_is_watched_in_place():
    scene = Scene(curves=[CurveSpec("kochanek-bartels", [[0, 0], [1, 1], [2, 0], [3, 1]])])
    document = Document(scene)
    assert document.update() == {}
    scene.curves[0].tension = np.zeros(4)      # the owner sets a field, and says so
    document.set(0)
    scene.curves[0].tension[2] = 0.5           # then a script writes into it
    assert document.update() == {0: None}
    scene.curves.append(CurveSpec("kochanek-bartels", [[0, 0], [1, 2], [2, 0]],
                                  bias=np.zeros(3)))
    document.append()
    scene.curves[1].bias[1] = 0.3
    assert document.update() == {1: None}


def test_many_unchanged_curves_report_nothing_and_one_field_set_is_found():
    rng = np.random.default_rng(2)
    scene = Scene(curves=[CurveSpec("catmull-rom", rng.uniform(0, 9, (6, 2)), alpha=0.5)
                          for _ in range(3000)])
    document = Document(scene)
    before = document.revisions()
    assert document.update() == {}
    assert document.curves()[5] is document.curves()[5]
    scene.curves[1234].color = "#ff0000"
    scene.curves[2999].points[5] = (1.0, 1.0)
    assert document.update() == {1234: None, 2999: (5,)}
    now = document.revisions()
    assert np.flatnonzero(now != before).tolist() == [1234, 2999]
