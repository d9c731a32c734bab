#version 410 core
// surface.tese: evaluates one bicubic Bezier patch at its tessellated (u, v): position,
// unit normal and the Gaussian and mean curvature.
//
// Mirrors splines.Surface.evaluate / normal / curvature on one Bezier patch (u, v in
// [0, 1]); the formulas are surface.glsl's.
// Inputs: tc_point[16] (patch inputs, [i * 4 + j]: (position relative to the origin, weight)),
//   tc_reversed (surface.tesc), the levels.
// Uniforms: mat4 mvp (the surface's frame -> clip), int patch_base (index of the draw's
//   first patch, for read-back).
// Outputs: gl_Position; te_position (the surface's frame), te_normal (unit, Su × Sv),
//   te_curvature = (K, H), te_uv (the patch's parameters); with
//   SURFACE_FRAGMENT_CURVATURE te_net (the control points); for read-back (with
//   SURFACE_READBACK) te_patch and te_slot, where the sample goes in the read-back
//   target: surface_readback.geom.
//
// NB: Mesa's tessellator places vertices in 16-bit fixed point, so gl_TessCoord is i / n
// only to about 1.5e-5; the levels are integers (equal_spacing), so the sample's integer
// index is recovered and the parameter computed from it exactly, as curve.tese does.
// A vertex on an edge is evaluated from that edge's four points alone, walked in the
// canonical direction: the neighbouring patch computes the same float32 numbers.

layout(quads, equal_spacing, ccw) in;

patch in vec4 tc_point[16];
patch in vec4 tc_reversed;

vec4 surface_point(int i, int j)
{
    return tc_point[i * 4 + j];
}

#include "surface.glsl"

uniform mat4 mvp;
uniform int patch_base;

precise out vec3 te_position;
out vec3 te_normal;
out vec2 te_curvature;
out vec2 te_uv;
#ifdef SURFACE_FRAGMENT_CURVATURE
// The patch's control points, for surface.frag's per-fragment curvature.
flat out vec4 te_net[16];
#endif
#ifdef SURFACE_READBACK
flat out int te_patch;
// Edges 0..3: the sample's index along the edge (its own direction), -1 off the edge.
out vec4 te_slot;
// Interior samples: the (i, j) of the inner grid; -1 on the edges.
out vec2 te_cell;
#endif

int edge_point(int e, int k)
{
    if (e == 0) return k;
    if (e == 1) return 4 * k;
    if (e == 2) return 12 + k;
    return 4 * k + 3;
}

void main()
{
    const float EDGE = 1.0 / 256.0;   // well inside the nearest interior sample, 1 / 64
    float x = gl_TessCoord.x, y = gl_TessCoord.y;
    bvec4 on_edge = bvec4(x < EDGE, y < EDGE, x > 1.0 - EDGE, y > 1.0 - EDGE);
    vec4 slot = vec4(-1.0);
    vec2 cell = vec2(-1.0);
    float u, v;
    precise vec3 position;
    if (any(on_edge)) {
        int e = on_edge.x ? 0 : on_edge.y ? 1 : on_edge.z ? 2 : 3;
        float n = gl_TessLevelOuter[e];
        float along = (e == 1 || e == 3) ? x : y;
        float k = floor(along * n + 0.5);
        bool reversed = tc_reversed[e] > 0.5;
        vec4 q[4];
        for (int c = 0; c < 4; ++c)
            q[c] = tc_point[edge_point(e, reversed ? 3 - c : c)];
        position = edge_position(q, (reversed ? n - k : k) / n);
        float t = k / n;
        u = e == 0 ? 0.0 : e == 2 ? 1.0 : t;
        v = e == 1 ? 0.0 : e == 3 ? 1.0 : t;
        // A corner lies on two edges: its index along each (0 or that edge's level).
        for (int f = 0; f < 4; ++f) {
            if (!on_edge[f]) continue;
            float m = gl_TessLevelOuter[f];
            slot[f] = floor(((f == 1 || f == 3) ? x : y) * m + 0.5);
        }
    } else {
        float nu = gl_TessLevelInner[0], nv = gl_TessLevelInner[1];
        cell = vec2(floor(x * nu + 0.5), floor(y * nv + 0.5));
        u = cell.x / nu;
        v = cell.y / nv;
        position = patch_position(u, v);
    }
    vec3 normal;
    vec2 curvature;
    patch_normal_curvature(u, v, normal, curvature);
    te_position = position;
    te_normal = normal;
    te_curvature = curvature;
    te_uv = vec2(u, v);
#ifdef SURFACE_FRAGMENT_CURVATURE
    for (int k = 0; k < 16; ++k)
        te_net[k] = tc_point[k];
#endif
#ifdef SURFACE_READBACK
    te_patch = patch_base + gl_PrimitiveID;
    te_slot = slot;
    te_cell = cell;
#endif
    gl_Position = mvp * vec4(position, 1.0);
}
