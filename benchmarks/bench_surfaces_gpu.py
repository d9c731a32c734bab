"""Surfaces on the GPU against pyvista (VTK) showing a CPU tessellation of the same accuracy.

Issue 19's figures (targets: ≤ 0.5× pyvista for the first picture, ≤ 0.25× for the edited
frame), in one run, interleaved, min and median of ``--repeat``:

- **teapot, first picture in a fresh process**: ``python -c`` that imports, reads the
  teapot (../shared/data/teapot.bpt), draws it at 800 × 600 with 4× multisampling and
  writes a PNG, timed as a whole process. splineview: EGL context, shader compilation,
  the indexed net uploaded, the GPU tessellation at ¼ px (viewer/gl/surfaces.py).
  pyvista: the same patches tessellated on the CPU (numpy) to the same ¼ px bound (each
  patch's level by Wang's formula on its projected rows and columns, as surface.tesc
  computes it, one level per patch), with analytic normals, shown by an off-screen
  ``pyvista.Plotter`` (VTK through EGL or the X display) and saved with ``screenshot``.
- **edited frame of a 32 × 32 net**: a uniform bicubic B-spline net (29 × 29 patches),
  one control point moved, the next frame drawn (no read-back; ``ctx.finish()`` /
  ``plotter.render()``). splineview converts the whole net to Bezier patches again (one
  numpy product), finds the indexed net's layout unchanged and writes the changed
  vertex records in place (``SurfaceRenderer.update``), and draws; pyvista gets the
  4 × 4 patches the point moves tessellated again into its mesh's points and normals in
  place (the least a CPU tessellation must redo) and renders.

    .venv/bin/python benchmarks/bench_surfaces_gpu.py [--repeat 5] [--busy]

pyvista comes with the ``bench`` extra (``pip install -e .[bench]``). Without a
display, VTK needs its EGL build or ``xvfb-run``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from math import comb
from pathlib import Path

import numpy as np
from bench_peers import busy_core  # a second process spinning on one core

ROOT = Path(__file__).resolve().parent.parent
SHARED = Path(os.environ.get("SPLINEVIEW_SHARED_DATA") or ROOT.parent / "shared" / "data")
TEAPOT = SHARED / "teapot.bpt"
SIZE = (800, 600)
EYE, TARGET, UP = (5.0, -6.5, 4.5), (0.0, 0.0, 1.5), (0.0, 0.0, 1.0)
FOV = 35.0

# ---- shared by both sides (and imported by the fresh processes)


def read_bpt(path: Path) -> np.ndarray:
    """The patches of a .bpt file, (N, 4, 4, 3)."""
    words = open(path).read().split()
    count = int(words[0])
    numbers = np.array(words[1:], dtype=np.float64).reshape(count, 50)
    return numbers[:, 2:].reshape(count, 4, 4, 3)

def bernstein(t, nu=0):
    t = np.asarray(t, dtype=np.float64)[:, None]
    k = np.arange(4)
    if nu == 0:
        return np.array([comb(3, i) for i in k]) * t**k * (1 - t) ** (3 - k)
    j = np.arange(3)
    quad = np.array([comb(2, i) for i in j]) * t**j * (1 - t) ** (2 - j)
    zero = np.zeros((len(t), 1))
    padded = np.concatenate([zero, quad, zero], axis=1)
    return 3 * (padded[:, :-1] - padded[:, 1:])

def patch_levels(patches, mvp, size, tolerance=0.25):
    """One level per patch: Wang's bound on its projected rows and columns (surface.tesc)."""
    flat = patches.reshape(-1, 3)
    clip = np.c_[flat, np.ones(len(flat))] @ mvp.T
    px = (clip[:, :2] / clip[:, 3:] * 0.5 + 0.5) * np.asarray(size, dtype=np.float64)
    px = px.reshape(len(patches), 4, 4, 2)
    w = clip[:, 3].reshape(len(patches), 16)
    second = np.concatenate([
        np.linalg.norm(px[:, :-2] - 2 * px[:, 1:-1] + px[:, 2:], axis=-1).reshape(len(px), -1),
        np.linalg.norm(px[:, :, :-2] - 2 * px[:, :, 1:-1] + px[:, :, 2:],
                       axis=-1).reshape(len(px), -1),
    ], axis=1).max(axis=1)
    ratio = w.max(axis=1) / w.min(axis=1)
    return np.clip(np.ceil(np.sqrt(0.75 * second / tolerance * ratio)), 2, 64).astype(int)

