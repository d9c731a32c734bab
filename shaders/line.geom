#version 410 core
// line.geom — each line segment becomes a screen-space capsule of `line_width` pixels.
//
// Shared by two programs: curve.vert -> curve.tesc -> curve.tese -> line.geom -> line.frag
// (GPU-tessellated curves, viewer/gpu.py) and line.vert -> line.geom -> line.frag (CPU
// polylines, viewer/lines.py). A capsule per segment gives round joins and round caps for
// free; where capsules overlap, viewer/lines.py (StrokeCompositor) keeps translucent
// strokes from being blended twice.
//
// Inputs:   layout(lines); gl_Position in CLIP space; v_along[] (distance along the
//           polyline at each end, window pixels; 0 where dashes are not used)
// Uniforms: viewport_size (vec2, px), line_width (float, px); with STYLE_FROM_RECORDS
//           (batched curves) the width, colour and dashes come from the curve's record
//           instead (curve.tese's te_color, te_style) and go on to line.frag as g_*
// Outputs:  one quad (4-vertex triangle strip) covering the capsule and its 0.5 px
//           anti-aliasing ramp, plus aa_margin_px (uniform: 0.5 for multisampled targets,
//           1/32 otherwise); to line.frag the segment's end points in window
//           pixels and v_along at the segment start.
// Segments crossing the near plane are clipped to it in clip space before the divide.
// Halos (viewer.layers.halo_layer), off unless set: depth_offset = (slope px, constant
// NDC) moves the quad's depth back by the segment's depth slope per pixel times `slope`
// plus `constant`, never a pixel sideways, so that a halo stays behind its own stroke's
// neighbouring pieces however steeply it recedes; with STYLE_FROM_RECORDS, halo =
// (min gap px, gap fraction), x > 0, draws each record's stroke as its halo: widened by
// 2 max(min gap, fraction * width) (viewer.layers.halo_width), opaque and undashed.

layout(lines) in;
layout(triangle_strip, max_vertices = 4) out;

#include "stroke_quad.glsl"

in float v_along[];

uniform vec2 halo;

#ifdef STYLE_FROM_RECORDS
// Batched curves: each line piece's style comes from its curve's record, read by
// curve.tesc once per patch and handed down.
flat in vec4 te_color[];
flat in vec3 te_style[];
flat in int te_curve[];
flat out vec4 g_color;
flat out float g_width;
flat out vec2 g_dash;
flat out float g_curve;           // the piece's curve in the batch (its record)
#else
uniform float line_width;
#endif

flat out vec2 g_start;            // segment start, window px
flat out vec2 g_end;              // segment end, window px
flat out float g_along;           // distance along the polyline at g_start, px

void main() {
#ifdef STYLE_FROM_RECORDS
    float line_width = te_style[0].x;
    g_color = te_color[0];
    g_dash = te_style[0].yz;
    if (halo.x > 0.0) {
        line_width += 2.0 * max(halo.x, halo.y * line_width);
        g_color.a = 1.0;
        g_dash = vec2(0.0);
    }
    g_width = line_width;
    g_curve = float(te_curve[0]);
#endif
    StrokeQuad q;
    if (!stroke_quad(gl_in[0].gl_Position, gl_in[1].gl_Position, v_along[0], v_along[1],
                     line_width, q))
        return;
    g_start = q.start;
    g_end = q.end;
    g_along = q.along;
    for (int i = 0; i < 4; ++i) {
        gl_Position = stroke_quad_corner(q, i);
        EmitVertex();
    }
    EndPrimitive();
}
