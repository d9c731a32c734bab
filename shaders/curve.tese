#version 410 core
// curve.tese: evaluates P(u) = U · M · G at the tessellated parameters of one segment.
//
// Mirrors splines.Curve.evaluate on segment k = the patch's segment, u in [0, 1].
// Inputs: tc_geometry[4] (rows of G from curve.tesc); gl_TessLevelOuter[0] isolines,
// each a sub-range [j, j + 1] / lines of u, gl_TessLevelOuter[1] pieces per isoline.
// Uniforms: int kind_id, float cardinal_s (select M, as in curve.tesc), mat4 mvp,
//   int patch_base (index of the draw's first patch, for batched draws).
// Outputs: gl_Position (clip space) and v_along = 0 for line.geom; for read-back
//   (readback.geom) te_world (world position), te_sample (sample index along the segment,
//   0 .. total pieces), te_patch (segment index), te_pieces (total pieces of the segment).

#include "basis.glsl"

layout(isolines, equal_spacing) in;

patch in vec3 tc_geometry[4];

uniform int kind_id;
uniform float cardinal_s;
uniform mat4 mvp;
uniform int patch_base;

out float v_along;
out vec3 te_world;
out float te_sample;
flat out int te_patch;
flat out float te_pieces;

void main()
{
    float lines = gl_TessLevelOuter[0];
    float per_line = gl_TessLevelOuter[1];
    // NB: Mesa's tessellator places vertices in 16-bit fixed point, so gl_TessCoord is
    // i / n only to about 1.5e-5 unless n is a power of two. The levels are integers
    // (equal_spacing), so recover the sample index and compute u from it exactly.
    float line_index = floor(gl_TessCoord.y * lines + 0.5);
    float sample_index = line_index * per_line + floor(gl_TessCoord.x * per_line + 0.5);
    float u = sample_index / (lines * per_line);

    mat3x4 G = transpose(mat4x3(tc_geometry[0], tc_geometry[1], tc_geometry[2], tc_geometry[3]));
    mat4 M = basis(kind_id, cardinal_s);
    vec3 P = monomial(u) * M * G;

    te_world = P;
    te_sample = sample_index;
    te_patch = patch_base + gl_PrimitiveID;
    te_pieces = lines * per_line;
    v_along = 0.0;
    gl_Position = mvp * vec4(P, 1.0);
}
