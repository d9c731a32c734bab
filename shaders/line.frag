#version 410 core
#ifdef STROKE_LAYERS
#extension GL_ARB_shader_image_load_store : require
#endif
// line.frag — coverage of one capsule (or of the dashes inside it), anti-aliased.
//
// Coverage is the linear ramp alpha = clamp(w/2 + 0.5 - d, 0, 1) of the distance d (px)
// from the fragment centre to the inked part of the segment's axis; across a straight
// stroke it integrates to exactly the requested width w (DESIGN.md, GPU notes). Dashes are
// intervals of the axis, measured in pixels along the whole polyline from g_along, so the
// pattern runs on across joins; each dash gets round caps, like SVG's round line caps.
//
// Inputs:   from line.geom: g_start, g_end (window px), g_along (px); the fragment's
//           window position is gl_FragCoord.xy
// Uniforms: line_width (px), line_color (RGBA, straight alpha),
//           dash_length, dash_gap (px; dash_length = 0 draws a solid line) — or, with
//           STYLE_FROM_RECORDS, the same from line.geom's g_color, g_width, g_dash;
//           min_coverage (fragments with no more coverage are discarded; 0 by default,
//           0.5 for the depth pass of 3D strokes so their faint fringe hides nothing);
//           depth_fade = (strength, depth_near, depth_far): with strength > 0 (3D strokes,
//           viewer.layers' Layer.depth_fade) the opacity is multiplied by
//           1 - strength * clamp((depth - depth_near) / (depth_far - depth_near), 0, 1),
//           depth = gl_FragCoord.z (viewer.layers.depth_fade_factor); (0, 0, 0), the
//           default of a uniform never set, changes nothing
// Output:   frag_color = (line_color.rgb, line_color.a * coverage): blend with
//           (SRC_ALPHA, ONE_MINUS_SRC_ALPHA), or through viewer/lines.py's StrokeCompositor;
//           with composite_over = (rgb, 1) (uniform, else zeros), the stroke's colour over
//           that rgb, mix(rgb, line_color.rgb, line_color.a * coverage), and alpha 0, for
//           MIN or MAX blending (viewer.gl.lines.direct_blend_equation).
// With STROKE_LAYERS = K (batched curves only, viewer/gl/stroke_layers.py): no colour out;
//           the fragment's key (stroke index + 1) << 8 | round(255 alpha), its stroke from
//           g_curve through `stroke_of_curve`, goes into the pixel's top-K list of keys in
//           the r32ui layers of `stroke_layers` (largest first: the stroke drawn last on
//           top; a stroke's larger coverage replaces its smaller one), resolved later by
//           stroke_layers_resolve.frag; the depth written is 0 (the pixel holds strokes).

flat in vec2 g_start;
flat in vec2 g_end;
flat in float g_along;

uniform float min_coverage;
// (r, g, b, 1): paint over that colour in one pass (StrokeCompositor's direct strokes).
uniform vec4 composite_over;
uniform vec3 depth_fade;
#ifdef STYLE_FROM_RECORDS
flat in vec4 g_color;
flat in float g_width;
flat in vec2 g_dash;
#define line_color g_color
#define line_width g_width
#define dash_length g_dash.x
#define dash_gap g_dash.y
#else
uniform float line_width;
uniform vec4 line_color;
uniform float dash_length;
uniform float dash_gap;
#endif

#ifdef STROKE_LAYERS
flat in float g_curve;
// Per curve of the batch, its stroke's index (float, exact below 2^24), row-major.
uniform sampler2D stroke_of_curve;
layout(r32ui) uniform uimage2DArray stroke_layers;

// Insert `key` into the pixel's list, kept in descending order across the layers: each
// layer keeps the larger of what it held and what arrives, the smaller moves on down
// (atomically, so fragments of one pixel may race). A stroke's second key stops where it
// meets its first: the larger coverage stays. What falls off the last layer is lost.
void insert_stroke_key(uint key)
{
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    for (int k = 0; k < STROKE_LAYERS; ++k) {
        uint held = imageAtomicMax(stroke_layers, ivec3(pixel, k), key);
        if (held == 0u || (held >> 8) == (key >> 8)) return;
        key = min(held, key);
    }
}
#endif

out vec4 frag_color;

void main() {
    vec2 seg = g_end - g_start;
    float len = length(seg);
    vec2 dir = len > 1e-6 ? seg / len : vec2(1.0, 0.0);
    // NB: the fragment's own window position, not an interpolated varying: where the quad
    // is clipped at the viewport edge, llvmpipe interpolated one off by up to 3 px (found
    // by tests/gpu/test_properties_degenerate.py), thinning the stroke.
    vec2 rel = gl_FragCoord.xy - g_start;
    float a = dot(rel, dir);                       // position along the axis, px
    float across = abs(dir.x * rel.y - dir.y * rel.x);

    // Distance along the axis from `a` to the nearest inked interval.
    float along_distance;
    if (dash_length > 0.0) {
        float period = dash_length + max(dash_gap, 0.0);
        float k = floor((g_along + clamp(a, 0.0, len)) / period);
        along_distance = 1e30;
        // The dash nearest to the clamped position is one of three; clip each to [0, len].
        for (int i = -1; i <= 1; ++i) {
            float start = (k + float(i)) * period - g_along;
            float lo = max(start, 0.0);
            float hi = min(start + dash_length, len);
            if (lo <= hi) {
                along_distance = min(along_distance, max(max(lo - a, a - hi), 0.0));
            }
        }
    } else {
        along_distance = max(max(-a, a - len), 0.0);
    }

    float distance_px = length(vec2(across, along_distance));
    float coverage = clamp(0.5 * line_width + 0.5 - distance_px, 0.0, 1.0);
    if (coverage <= min_coverage) discard;
    if (depth_fade.x > 0.0) {
        float far = (gl_FragCoord.z - depth_fade.y) / (depth_fade.z - depth_fade.y);
        coverage *= 1.0 - depth_fade.x * clamp(far, 0.0, 1.0);
    }
    frag_color = vec4(line_color.rgb, line_color.a * coverage);
#ifdef STROKE_LAYERS
    uint alpha = uint(round(clamp(frag_color.a, 0.0, 1.0) * 255.0));
    if (alpha == 0u) discard;
    int curve = int(g_curve);
    int width = textureSize(stroke_of_curve, 0).x;
    uint stroke = uint(texelFetch(stroke_of_curve, ivec2(curve % width, curve / width), 0).r);
    insert_stroke_key(((stroke + 1u) << 8) | alpha);
    // Marks the pixel for the resolve, which runs only where the depth is below 1.
    gl_FragDepth = 0.0;
    return;
#endif
    if (composite_over.a > 0.0)
        frag_color = vec4(mix(composite_over.rgb, line_color.rgb, frag_color.a), 0.0);
}
