// stroke_quad.glsl: the screen-space quad that covers one line piece's capsule, for
// line.geom (both its programs: CPU polylines, and GPU curves, whose quads
// viewer/gl/pieces.py captures and quad.vert redraws). Its rules in one place: the CPU's
// scissor boxes (viewer/gl/renderer.py, _pixel_bounds) assume the reach given here.
//
// Inputs:   the piece's ends in CLIP space, the distance along the polyline at each end
//           (px; 0 where dashes are not used), the line width (px)
// Uniforms: viewport_size (vec2, px); depth_offset (vec2: slope px, constant NDC; halos
//           only, else 0); aa_margin_px (float: the quad's margin beyond the stroke's
//           half width and 0.5 px ramp, viewer.gl.lines.aa_margin_px)
// Output:   a StrokeQuad: the ends in window px (clipped to the near plane), the along
//           value at the start, the quad's axes and reach, and the two ends' depths;
//           stroke_quad_corner() gives its corners in NDC, in triangle-strip order.

#ifndef SPLINEVIEW_STROKE_QUAD_GLSL
#define SPLINEVIEW_STROKE_QUAD_GLSL

uniform vec2 viewport_size;
uniform vec2 depth_offset;
uniform float aa_margin_px;

struct StrokeQuad {
    vec2 start;      // window px
    vec2 end;
    float along;     // distance along the polyline at `start`, px
    vec2 dir;        // unit axis start -> end ((1, 0) for a zero-length piece: a disc)
    vec2 normal;
    float reach;     // half extent of the quad across (and beyond each end), px
    float z0;        // NDC depth at start and end
    float z1;
};

vec2 to_window(vec4 clip)
{
    return (clip.xy / clip.w * 0.5 + 0.5) * viewport_size;
}

// False when the piece lies wholly behind the near plane: nothing to draw.
bool stroke_quad(vec4 p0, vec4 p1, float along0, float along1, float line_width,
                 out StrokeQuad q)
{
    // Near-plane clip (z >= -w): keeps perspective segments behind the eye from flipping.
    float d0 = p0.z + p0.w;
    float d1 = p1.z + p1.w;
    if (d0 < 0.0 && d1 < 0.0) return false;
    float along = along0;
    if (d0 < 0.0) {
        float t = d0 / (d0 - d1);
        p0 = mix(p0, p1, t);
        along = mix(along0, along1, t);
    } else if (d1 < 0.0) {
        p1 = mix(p0, p1, d0 / (d0 - d1));
    }

    vec2 s = to_window(p0);
    vec2 e = to_window(p1);
    vec2 seg = e - s;
    float len = length(seg);
    // NB: a zero-length segment is a disc; control points are drawn that way.
    q.dir = len > 1e-6 ? seg / len : vec2(1.0, 0.0);
    q.normal = vec2(-q.dir.y, q.dir.x);
    // Half the width + the 0.5 px ramp: line.frag's coverage is 0 beyond that. NB: without
    // multisampling a fragment is shaded only where its centre lies in the quad, so that
    // reach is exact and the margin only absorbs the rasterizer's 1/256 px snapping; with
    // it, a pixel whose centre is outside but some samples inside still takes the
    // centre's coverage, so the quad keeps 0.5 px more (viewer.gl.lines.aa_margin_px).
    q.reach = 0.5 * line_width + 0.5 + aa_margin_px;
    q.z0 = p0.z / p0.w;
    q.z1 = p1.z / p1.w;
    if (depth_offset.x > 0.0 || depth_offset.y > 0.0) {
        float push = depth_offset.y + depth_offset.x * abs(q.z1 - q.z0) / max(len, 0.25);
        q.z0 += push;
        q.z1 += push;
    }
    q.start = s;
    q.end = e;
    q.along = along;
    return true;
}

// Corner i (0..3, triangle-strip order) of the quad: NDC position and depth.
vec4 stroke_quad_corner(StrokeQuad q, int i)
{
    vec2 pixel = i < 2 ? q.start - q.reach * q.dir : q.end + q.reach * q.dir;
    pixel += (i & 1) == 0 ? q.reach * q.normal : -(q.reach * q.normal);
    return vec4(pixel / viewport_size * 2.0 - 1.0, i < 2 ? q.z0 : q.z1, 1.0);
}

#endif  // SPLINEVIEW_STROKE_QUAD_GLSL
