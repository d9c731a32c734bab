"""Surface pictures against independent references.

- Silhouettes of the teapot, teacup, teaspoon and Gumbo against a dense CPU tessellation
  (Bernstein form in numpy, 24 × 24 quads per patch) filled by PIL's polygon rasterizer:
  intersection over union at least 0.98 at 320 × 240 (the teaspoon, thin, is lowest:
  PIL also fills the 1/5 px outline of its polygons).
- A sphere from 8 rational patches never shows the background inside its projected disc,
  at 1×, 10× and 100× zoom, looking at its seams and poles (where four patches meet and
  edges collapse to a point), without multisampling (one sample a pixel: a crack would
  show as the background colour itself); at ¼ px and with a 4 px tolerance, whose few
  triangles would open wide cracks if two patches tessellated an edge differently; and
  from inside, where every pixel's ray meets it once, so that a crack anywhere shows.
- Curvature and normal colours against the closed forms of the paraboloid z = x² + y²
  and a torus, pixel by pixel at projected surface points.
- Zebra stripes across a seam: two patches joined G2 keep the stripes' direction, two
  joined only G1 kink it (the textbook's reflection-line test).
- A surface 1e6 away from the origin draws the same picture as at the origin.
- The renderer draws a layer's SurfacePrimitive (its dispatch), opaque, depth-tested
  against the strokes drawn after it.
"""

from __future__ import annotations

import numpy as np
import pytest

import splines as sp
from tests.gpu import surface_models as models
from viewer.camera import look_at, perspective
from viewer.gl.renderer import Renderer
from viewer.gl.surfaces import SurfaceRenderer
from viewer.layers import (
    CURVATURE_COLORS,
    Layer,
    Polylines,
    Style,
    SurfacePrimitive,
    SurfaceStyle,
)

SIZE = (320, 240)
WHITE = (1.0, 1.0, 1.0)


@pytest.fixture(scope="module")
def surfaces(gl_ctx):
    renderer = SurfaceRenderer(gl_ctx)
    yield renderer
    renderer.release()


def _view(eye, target, fov=40.0, up=(0, 0, 1), size=SIZE):
    return perspective(fov, size[0] / size[1], 0.05, 500.0) @ look_at(eye, target, up)


def _picture(ctx, draw, size=SIZE, background=WHITE, samples=0) -> np.ndarray:
    """(height, width, 3) uint8, rows top-down, of what ``draw()`` puts in a fresh target."""
    previous = ctx.detect_framebuffer()
    color = ctx.renderbuffer(size, 4, samples=samples)
    depth = ctx.depth_renderbuffer(size, samples=samples)
    target = ctx.framebuffer([color], depth)
    owned = [target, depth, color]
    try:
        target.use()
        ctx.viewport = (0, 0, *size)
        target.clear(*background, 0.0, depth=1.0)
        draw()
        if samples:
            plain = ctx.renderbuffer(size, 4)
            resolved = ctx.framebuffer([plain])
            owned[:0] = [resolved, plain]
            ctx.copy_framebuffer(resolved, target)
            target = resolved
        data = np.frombuffer(target.read(components=3, alignment=1), dtype=np.uint8)
    finally:
        previous.use()
        for obj in owned:
            obj.release()
    return data.reshape(size[1], size[0], 3)[::-1]


def _draw(ctx, surfaces, patches, weights, style, mvp, **kw) -> np.ndarray:
    mesh = surfaces.upload(patches, weights)
    try:
        return _picture(ctx, lambda: surfaces.draw(mesh, style, mvp, kw.get("size", SIZE)), **kw)
    finally:
        mesh.release()


@pytest.mark.parametrize("model,up", [("teapot", (0, 0, 1)), ("teacup", (0, 1, 0)),
                                      ("teaspoon", (0, 0, 1)), ("gumbo", (0, 0, 1))])
def test_silhouettes_match_an_independent_rasterizer(gl_ctx, surfaces, shared_data, model, up):
    patches = models.read_bpt(shared_data / f"{model}.bpt")
    low, high = patches.reshape(-1, 3).min(0), patches.reshape(-1, 3).max(0)
    centre = 0.5 * (low + high)
    eye = centre + 0.95 * np.linalg.norm(high - low) * np.array([0.55, -0.7, 0.45])
    mvp = _view(eye, centre, up=up)
    image = _draw(gl_ctx, surfaces, patches, None, SurfaceStyle((0.3, 0.4, 0.8, 1.0)), mvp)
    gpu = (image != 255).any(axis=2)
    cpu = models.rasterize(models.tessellate(patches, per_patch=16), mvp, SIZE)
    assert cpu.sum() > 0.05 * cpu.size
    iou = (gpu & cpu).sum() / (gpu | cpu).sum()
    assert iou >= 0.98, f"{model}: IoU {iou:.4f}"


