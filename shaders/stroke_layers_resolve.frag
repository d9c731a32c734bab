#version 410 core
#extension GL_ARB_shader_image_load_store : require
// stroke_layers_resolve.frag — the one resolve pass of viewer/gl/stroke_layers.py.
//
// Each pixel's layers of `stroke_layers` hold the keys line.frag (STROKE_LAYERS) left
// there, largest first: (stroke index + 1) << 8 | the stroke's largest alpha at the pixel
// (0..255), 0 where empty. Composited bottom (the stroke drawn first) to top, each
// stroke's colour from `stroke_colors` (texel = stroke index, row-major) over what is
// below, as StrokeCompositor's resolve passes would one stroke after another:
//   colour = c a + colour (1 - a),   cover = a + cover (1 - a)
// (summed front to back, the list's order, which is the same sum). The keys are read
// through `stroke_keys`, the same texture as a sampler (faster than image loads on
// llvmpipe), and cleared through the image.
// Output (colour, cover), premultiplied, for blending (ONE, ONE_MINUS_SRC_ALPHA) over the
// framebuffer (its alpha kept: ZERO, ONE); drawn at depth 1 with the test GREATER, it runs
// only where the strokes wrote depth 0 and puts the cleared depth back. Pixels no stroke
// touched are discarded (where the framebuffer has no depth buffer). Every layer read is
// set back to 0, ready for the next frame's strokes.
// Expects: STROKE_LAYERS defined (the number of layers).

// NB: the depth test runs first, so pixels no stroke reached (depth still 1, see line.frag)
// run nothing: most of a page.
layout(early_fragment_tests) in;

layout(r32ui) coherent uniform uimage2DArray stroke_layers;
uniform sampler2D stroke_colors;
uniform usampler2DArray stroke_keys;

out vec4 frag_color;

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    uint key = texelFetch(stroke_keys, ivec3(pixel, 0), 0).r;
    if (key == 0u) discard;
    int width = textureSize(stroke_colors, 0).x;
    // Front to back (the list's order), premultiplied: the same sum as bottom up.
    vec3 color = vec3(0.0);
    float cover = 0.0;
    uint above = 0u;
    for (int k = 0; k < STROKE_LAYERS && key != 0u; ) {
        imageStore(stroke_layers, ivec3(pixel, k), uvec4(0u));
        // NB: racing fragments can leave one stroke in two adjacent layers: the larger
        // (above) is its coverage.
        if ((key >> 8) != above) {
            int stroke = int(key >> 8) - 1;
            float a = float(key & 255u) / 255.0;
            vec3 c = texelFetch(stroke_colors, ivec2(stroke % width, stroke / width), 0).rgb;
            color += (1.0 - cover) * a * c;
            cover += (1.0 - cover) * a;
        }
        above = key >> 8;
        if (++k < STROKE_LAYERS) key = texelFetch(stroke_keys, ivec3(pixel, k), 0).r;
    }
    frag_color = vec4(color, cover);
}
