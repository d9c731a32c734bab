#version 410 core
// disc.frag — coverage of an anti-aliased disc drawn as a point sprite, optionally with a
// filled centre of another colour (control points: a dark rim around a light fill).
//
// The same linear ramp as line.frag (alpha = clamp(d/2 + 0.5 - r, 0, 1) for a disc of
// diameter d at distance r px from its centre), so a one-colour disc here equals
// line.frag's zero-length capsule; the fill blends into the rim by its own ramp.
// Inputs:   gl_PointCoord (0..1 across the sprite of disc_diameter + 2 px)
// Uniforms: disc_diameter (px), line_color (RGBA, straight alpha), min_coverage,
//           fill_diameter (px; 0 = one colour), fill_color (RGB), composite_over (as
//           line.frag's)
// Output:   frag_color = (mix(line_color.rgb, fill_color, fill coverage),
//                         line_color.a * coverage), as line.frag

uniform float disc_diameter;
uniform vec4 line_color;
uniform float min_coverage;
// (r, g, b, 1): paint over that colour in one pass (StrokeCompositor's direct strokes).
uniform vec4 composite_over;
uniform float fill_diameter;
uniform vec3 fill_color;

out vec4 frag_color;

void main() {
    float radius_px = length(gl_PointCoord - vec2(0.5)) * (disc_diameter + 2.0);
    float coverage = clamp(0.5 * disc_diameter + 0.5 - radius_px, 0.0, 1.0);
    if (coverage <= min_coverage) discard;
    float fill = fill_diameter > 0.0 ? clamp(0.5 * fill_diameter + 0.5 - radius_px, 0.0, 1.0) : 0.0;
    frag_color = vec4(mix(line_color.rgb, fill_color, fill), line_color.a * coverage);
    if (composite_over.a > 0.0)   // as line.frag (one-colour discs only)
        frag_color = vec4(mix(composite_over.rgb, frag_color.rgb, frag_color.a), 0.0);
}
