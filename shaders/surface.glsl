// surface.glsl: one bicubic Bezier patch, polynomial or rational, as the tensor product of
// the curve's formula: P(u, v) = (U · M_B) · G · (V · M_B)ᵀ, with M_B = BEZIER from
// basis.glsl (the one place the basis matrices live), in homogeneous form when weighted.
//
// Mirrors splines.Surface.to_bezier() / splines.bezier_patch_points: control point [i][j]
// has i along u and j along v; a patch's 16 points arrive as surface_point(i, j) =
// vec4(position relative to the surface's float64 origin, weight), 1 for polynomial.
// Expects: basis.glsl's defines (viewer/gl/defines.py); the including stage defines
// `vec4 surface_point(int i, int j)` before including this file's users.
//
// NB: the shared edges of neighbouring patches must evaluate to bit-identical positions.
// Every position is computed "weights first": the Bernstein values come first, times the
// weights, divided by their sum once, and only then are the points summed in index order,
// so an edge evaluated from its own four points (edge_position) with the same float32
// inputs gives the same float32 result in either patch. The evaluation stage walks each
// edge in one canonical direction, so both patches also see the same parameter.

#ifndef SPLINEVIEW_SURFACE_GLSL
#define SPLINEVIEW_SURFACE_GLSL

#include "basis.glsl"

// The four Bernstein values at t, or their derivative of order nu: the columns of U · M_B.
vec4 bernstein(float t, int nu)
{
    return monomial(t, nu) * BEZIER;
}

// The point of a rational (or, weights 1, polynomial) cubic Bezier curve at t, weights
// first. q[k] = (point, weight), k in the curve's own order.
vec3 edge_position(vec4 q[4], float t)
{
    precise vec4 c = bernstein(t, 0) * vec4(q[0].w, q[1].w, q[2].w, q[3].w);
    precise float total = c.x + c.y + c.z + c.w;
    precise vec4 weight = c / total;
    precise vec3 p = weight.x * q[0].xyz;
    p += weight.y * q[1].xyz;
    p += weight.z * q[2].xyz;
    p += weight.w * q[3].xyz;
    return p;
}

// The patch's partial derivatives at (u, v): S and its first and second partials, by the
// quotient rule on the homogeneous tensor product A / w.
struct PatchJet {
    vec3 s, su, sv, suu, suv, svv;
};

PatchJet patch_jet(float u, float v)
{
    vec4 bu[3], bv[3];
    for (int nu = 0; nu < 3; ++nu) {
        bu[nu] = bernstein(u, nu);
        bv[nu] = bernstein(v, nu);
    }
    // a[du][dv]: the homogeneous point's partial d^du/du d^dv/dv.
    vec4 a00 = vec4(0.0), a10 = vec4(0.0), a01 = vec4(0.0);
    vec4 a20 = vec4(0.0), a11 = vec4(0.0), a02 = vec4(0.0);
    for (int i = 0; i < 4; ++i) {
        for (int j = 0; j < 4; ++j) {
            vec4 q = surface_point(i, j);
            vec4 h = vec4(q.xyz * q.w, q.w);
            a00 += bu[0][i] * bv[0][j] * h;
            a10 += bu[1][i] * bv[0][j] * h;
            a01 += bu[0][i] * bv[1][j] * h;
            a20 += bu[2][i] * bv[0][j] * h;
            a11 += bu[1][i] * bv[1][j] * h;
            a02 += bu[0][i] * bv[2][j] * h;
        }
    }
    PatchJet jet;
    float w = a00.w;
    jet.s = a00.xyz / w;
    jet.su = (a10.xyz - a10.w * jet.s) / w;
    jet.sv = (a01.xyz - a01.w * jet.s) / w;
    jet.suu = (a20.xyz - 2.0 * a10.w * jet.su - a20.w * jet.s) / w;
    jet.svv = (a02.xyz - 2.0 * a01.w * jet.sv - a02.w * jet.s) / w;
    jet.suv = (a11.xyz - a10.w * jet.sv - a01.w * jet.su - a11.w * jet.s) / w;
    return jet;
}

// The patch's position at (u, v), weights first (see the note at the top).
vec3 patch_position(float u, float v)
{
    precise vec4 bu = bernstein(u, 0);
    precise vec4 bv = bernstein(v, 0);
    precise float c[16];
    precise float total = 0.0;
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) {
            c[i * 4 + j] = bu[i] * bv[j] * surface_point(i, j).w;
            total += c[i * 4 + j];
        }
    precise vec3 p = vec3(0.0);
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j)
            p += (c[i * 4 + j] / total) * surface_point(i, j).xyz;
    return p;
}

bool degenerate_normal(vec3 su, vec3 sv)
{
    vec3 n = cross(su, sv);
    float scale = length(su) * length(sv);
    return !(length(n) > 1e-6 * scale) || !(scale > 0.0);
}

// Unit normal Su × Sv and the Gaussian and mean curvature (K, H) at (u, v). Where Su × Sv
// vanishes (an edge collapsed to a point, as at the teapot's lid and bottom) the same is
// computed a little way into the patch (the limit the neighbouring samples approach);
// where that vanishes too, the normal is the bilinear hull's: the cross product of its
// diagonals, and the curvature 0.
void patch_normal_curvature(float u, float v, out vec3 normal, out vec2 curvature)
{
    PatchJet jet = patch_jet(u, v);
    if (degenerate_normal(jet.su, jet.sv)) {
        vec2 nudged = mix(vec2(u, v), vec2(0.5), 1e-3);
        jet = patch_jet(nudged.x, nudged.y);
    }
    if (degenerate_normal(jet.su, jet.sv)) {
        vec3 d0 = surface_point(3, 3).xyz - surface_point(0, 0).xyz;
        vec3 d1 = surface_point(0, 3).xyz - surface_point(3, 0).xyz;
        vec3 n = cross(d0, d1);
        normal = length(n) > 0.0 ? normalize(n) : vec3(0.0, 0.0, 1.0);
        curvature = vec2(0.0);
        return;
    }
    normal = normalize(cross(jet.su, jet.sv));
    float E = dot(jet.su, jet.su), F = dot(jet.su, jet.sv), G = dot(jet.sv, jet.sv);
    float L = dot(jet.suu, normal), M = dot(jet.suv, normal), N = dot(jet.svv, normal);
    float det = E * G - F * F;
    curvature = vec2((L * N - M * M) / det, (E * N - 2.0 * F * M + G * L) / (2.0 * det));
}

#endif  // SPLINEVIEW_SURFACE_GLSL
