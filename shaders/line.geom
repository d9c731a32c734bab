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

in float v_along[];

uniform vec2 viewport_size;
uniform vec2 depth_offset;
uniform vec2 halo;
uniform float aa_margin_px;

#ifdef STYLE_FROM_RECORDS
// Batched curves: each line piece's style comes from its curve's record, read by
// curve.tesc once per patch and handed down.
flat in vec4 te_color[];
flat in vec3 te_style[];
flat out vec4 g_color;
flat out float g_width;
flat out vec2 g_dash;
#else
uniform float line_width;
#endif

flat out vec2 g_start;            // segment start, window px
flat out vec2 g_end;              // segment end, window px
flat out float g_along;           // distance along the polyline at g_start, px

vec2 to_window(vec4 clip) {
    return (clip.xy / clip.w * 0.5 + 0.5) * viewport_size;
}

void emit(vec2 pixel, float depth_ndc) {
    gl_Position = vec4(pixel / viewport_size * 2.0 - 1.0, depth_ndc, 1.0);
    EmitVertex();
}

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
#endif
    vec4 p0 = gl_in[0].gl_Position;
    vec4 p1 = gl_in[1].gl_Position;
    float along0 = v_along[0];
    // Near-plane clip (z >= -w): keeps perspective segments behind the eye from flipping.
    float d0 = p0.z + p0.w;
    float d1 = p1.z + p1.w;
    if (d0 < 0.0 && d1 < 0.0) return;
    if (d0 < 0.0) {
        float t = d0 / (d0 - d1);
        p0 = mix(p0, p1, t);
        along0 = mix(v_along[0], v_along[1], t);
    } else if (d1 < 0.0) {
        p1 = mix(p0, p1, d0 / (d0 - d1));
    }

    vec2 s = to_window(p0);
    vec2 e = to_window(p1);
    vec2 seg = e - s;
    float len = length(seg);
    // NB: a zero-length segment is a disc; control points are drawn that way.
    vec2 dir = len > 1e-6 ? seg / len : vec2(1.0, 0.0);
    vec2 normal = vec2(-dir.y, dir.x);
    // Half the width + the 0.5 px ramp: line.frag's coverage is 0 beyond that. NB: without
    // multisampling a fragment is shaded only where its centre lies in the quad, so that
    // reach is exact and the margin only absorbs the rasterizer's 1/256 px snapping; with
    // it, a pixel whose centre is outside but some samples inside still takes the
    // centre's coverage, so the quad keeps 0.5 px more (viewer.gl.lines.aa_margin_px).
    float reach = 0.5 * line_width + 0.5 + aa_margin_px;
    float z0 = p0.z / p0.w;
    float z1 = p1.z / p1.w;
    if (depth_offset.x > 0.0 || depth_offset.y > 0.0) {
        float push = depth_offset.y + depth_offset.x * abs(z1 - z0) / max(len, 0.25);
        z0 += push;
        z1 += push;
    }

    g_start = s;
    g_end = e;
    g_along = along0;
    emit(s - reach * dir + reach * normal, z0);
    emit(s - reach * dir - reach * normal, z0);
    emit(e + reach * dir + reach * normal, z1);
    emit(e + reach * dir - reach * normal, z1);
    EndPrimitive();
}
