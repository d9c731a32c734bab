"""Scene file speed: load (parse + validate + build the curve) and save, 10^4..10^6 keys,
against the standard library reading and writing the same data.

- ``load``: :meth:`Scene.load` — read, decode with msgspec into the declared Structs,
  build the dataclasses, run every check (the kind's constructor included);
- ``json.load``: the stdlib parsing the same file into dicts and lists (no checks);
- ``save``: :meth:`Scene.save` — validate, encode, write to a temporary file, fsync, rename;
- ``json.dump``: the stdlib writing ``scene.to_dict()`` to a file (no checks, no fsync);
  ``json.dumps``: the same through the C encoder in one string, for reference.

Each figure is the best of ``--repeat`` runs (default 3), in seconds.

``--edits CURVES``: a window's autosave instead — one key moved, then saved, through
:meth:`Scene.save` and :class:`viewer.document.Document` (which checks only what changed).

Run: .venv/bin/python benchmarks/bench_scene_io.py [--repeat N] [--keys 10000,100000,1000000]
     .venv/bin/python benchmarks/bench_scene_io.py --edits 1000 --repeat 9
"""

from __future__ import annotations

import argparse
import json
import platform
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from viewer.scene import CurveSpec, Scene


def best(function: Callable[[], object], repeat: int) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times)


def measure(scene: Scene, path: Path, repeat: int) -> dict[str, float]:
    """Seconds for splineview and the standard library on the same scene and file."""
    plain = path.with_suffix(".plain.json")
    times = {"save": best(lambda: scene.save(path), repeat),
             "load": best(lambda: Scene.load(path), repeat)}
    assert Scene.load(path) == scene

    def stdlib_load() -> object:
        with open(path, encoding="utf-8") as file:
            return json.load(file)

    data = stdlib_load()

    def stdlib_dump() -> None:
        with open(plain, "w", encoding="utf-8") as file:
            json.dump(data, file)

    times["json.load"] = best(stdlib_load, repeat)
    times["json.dump"] = best(stdlib_dump, repeat)
    times["json.dumps"] = best(lambda: plain.write_text(json.dumps(data), encoding="utf-8"),
                               repeat)
    return times


def edit_and_save(curves: int, repeat: int) -> None:
    """A window's autosave: one key moved, then the scene saved, ``curves`` curves × 8
    keys. :meth:`Scene.save` validates (and builds) every curve; :meth:`Document.save`
    only the one that changed since its last save. Interleaved, milliseconds."""
    from viewer.document import Document

    generator = np.random.default_rng(7)
    scene = Scene(curves=[CurveSpec("catmull-rom", generator.uniform(0, 100, (8, 2)),
                                    alpha=0.5) for _ in range(curves)])
    folder = Path(tempfile.mkdtemp())
    document = Document(scene)
    document.save(folder / "document.json")
    times: dict[str, list[float]] = {"Scene.save": [], "Document.save": []}
    for step in range(repeat):
        scene.curves[curves // 2].points[3, 0] += 0.5 if step % 2 else -0.5
        # NB: the document's save comes first: it finds the moved key itself.
        for name, save in (("Document.save", document.save), ("Scene.save", scene.save)):
            start = time.perf_counter()
            save(folder / f"{name}.json")
            times[name].append(1e3 * (time.perf_counter() - start))
    assert (folder / "Scene.save.json").read_bytes() == (folder / "Document.save.json"
                                                        ).read_bytes()
    for name, values in times.items():
        print(f"{name}, one key moved, {curves} curves × 8 keys: min {min(values):.1f} ms, "
              f"median {sorted(values)[len(values) // 2]:.1f} ms")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--keys", default="10000,100000,1000000")
    parser.add_argument("--edits", type=int, default=0, metavar="CURVES",
                        help="only the autosave case: one key moved then saved, CURVES curves")
    options = parser.parse_args()
    if options.edits:
        edit_and_save(options.edits, max(options.repeat, 5))
        return
    generator = np.random.default_rng(0)
    folder = Path(tempfile.mkdtemp())
    print(f"python {platform.python_version()}, numpy {np.__version__}, "
          f"best of {options.repeat}, seconds")
    header = ("keys", "kind", "file MB", "load", "json.load", "ratio", "save", "json.dump",
              "ratio", "json.dumps")
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    for count in (int(k) for k in options.keys.split(",")):
        for kind in ("natural", "b-spline"):
            points = np.cumsum(generator.standard_normal((count, 2)), axis=0)
            path = folder / f"{kind}-{count}.json"
            t = measure(Scene(curves=[CurveSpec(kind, points)]), path, options.repeat)
            size = path.stat().st_size / 1e6
            print(f"| {count} | {kind} | {size:.1f} | {t['load']:.3f} | {t['json.load']:.3f} | "
                  f"{t['load'] / t['json.load']:.2f} | {t['save']:.3f} | {t['json.dump']:.3f} | "
                  f"{t['save'] / t['json.dump']:.2f} | {t['json.dumps']:.3f} |")


if __name__ == "__main__":
    main()