def tessellate(patches, levels):
    """(points, normals, triangles) of each patch on a (level + 1)^2 grid, by level groups."""
    points, normals, faces, start = [], [], [], 0
    for level in np.unique(levels):
        group = patches[levels == level]
        t = np.linspace(0, 1, level + 1)
        b, d = bernstein(t), bernstein(t, 1)
        p = np.einsum("ui,vj,nijc->nuvc", b, b, group)
        su = np.einsum("ui,vj,nijc->nuvc", d, b, group)
        sv = np.einsum("ui,vj,nijc->nuvc", b, d, group)
        n = np.cross(su, sv)
        length = np.linalg.norm(n, axis=-1, keepdims=True)
        n = np.where(length > 0, n / np.where(length > 0, length, 1), [0.0, 0.0, 1.0])
        m = level + 1
        i, j = np.meshgrid(np.arange(level), np.arange(level), indexing="ij")
        a = (i * m + j).ravel()
        quads = np.stack([a, a + m, a + m + 1, a + 1], axis=1)
        tris = np.concatenate([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]])
        offsets = start + np.arange(len(group))[:, None, None] * m * m
        faces.append((tris[None] + offsets).reshape(-1, 3))
        points.append(p.reshape(-1, 3))
        normals.append(n.reshape(-1, 3))
        start += len(group) * m * m
    return np.concatenate(points), np.concatenate(normals), np.concatenate(faces)

def view(eye, target, up, fov, size):
    from viewer.camera import look_at, perspective
    return perspective(fov, size[0] / size[1], 0.1, 100.0) @ look_at(eye, target, up)



_IMPORTS = r'''
import sys
sys.path.insert(0, "benchmarks")
import numpy as np
from bench_surfaces_gpu import EYE, FOV, TARGET, UP, patch_levels, read_bpt, tessellate, view
'''

SPLINEVIEW_FIRST = _IMPORTS + r'''
from PIL import Image
from viewer.gl.context import create_offscreen_context
from viewer.gl.surfaces import SurfaceRenderer
from viewer.layers import SurfaceStyle
size = (800, 600)
patches = read_bpt(sys.argv[1])
ctx = create_offscreen_context()
color = ctx.renderbuffer(size, 4, samples=4); depth = ctx.depth_renderbuffer(size, samples=4)
fbo = ctx.framebuffer([color], depth)
plain = ctx.framebuffer([ctx.renderbuffer(size, 4)])
fbo.use(); fbo.clear(1.0, 1.0, 1.0, 0.0, depth=1.0)
surfaces = SurfaceRenderer(ctx)
mvp = view(EYE, TARGET, UP, FOV, size)
surfaces.draw(surfaces.upload(patches), SurfaceStyle((0.8, 0.55, 0.3, 1.0)), mvp, size)
ctx.copy_framebuffer(plain, fbo)
Image.frombytes("RGB", size, plain.read(components=3)).transpose(1).save(sys.argv[2])
'''

PYVISTA_FIRST = _IMPORTS + r'''
import pyvista as pv
size = (800, 600)
patches = read_bpt(sys.argv[1])
mvp = view(EYE, TARGET, UP, FOV, size)
points, normals, faces = tessellate(patches, patch_levels(patches, mvp, size))
mesh = pv.PolyData(points, np.c_[np.full(len(faces), 3), faces].ravel())
mesh.point_data["Normals"] = normals
mesh.point_data.active_normals_name = "Normals"
plotter = pv.Plotter(off_screen=True, window_size=size)
plotter.enable_anti_aliasing("msaa", multi_samples=4)
plotter.add_mesh(mesh, color=(0.8, 0.55, 0.3), interpolation="gouraud")
plotter.camera_position = [EYE, TARGET, UP]
plotter.camera.view_angle = FOV
plotter.screenshot(sys.argv[2])
'''


