#version 410 core
// quad.vert — passes through the stroke quads line.geom made for GPU curves, captured with
// transform feedback (viewer/gl/pieces.py), so a frame whose curves, view and stroke
// settings are unchanged redraws them without the tessellation and geometry stages.
//
// Inputs (per vertex of the captured triangles, viewer.gl.pieces.CAPTURED): in_position
//   (NDC, w = 1), and line.geom's flat outputs for line.frag: in_start, in_end (window
//   px), in_along (px), in_color, in_width (px), in_dash (length, gap px), in_curve (the
//   piece's curve in the batch).
// Outputs: the same as line.geom's (STYLE_FROM_RECORDS) to line.frag.

layout(location = 0) in vec4 in_position;
layout(location = 1) in vec2 in_start;
layout(location = 2) in vec2 in_end;
layout(location = 3) in float in_along;
layout(location = 4) in vec4 in_color;
layout(location = 5) in float in_width;
layout(location = 6) in vec2 in_dash;
layout(location = 7) in float in_curve;

flat out vec2 g_start;
flat out vec2 g_end;
flat out float g_along;
flat out vec4 g_color;
flat out float g_width;
flat out vec2 g_dash;
flat out float g_curve;

void main()
{
    g_start = in_start;
    g_end = in_end;
    g_along = in_along;
    g_color = in_color;
    g_width = in_width;
    g_dash = in_dash;
    g_curve = in_curve;
    gl_Position = in_position;
}
