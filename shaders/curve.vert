#version 410 core
// curve.vert: passes one key of a curve through to the tessellation control stage.
//
// Inputs (one vertex per entry of splines.Curve.key_points, packed by viewer/gpu.py
// pack_keys): in_position (world, z = 0 for 2D curves), in_tangent_in / in_tangent_out
// (Curve.tangents_in / tangents_out, zero for kinds without them), in_params =
// (tension, bias, continuity, explicit) with explicit = 1 where the key's tangents must be
// taken from the buffer (Curve.explicit_tangents) instead of the kind's rule.
// Outputs: the same, as vs_* arrays for curve.tesc. No uniforms: positions stay in world
// space, because G is assembled and evaluated in world space (like splines/).

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_tangent_in;
layout(location = 2) in vec3 in_tangent_out;
layout(location = 3) in vec4 in_params;

out vec3 vs_position;
out vec3 vs_tangent_in;
out vec3 vs_tangent_out;
out vec4 vs_params;

void main()
{
    vs_position = in_position;
    vs_tangent_in = in_tangent_in;
    vs_tangent_out = in_tangent_out;
    vs_params = in_params;
}