def _fresh(code: str, output: Path) -> float:
    start = time.perf_counter()
    subprocess.run([sys.executable, "-c", code, str(TEAPOT), str(output)],
                   check=True, cwd=ROOT)
    return time.perf_counter() - start


def bspline_net(n: int = 32) -> np.ndarray:
    t = np.linspace(0, 10, n)
    X, Y = np.meshgrid(t, t, indexing="ij")
    return np.stack([X, Y, 0.8 * np.sin(0.9 * X) * np.cos(0.7 * Y)], axis=-1)


def bspline_to_bezier(net: np.ndarray) -> np.ndarray:
    """The uniform bicubic B-spline net's Bezier patches, (pu * pv, 4, 4, 3)."""
    from splines import basis

    change = np.linalg.solve(basis.BEZIER, basis.BSPLINE)      # B-spline G -> Bezier points
    rows, cols = net.shape[:2]
    i = np.arange(rows - 3)[:, None] + np.arange(4)
    j = np.arange(cols - 3)[:, None] + np.arange(4)
    windows = net[i[:, None, :, None], j[None, :, None, :]]      # (pu, pv, 4, 4, 3)
    return np.einsum("ai,bj,uvijc->uvabc", change, change, windows).reshape(-1, 4, 4, 3)


class SplineviewEdit:
    def __init__(self, net: np.ndarray) -> None:
        from viewer.gl.context import create_offscreen_context
        from viewer.gl.surfaces import SurfaceRenderer
        from viewer.layers import SurfaceStyle

        self.ctx = create_offscreen_context()
        color = self.ctx.renderbuffer(SIZE, 4, samples=4)
        depth = self.ctx.depth_renderbuffer(SIZE, samples=4)
        self.fbo = self.ctx.framebuffer([color], depth)
        self.surfaces = SurfaceRenderer(self.ctx)
        self.style = SurfaceStyle((0.8, 0.55, 0.3, 1.0))
        self.mvp = view((18.0, -9.0, 12.0), (5.0, 5.0, 0.0), UP, FOV, SIZE)
        self.net = net.copy()
        self.mesh = None
        self.frame()

    def frame(self) -> None:
        patches = bspline_to_bezier(self.net)
        if self.mesh is None or not self.surfaces.update(self.mesh, patches):
            if self.mesh is not None:
                self.mesh.release()
            self.mesh = self.surfaces.upload(patches)
        self.fbo.use()
        self.fbo.clear(1.0, 1.0, 1.0, 0.0, depth=1.0)
        self.surfaces.draw(self.mesh, self.style, self.mvp, SIZE)
        self.ctx.finish()

    def move(self, i: int, j: int, dz: float) -> None:
        self.net[i, j, 2] += dz
        self.frame()


