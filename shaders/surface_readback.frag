#version 410 core
// surface_readback.frag: stores what surface_readback.geom computed, unchanged, in three
// float32 targets: (position, K), (normal, H), (u, v, 1, 1).

flat in vec4 rb_position;
flat in vec4 rb_normal;
flat in vec4 rb_uv;

layout(location = 0) out vec4 out_position;
layout(location = 1) out vec4 out_normal;
layout(location = 2) out vec4 out_uv;

void main()
{
    out_position = rb_position;
    out_normal = rb_normal;
    out_uv = rb_uv;
}
