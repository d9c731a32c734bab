#version 410 core
// surface_readback.geom: writes each tessellated vertex of a surface as one point into
// float32 targets, so a test reads back exactly what surface.tese computed (moderngl's
// transform() refuses PATCHES). Used by viewer/gl/surfaces.py SurfaceRenderer.read_back.
//
// Inputs: triangles from surface.tese (built with SURFACE_READBACK): te_position,
//   te_normal, te_curvature, te_uv, te_patch, te_slot (index along each edge, -1 off it),
//   te_cell (the inner grid's (i, j), -1 on the edges).
// Uniforms: int slots_per_patch, int edge_slots (samples per edge: max level + 1),
//   ivec2 target_size.
// Output: points at texel patch * slots_per_patch + slot, where slot is e * edge_slots + k
//   for sample k of edge e, and 4 * edge_slots + j * edge_slots + i inside; a corner is
//   written once per edge it lies on. rb_position = (position, K), rb_normal =
//   (normal, H), rb_uv = (u, v, 1, 1).

layout(triangles) in;
layout(points, max_vertices = 9) out;

in vec3 te_position[];
in vec3 te_normal[];
in vec2 te_curvature[];
in vec2 te_uv[];
flat in int te_patch[];
in vec4 te_slot[];
in vec2 te_cell[];

uniform int slots_per_patch;
uniform int edge_slots;
uniform ivec2 target_size;

flat out vec4 rb_position;
flat out vec4 rb_normal;
flat out vec4 rb_uv;

void emit(int i, int slot)
{
    int index = te_patch[i] * slots_per_patch + slot;
    ivec2 texel = ivec2(index % target_size.x, index / target_size.x);
    gl_Position = vec4((vec2(texel) + 0.5) / vec2(target_size) * 2.0 - 1.0, 0.0, 1.0);
    rb_position = vec4(te_position[i], te_curvature[i].x);
    rb_normal = vec4(te_normal[i], te_curvature[i].y);
    rb_uv = vec4(te_uv[i], 1.0, 1.0);
    EmitVertex();
    EndPrimitive();
}

void main()
{
    for (int i = 0; i < 3; ++i) {
        if (te_cell[i].x >= 0.0) {
            emit(i, 4 * edge_slots + int(te_cell[i].y) * edge_slots + int(te_cell[i].x));
            continue;
        }
        for (int e = 0; e < 4; ++e)
            if (te_slot[i][e] >= 0.0)
                emit(i, e * edge_slots + int(te_slot[i][e]));
    }
}
