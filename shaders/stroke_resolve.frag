#version 410 core
// stroke_resolve.frag — second pass of viewer/lines.py's StrokeCompositor.
//
// The first pass left each pixel's largest stroke coverage in the destination alpha
// (MAX blending), so overlapping capsules count once. With the blend function
// (DST_ALPHA, ONE_MINUS_DST_ALPHA) for colour and (ZERO, ZERO) for alpha this writes
// colour = stroke_color * coverage + background * (1 - coverage) and resets alpha to 0,
// ready for the next stroke.
// Uniforms: stroke_color (vec3, linear 0..1 as stored)
// Output:   frag_color

uniform vec3 stroke_color;

out vec4 frag_color;

void main() {
    frag_color = vec4(stroke_color, 0.0);
}