class PyvistaEdit:
    def __init__(self, net: np.ndarray) -> None:
        import pyvista as pv

        self.net = net.copy()
        self.mvp = view((18.0, -9.0, 12.0), (5.0, 5.0, 0.0), UP, FOV, SIZE)
        patches = bspline_to_bezier(self.net)
        # NB: one level for every patch (the largest), so that a patch's points sit at a
        # fixed place in the mesh and an edit can rewrite them in place.
        self.level = int(patch_levels(patches, self.mvp, SIZE).max())
        self.pv_patches = (net.shape[0] - 3, net.shape[1] - 3)
        points, normals, faces = tessellate(patches, np.full(len(patches), self.level))
        self.mesh = pv.PolyData(points, np.c_[np.full(len(faces), 3), faces].ravel())
        self.mesh.point_data["Normals"] = normals
        self.mesh.point_data.active_normals_name = "Normals"
        self.plotter = pv.Plotter(off_screen=True, window_size=SIZE)
        self.plotter.enable_anti_aliasing("msaa", multi_samples=4)
        self.plotter.add_mesh(self.mesh, color=(0.8, 0.55, 0.3), interpolation="gouraud")
        self.plotter.camera_position = [(18.0, -9.0, 12.0), (5.0, 5.0, 0.0), UP]
        self.plotter.camera.view_angle = FOV
        # NB: Plotter.render() draws nothing until the plotter has been shown once.
        self.plotter.show(auto_close=False, interactive=False)
        self.plotter.render()

    def move(self, i: int, j: int, dz: float) -> None:
        self.net[i, j, 2] += dz
        pu, pv_ = self.pv_patches
        a = np.arange(max(i - 3, 0), min(i, pu - 1) + 1)
        b = np.arange(max(j - 3, 0), min(j, pv_ - 1) + 1)
        touched = (a[:, None] * pv_ + b[None, :]).ravel()
        sub = self.net[max(i - 3, 0):min(i, pu - 1) + 4, max(j - 3, 0):min(j, pv_ - 1) + 4]
        patches = bspline_to_bezier(sub)
        points, normals, _ = tessellate(patches, np.full(len(patches), self.level))
        m = (self.level + 1) ** 2
        where = (touched[:, None] * m + np.arange(m)).ravel()
        self.mesh.points[where] = points
        self.mesh.point_data["Normals"][where] = normals
        self.mesh.Modified()
        self.plotter.render()


def _stats(times: list[float]) -> str:
    return f"min {1e3 * min(times):8.1f}  median {1e3 * statistics.median(times):8.1f} ms"


def _edit_worker(which: str, count: int) -> None:
    """Time ``count`` edits in this process and print them (ms, one a line)."""
    net = bspline_net(32)
    editor = SplineviewEdit(net) if which == "splineview" else PyvistaEdit(net)
    rng = np.random.default_rng(1)
    for _ in range(count):
        i, j = (int(v) for v in rng.integers(3, 29, size=2))
        start = time.perf_counter()
        editor.move(i, j, 0.05)
        print(1e3 * (time.perf_counter() - start))
    if which == "pyvista":
        print(f"# level {editor.level}")


def _edits(which: str, count: int) -> tuple[list[float], list[str]]:
    # NB: a process of its own each: VTK's GLX context and our EGL one refuse to share one.
    result = subprocess.run([sys.executable, __file__, "--edit-worker", which, "--count",
                             str(count)], check=True, cwd=ROOT, capture_output=True, text=True)
    lines = result.stdout.split("\n")
    return ([float(v) / 1e3 for v in lines if v and not v.startswith("#")],
            [v for v in lines if v.startswith("#")])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--busy", action="store_true", help="also with one core busy")
    parser.add_argument("--edit-worker", choices=("splineview", "pyvista"), help=argparse.SUPPRESS)
    parser.add_argument("--count", type=int, default=20, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.edit_worker:
        _edit_worker(args.edit_worker, args.count)
        return
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder)
        for busy in (False, True) if args.busy else (False,):
            with busy_core(busy):
                label = " (one core busy)" if busy else ""
                ours, theirs = [], []
                for _ in range(args.repeat):
                    ours.append(_fresh(SPLINEVIEW_FIRST, out / "teapot-splineview.png"))
                    theirs.append(_fresh(PYVISTA_FIRST, out / "teapot-pyvista.png"))
                print(f"teapot first picture{label}:\n  splineview {_stats(ours)}\n"
                      f"  pyvista    {_stats(theirs)}\n  ratio (median) "
                      f"{statistics.median(ours) / statistics.median(theirs):.2f}")
                ours, theirs, notes = [], [], []
                for _ in range(args.repeat):
                    ours += _edits("splineview", 10)[0]
                    times, note = _edits("pyvista", 10)
                    theirs += times
                    notes += note
                print(f"32 x 32 net, one point moved, next frame{label} (pyvista: "
                      f"{notes[0].strip('# ')} per patch):\n  splineview {_stats(ours)}\n"
                      f"  pyvista    {_stats(theirs)}\n  ratio (median) "
                      f"{statistics.median(ours) / statistics.median(theirs):.2f}")


if __name__ == "__main__":
    main()
