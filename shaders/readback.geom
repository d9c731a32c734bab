#version 410 core
// readback.geom: writes each tessellated vertex as one point into a float32 target, so the
// test can read back exactly what curve.tese computed (moderngl's transform() refuses
// PATCHES). Used by viewer/gpu.py CurvePipeline.read_back only.
//
// Inputs: lines from curve.tese with te_world, te_sample, te_patch, te_pieces.
// Uniforms: int samples_per_patch (row stride of the linear layout), ivec2 target_size.
// Output: a point at texel (index % width, index / width), index = patch * stride + sample,
//   carrying rb_value = (world position, total pieces of the segment).
// NB: the patch index comes from the evaluation stage's gl_PrimitiveID; here
// gl_PrimitiveIDIn would count tessellated lines, not patches.

layout(lines) in;
layout(points, max_vertices = 2) out;

in vec3 te_world[];
in float te_sample[];
flat in int te_patch[];
flat in float te_pieces[];

uniform int samples_per_patch;
uniform ivec2 target_size;

flat out vec4 rb_value;

void main()
{
    for (int i = 0; i < 2; ++i) {
        int index = te_patch[i] * samples_per_patch + int(round(te_sample[i]));
        ivec2 texel = ivec2(index % target_size.x, index / target_size.x);
        gl_Position = vec4((vec2(texel) + 0.5) / vec2(target_size) * 2.0 - 1.0, 0.0, 1.0);
        rb_value = vec4(te_world[i], te_pieces[i]);
        EmitVertex();
        EndPrimitive();
    }
}