@pytest.fixture(scope="module")
def coarse_surfaces(gl_ctx):
    """Levels for 4 px: a level chosen differently on the two sides of an edge would leave
    cracks pixels wide."""
    renderer = SurfaceRenderer(gl_ctx, tolerance_px=4.0)
    yield renderer
    renderer.release()


@pytest.mark.parametrize("zoom", [1, 10, 100])
@pytest.mark.parametrize("eye,up", [((4.0, 0.0, 0.0), (0, 0, 1)),        # a seam corner
                                    ((0.0, 0.0, 4.0), (0, 1, 0)),        # the pole
                                    ((3.1, 1.2, 2.0), (0, 0, 1))])
@pytest.mark.parametrize("tolerance", ["quarter-pixel", "coarse"])
def test_sphere_never_shows_the_background(gl_ctx, surfaces, coarse_surfaces, zoom, eye, up,
                                           tolerance):
    surfaces = surfaces if tolerance == "quarter-pixel" else coarse_surfaces
    patches, weights = models.sphere(1.0)
    fov = 2 * np.degrees(np.arctan(np.tan(np.radians(35.0) / 2) / zoom))
    background = (0.0, 1.0, 0.0)
    style = SurfaceStyle((0.8, 0.2, 0.2, 1.0))
    image = _draw(gl_ctx, surfaces, patches, weights, style,
                  _view(eye, (0, 0, 0), fov=fov, up=up), background=background)
    shows = (image == (0, 255, 0)).all(axis=2)
    # The projected disc: angular radius asin(R / d) about the view's centre.
    d = np.linalg.norm(eye)
    radius_px = np.tan(np.arcsin(1.0 / d)) / np.tan(np.radians(fov) / 2) * SIZE[1] / 2
    y, x = np.mgrid[:SIZE[1], :SIZE[0]] + 0.5
    distance = np.hypot(x - SIZE[0] / 2, y - SIZE[1] / 2)
    # NB: the tessellated outline lies within the tolerance inside the true one.
    inside = distance < radius_px - 1.5 - surfaces.tolerance_px
    assert inside.sum() > 0.2 * inside.size
    assert not (shows & inside).any(), f"{(shows & inside).sum()} background pixels inside"
    # And the background is there outside it (the triangles' vertices lie on the sphere).
    assert shows[distance > radius_px + 1.5].all()
    # From inside, every pixel's ray meets the sphere once: a crack anywhere (not only
    # at the silhouette, where the far side cannot cover it) shows the background. NB: off
    # the centre, from where every seam (a great circle) and its chords look edge-on.
    inside_eye = np.array([0.35, -0.25, 0.3])
    inner = _draw(gl_ctx, surfaces, patches, weights, style,
                  _view(inside_eye, inside_eye + np.asarray(eye) / d, fov=fov, up=up),
                  background=background)
    cracks = (inner == (0, 255, 0)).all(axis=2)
    assert not cracks.any(), f"{cracks.sum()} background pixels seen from inside"


def _colors_at(image, points, mvp):
    """The picture's colours (0..1) at the pixels of scene points."""
    clip = np.c_[points, np.ones(len(points))] @ mvp.T
    ndc = clip[:, :2] / clip[:, 3:]
    col = np.floor((ndc[:, 0] + 1) / 2 * SIZE[0]).astype(int)
    row = np.floor((1 - ndc[:, 1]) / 2 * SIZE[1]).astype(int)
    return image[row, col] / 255.0


def _false_color(value, low, high):
    t = np.clip((value - low) / (high - low), 0, 1)
    stops = np.asarray(CURVATURE_COLORS)
    where = np.linspace(0, 1, len(stops))
    return np.stack([np.interp(t, where, stops[:, c]) for c in range(3)], axis=-1)


