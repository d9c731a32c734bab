"""Scene file speed: load (parse + validate + build the curve) and save, 10^4..10^6 keys.

Run: .venv/bin/python benchmarks/bench_scene_io.py
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np

from viewer.scene import CurveSpec, Scene


def main() -> None:
    generator = np.random.default_rng(0)
    folder = Path(tempfile.mkdtemp())
    print(f"{'keys':>9} {'kind':>12} {'file MB':>8} {'save s':>7} {'load s':>7}")
    for count in (10**4, 10**5, 10**6):
        for kind in ("natural", "b-spline"):
            points = np.cumsum(generator.standard_normal((count, 2)), axis=0)
            scene = Scene(curves=[CurveSpec(kind, points)])
            path = folder / f"{kind}-{count}.json"
            start = time.perf_counter()
            scene.save(path)
            saved = time.perf_counter()
            loaded = Scene.load(path)
            done = time.perf_counter()
            assert loaded == scene
            size = path.stat().st_size / 1e6
            print(f"{count:>9} {kind:>12} {size:>8.1f} {saved - start:>7.2f} {done - saved:>7.2f}")


if __name__ == "__main__":
    main()
