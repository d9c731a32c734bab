#version 410 core
// disc.frag — coverage of an anti-aliased disc drawn as a point sprite.
//
// The same linear ramp as line.frag (alpha = clamp(d/2 + 0.5 - r, 0, 1) for a disc of
// diameter d at distance r px from its centre), so a disc here equals line.frag's
// zero-length capsule.
// Inputs:   gl_PointCoord (0..1 across the sprite of disc_diameter + 2 px)
// Uniforms: disc_diameter (px), line_color (RGBA, straight alpha), min_coverage
// Output:   frag_color = (line_color.rgb, line_color.a * coverage), as line.frag

uniform float disc_diameter;
uniform vec4 line_color;
uniform float min_coverage;

out vec4 frag_color;

void main() {
    float radius_px = length(gl_PointCoord - vec2(0.5)) * (disc_diameter + 2.0);
    float coverage = clamp(0.5 * disc_diameter + 0.5 - radius_px, 0.0, 1.0);
    if (coverage <= min_coverage) discard;
    frag_color = vec4(line_color.rgb, line_color.a * coverage);
}