def test_paraboloid_curvature_and_normal_colours(gl_ctx, surfaces):
    patch = models.paraboloid()
    mvp = _view((0.0, -0.3, 9.0), (0.0, 0.0, 0.0), fov=18.0, up=(0, 1, 0))
    x, y = (a.ravel() for a in np.meshgrid(np.linspace(-0.9, 0.9, 25),
                                           np.linspace(-0.9, 0.9, 25)))
    points = np.c_[x, y, x**2 + y**2]
    q = 1 + 4 * x**2 + 4 * y**2
    cases = {
        "gaussian": (4 / q**2, (0.0, 4.0)),
        "mean": ((2 + 4 * x**2 + 4 * y**2) / q**1.5, (0.2, 2.0)),
    }
    for shading, (value, value_range) in cases.items():
        image = _draw(gl_ctx, surfaces, patch, None,
                      SurfaceStyle(shading=shading, curvature_range=value_range), mvp)
        got = _colors_at(image, points, mvp)
        expected = _false_color(value, *value_range)
        error = np.abs(got - expected)
        # NB: a pixel's centre is up to half a pixel from the point: the colour's slope.
        assert error.max() < 0.05, f"{shading}: {error.max():.3f}"
        assert error.mean() < 0.01
    image = _draw(gl_ctx, surfaces, patch, None, SurfaceStyle(shading="normals"), mvp)
    normal = np.c_[-2 * x, -2 * y, np.ones_like(x)] / np.sqrt(q)[:, None]
    assert np.abs(_colors_at(image, points, mvp) - (0.5 + 0.5 * normal)).max() < 0.03


def test_torus_gaussian_curvature_colours(gl_ctx, surfaces):
    major, minor = 2.0, 0.5
    patches, weights = models.torus(major, minor)
    mvp = _view((0.0, -0.01, 30.0), (0.0, 0.0, 0.0), fov=11.0, up=(0, 1, 0))
    # The upper half, seen from above: φ in (0, π) away from the silhouettes.
    phi, theta = (a.ravel() for a in np.meshgrid(np.linspace(0.35, np.pi - 0.35, 9),
                                                 np.linspace(0, 2 * np.pi, 40, endpoint=False)))
    rho = major + minor * np.cos(phi)
    points = np.c_[rho * np.cos(theta), rho * np.sin(theta), minor * np.sin(phi)]
    K = np.cos(phi) / (minor * rho)
    low, high = -1.0, 0.5
    image = _draw(gl_ctx, surfaces, patches, weights,
                  SurfaceStyle(shading="gaussian", curvature_range=(low, high)), mvp)
    error = np.abs(_colors_at(image, points, mvp) - _false_color(K, low, high))
    # NB: a pixel's centre is up to half a pixel from the point: K's slope near the hole.
    assert error.max() < 0.06, error.max()
    assert error.mean() < 0.015


def test_torus_mean_curvature_colours(gl_ctx, surfaces):
    major, minor = 2.0, 0.5
    patches, weights = models.torus(major, minor)
    mvp = _view((0.0, -0.01, 30.0), (0.0, 0.0, 0.0), fov=11.0, up=(0, 1, 0))
    phi, theta = (a.ravel() for a in np.meshgrid(np.linspace(0.35, np.pi - 0.35, 9),
                                                 np.linspace(0, 2 * np.pi, 40, endpoint=False)))
    rho = major + minor * np.cos(phi)
    points = np.c_[rho * np.cos(theta), rho * np.sin(theta), minor * np.sin(phi)]
    # |H| = (R + 2r cos φ) / (2r (R + r cos φ)); H > 0 where the normal points to the
    # centres of curvature (the tube's inside). Which way Su × Sv points is the model's:
    # read off one point of the numpy reference (the sign only).
    patch = sp.Surface("bezier", patches[0], weights=weights[0])
    at = patch.evaluate(0.5, 0.5)
    core = np.r_[at[:2] * major / np.hypot(*at[:2]), 0.0]
    inward = -np.sign(patch.normal(0.5, 0.5) @ (at - core))
    H = inward * (major + 2 * minor * np.cos(phi)) / (2 * minor * rho)
    low, high = sorted((inward * 0.5, inward * 1.5))
    image = _draw(gl_ctx, surfaces, patches, weights,
                  SurfaceStyle(shading="mean", curvature_range=(low, high)), mvp)
    error = np.abs(_colors_at(image, points, mvp) - _false_color(H, low, high))
    assert error.max() < 0.06, error.max()
    assert error.mean() < 0.015


