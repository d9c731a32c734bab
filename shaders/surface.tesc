#version 410 core
// surface.tesc: the tessellation levels of one bicubic Bezier patch, and whether to draw it.
//
// Mirrors nothing in splines/ (levels are the GPU's business); the rules are DESIGN.md's
// "GPU notes": each outer level comes from that edge's own four control points only,
// walked in the edge's canonical direction (lower net index first), so the two patches
// that share an edge compute the same level from the same float32 inputs in the same
// order; Wang's bound at tolerance_px on the points projected to pixels; levels clamped
// to [1, gl_MaxTessGenLevel]; culling is a decision of its own (whole patches, never a
// lowered level).
// Inputs: vs_point[16], vs_index[16] from surface.vert.
// Uniforms:
//   mat4  mvp            the surface's frame (relative to its origin) -> clip
//   vec2  viewport_size  pixels
//   float tolerance_px   allowed distance of the triangles from the surface, in pixels
//   int   fixed_level    > 0: every level exactly this (read-back), no culling
//   int   cull           1: patches whose control points all lie outside one clip plane
//                        are dropped (the patch lies in their hull)
// Outputs: tc_point[16] (the control points, as patch outputs: one invocation per patch,
//   not 16, costs llvmpipe a third of the tessellation's time), tc_reversed (per edge 0..3: 1 where the
//   canonical direction runs against the patch's parameter), the levels. Edges:
//   0: u = 0 (along v), 1: v = 0 (along u), 2: u = 1, 3: v = 1 (GLSL's quad order).

layout(vertices = 1) out;

in vec4 vs_point[];
flat in int vs_index[];

uniform mat4 mvp;
uniform vec2 viewport_size;
uniform float tolerance_px;
uniform int fixed_level;
uniform int cull;

patch out vec4 tc_point[16];
patch out vec4 tc_reversed;

float max_level;

// The net index (i * 4 + j) of point k along edge e, in the patch's own direction.
int edge_point(int e, int k)
{
    if (e == 0) return k;
    if (e == 1) return 4 * k;
    if (e == 2) return 12 + k;
    return 4 * k + 3;
}

bool edge_reversed(int e)
{
    int first = vs_index[edge_point(e, 0)], last = vs_index[edge_point(e, 3)];
    if (first != last) return first > last;
    return vs_index[edge_point(e, 1)] > vs_index[edge_point(e, 2)];
}

// Pieces for the cubic through q[0..3] (in this order) to stay within tolerance_px of its
// chords on screen: Wang's formula on the projected points. NB: under perspective, and
// for rational curves, the projected curve is not the cubic of its projected points;
// more pieces by the square roots of the clip-w ratio and of the weight ratio keep it
// close (the curves' rule, curve.tesc). A point at or behind the eye: the most pieces.
float curve_level(vec4 q[4])
{
    vec2 px[4];
    float w_min = 1e38, w_max = 0.0, weight_min = 1e38, weight_max = 0.0;
    for (int k = 0; k < 4; ++k) {
        vec4 clip = mvp * vec4(q[k].xyz, 1.0);
        if (clip.w <= 1e-6 * abs(clip.z) || clip.w <= 0.0)
            return max_level;
        px[k] = (clip.xy / clip.w * 0.5 + 0.5) * viewport_size;
        w_min = min(w_min, clip.w);
        w_max = max(w_max, clip.w);
        weight_min = min(weight_min, q[k].w);
        weight_max = max(weight_max, q[k].w);
    }
    float d = max(length(px[0] - 2.0 * px[1] + px[2]), length(px[1] - 2.0 * px[2] + px[3]));
    float pieces = ceil(sqrt(0.75 * d / tolerance_px * (w_max / w_min)
                             * (weight_max / weight_min)));
    // NB: a flat edge gives 0 and a non-finite projection NaN; both mean one piece.
    return pieces >= 1.0 ? min(pieces, max_level) : 1.0;
}

float edge_level(int e)
{
    bool reversed = edge_reversed(e);
    vec4 q[4];
    for (int k = 0; k < 4; ++k)
        q[k] = vs_point[edge_point(e, reversed ? 3 - k : k)];
    return curve_level(q);
}

// The most pieces any row (along u, j fixed) or column (along v, i fixed) needs.
float rows_level(bool along_u)
{
    float level = 1.0;
    for (int a = 0; a < 4; ++a) {
        vec4 q[4];
        for (int k = 0; k < 4; ++k)
            q[k] = vs_point[along_u ? 4 * k + a : 4 * a + k];
        level = max(level, curve_level(q));
    }
    return level;
}

bool off_screen()
{
    bvec3 all_above = bvec3(true), all_below = bvec3(true);
    for (int k = 0; k < 16; ++k) {
        // The homogeneous point (w P, w): the patch lies in the hull of these.
        vec4 clip = mvp * vec4(vs_point[k].xyz, 1.0) * vs_point[k].w;
        all_above = bvec3(all_above.x && clip.x > clip.w, all_above.y && clip.y > clip.w,
                          all_above.z && clip.z > clip.w);
        all_below = bvec3(all_below.x && clip.x < -clip.w, all_below.y && clip.y < -clip.w,
                          all_below.z && clip.z < -clip.w);
    }
    return any(all_above) || any(all_below);
}

void main()
{
    for (int k = 0; k < 16; ++k)
        tc_point[k] = vs_point[k];
    max_level = float(gl_MaxTessGenLevel);
    tc_reversed = vec4(edge_reversed(0), edge_reversed(1), edge_reversed(2), edge_reversed(3));
    float outer[4];
    float inner_u, inner_v;
    if (fixed_level > 0) {
        float level = clamp(float(fixed_level), 1.0, max_level);
        outer = float[4](level, level, level, level);
        inner_u = inner_v = level;
    } else {
        for (int e = 0; e < 4; ++e)
            outer[e] = edge_level(e);
        // NB: an inner level of 1 beside an outer one above 1 is rounded up by the
        // tessellator; at least 2 keeps the interior grid the one surface.tese recovers.
        inner_u = max(2.0, max(rows_level(true), max(outer[1], outer[3])));
        inner_v = max(2.0, max(rows_level(false), max(outer[0], outer[2])));
    }
    bool culled = fixed_level <= 0 && cull != 0 && off_screen();
    for (int e = 0; e < 4; ++e)
        gl_TessLevelOuter[e] = culled ? 0.0 : outer[e];
    gl_TessLevelInner[0] = min(inner_u, max_level);
    gl_TessLevelInner[1] = min(inner_v, max_level);
}