def _stripe_orientations(gl_ctx, surfaces, right_x2):
    """Zebra of two patches joined along x = 0 (vertical in the picture): the left one
    z = 0.5x² + 0.4xy + 0.3y² on [-1, 0] × [-1, 1], the right one the same but with
    ``right_x2`` x². Returns the stripe boundaries' mean direction (degrees) just left
    and just right of the seam."""
    left = models.bezier_net_of(lambda X, Y: 0.5 * X**2 + 0.4 * X * Y + 0.3 * Y**2,
                                (-1.0, 0.0), (-1.0, 1.0))
    right = models.bezier_net_of(lambda X, Y: right_x2 * X**2 + 0.4 * X * Y + 0.3 * Y**2,
                                 (0.0, 1.0), (-1.0, 1.0))
    mvp = _view((0.0, 0.0, 7.0), (0.0, 0.0, 0.0), fov=24.0, up=(0, 1, 0))
    image = _draw(gl_ctx, surfaces, np.array([left, right]), None,
                  SurfaceStyle(shading="zebra", stripes=10.0), mvp, samples=4)
    bright = image.mean(axis=2) / 255.0
    gy, gx = np.gradient(bright)
    seam = SIZE[0] // 2
    rows = slice(SIZE[1] // 2 - 60, SIZE[1] // 2 + 60)
    result = []
    for columns in (slice(seam - 24, seam - 4), slice(seam + 4, seam + 24)):
        jx, jy = gx[rows, columns].ravel(), gy[rows, columns].ravel()
        # The structure tensor's main axis: the stripes' normal, doubled-angle mean.
        angle = 0.5 * np.degrees(np.arctan2(2 * (jx * jy).sum(), (jx**2 - jy**2).sum()))
        assert (np.hypot(jx, jy) > 0.1).sum() > 40, "no stripe boundaries measured"
        result.append(angle)
    return result


def test_zebra_kinks_at_a_g1_seam_and_not_at_g2(gl_ctx, surfaces):
    g2_left, g2_right = _stripe_orientations(gl_ctx, surfaces, 0.5)
    g1_left, g1_right = _stripe_orientations(gl_ctx, surfaces, 1.5)
    g2_kink = abs(g2_right - g2_left)
    g1_kink = abs(g1_right - g1_left)
    assert abs(g1_left - g2_left) < 1.0          # the same left patch, the same stripes
    assert g2_kink < 2.0, f"G2 seam: stripes turn {g2_kink:.1f} degrees"
    assert g1_kink > 6.0, f"G1 seam: stripes turn only {g1_kink:.1f} degrees"


def test_far_away_surface_draws_the_same_picture(gl_ctx, surfaces, shared_data):
    patches = models.read_bpt(shared_data / "teapot.bpt")
    eye, target = np.array([5.0, -6.5, 4.5]), np.array([0.0, 0.0, 1.5])
    offset = np.array([1e6, -1e6, 1e6])
    style = SurfaceStyle((0.6, 0.5, 0.3, 1.0), isocurves=(2, 2))
    near = _draw(gl_ctx, surfaces, patches, None, style, _view(eye, target), samples=4)
    far = _draw(gl_ctx, surfaces, patches + offset, None, style,
                _view(eye + offset, target + offset), samples=4)
    differ = (np.abs(near.astype(int) - far.astype(int)) > 3).any(axis=2)
    assert (near != 255).any(axis=2).mean() > 0.1
    assert differ.mean() < 0.002, f"{differ.mean():.4f} of the pixels differ"


def test_renderer_draws_surface_layers_depth_tested(gl_ctx, shared_data):
    """Through Renderer.draw_layers: the surface hides the part of a stroke behind it and
    the stroke in front of it stays on top."""
    patches = models.read_bpt(shared_data / "teapot.bpt")
    mvp = _view((0.0, -9.0, 1.5), (0.0, 0.0, 1.5), fov=35.0)
    renderer = Renderer(gl_ctx)
    behind = Polylines([np.array([[-4.0, 3.0, 1.5], [4.0, 3.0, 1.5]])], [False],
                       Style((0.0, 0.0, 0.0, 1.0), 5.0))
    front = Polylines([np.array([[-4.0, -3.0, 0.8], [4.0, -3.0, 0.8]])], [False],
                      Style((0.0, 0.0, 0.0, 1.0), 5.0))
    teapot = SurfacePrimitive(patches, None, SurfaceStyle((1.0, 0.2, 0.2, 1.0)))
    layers = [Layer("surfaces", [teapot], depth_test=True),
              Layer("lines", [behind, front], depth_test=True)]
    try:
        image = _picture(gl_ctx, lambda: renderer.draw_layers(layers, mvp, SIZE), samples=4)
    finally:
        renderer.release()

    def pixel(point):
        clip = mvp @ [*point, 1.0]
        return (int((1 - clip[1] / clip[3]) / 2 * SIZE[1]),
                int((clip[0] / clip[3] + 1) / 2 * SIZE[0]))

    red = (image[..., 0] > 150) & (image[..., 1] < 120)
    assert red[pixel((0.0, 3.0, 1.5))], "the surface hides the stroke behind it"
    assert (image[pixel((0.0, -3.0, 0.8))] < 60).all(), "the stroke in front stays on top"
    row = pixel((0.0, 3.0, 1.5))[0]
    assert (image[row] < 60).all(axis=1).sum() > 20, "the stroke shows beside the surface"


def test_isophotes_of_a_sphere_are_its_closed_form_circles(gl_ctx, surfaces):
    """Seen from far away, n · (to the eye) on a unit sphere is √(1 − ρ²) at the distance ρ
    from the disc's centre: isophote lines at n · l = k / stripes are the circles
    ρ = √(1 − (k / stripes)²)."""
    patches, weights = models.sphere(1.0)
    eye = np.array([40.0, -25.0, 30.0])
    fov = 2 * np.degrees(np.arcsin(1.25 / np.linalg.norm(eye)))
    stripes = 6.0
    style = SurfaceStyle((0.9, 0.9, 0.9, 1.0), shading="isophotes", stripes=stripes)
    image = _draw(gl_ctx, surfaces, patches, weights, style, _view(eye, (0, 0, 0), fov=fov))
    dark = image.max(axis=2) < 30   # the lines (0.05), darker than any lit shade (0.22)
    y, x = np.mgrid[:SIZE[1], :SIZE[0]] + 0.5
    d = np.linalg.norm(eye)
    px_per_unit = SIZE[1] / 2 / np.tan(np.radians(fov) / 2) / d
    rho = np.hypot(x - SIZE[0] / 2, y - SIZE[1] / 2) / px_per_unit
    circles = np.sqrt(1 - (np.arange(1, stripes + 1) / stripes) ** 2)   # k = stripes: the centre
    on_disc = rho < 0.97
    assert dark[on_disc].sum() > 200
    # Every dark pixel within 1.5 px of a circle, and every circle drawn.
    nearest = np.abs(rho[dark & on_disc][:, None] - circles[None, :]).min(axis=1)
    assert (nearest * px_per_unit < 1.5).all()
    for radius in circles[:-1]:
        assert (dark & (np.abs(rho - radius) * px_per_unit < 1.0)).sum() > 20, radius


def test_isocurves_in_u_and_v_colours(gl_ctx, surfaces):
    patch = models.paraboloid()
    mvp = _view((0.0, -0.3, 9.0), (0.0, 0.0, 0.0), fov=18.0, up=(0, 1, 0))
    style = SurfaceStyle((0.9, 0.9, 0.9, 1.0), isocurves=(4, 4),
                         iso_u_color=(1.0, 0.0, 0.0, 1.0), iso_v_color=(0.0, 0.0, 1.0, 1.0))
    image = _draw(gl_ctx, surfaces, patch, None, style, mvp)
    # u = 1/2 is x = 0 and v = 3/4 is y = 1/2 (x along u, y along v, over [-1, 1]); away
    # from the crossings. NB: a point's pixel centre may be half a pixel off the 1.5 px
    # line: at least half covered.
    along_u_line = np.c_[np.zeros(5), [-0.8, -0.65, -0.35, -0.15, 0.15]]
    along_v_line = np.c_[[-0.7, -0.62, -0.35, -0.3, -0.15], np.full(5, 0.5)]
    between = np.c_[[-0.35, -0.2, 0.2, 0.3, 0.35], np.full(5, 0.12)]
    for xy, channel in ((along_u_line, 0), (along_v_line, 2)):
        colors = _colors_at(image, np.c_[xy, (xy**2).sum(axis=1)], mvp)
        assert (colors[:, channel] - colors[:, 1] > 0.4).all(), colors
        assert (colors[:, 2 - channel] - colors[:, 1] < 0.05).all(), colors
    colors = _colors_at(image, np.c_[between, (between**2).sum(axis=1)], mvp)
    assert (np.abs(colors - colors[:, 1:2]) < 0.05).all(), "grey between the lines"
