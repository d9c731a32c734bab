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
// Output (colour, cover), premultiplied, for blending (ONE, ONE_MINUS_SRC_ALPHA) over the
// framebuffer (its alpha kept: ZERO, ONE); pixels no stroke touched are discarded. Every
// layer read is set back to 0, ready for the next frame's strokes.
// Expects: STROKE_LAYERS defined (the number of layers).

layout(r32ui) coherent uniform uimage2DArray stroke_layers;
uniform sampler2D stroke_colors;

out vec4 frag_color;

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    if (imageLoad(stroke_layers, ivec3(pixel, 0)).r == 0u) discard;
    int width = textureSize(stroke_colors, 0).x;
    vec3 color = vec3(0.0);
    float cover = 0.0;
    uint keys[STROKE_LAYERS];
    for (int k = 0; k < STROKE_LAYERS; ++k) keys[k] = 0u;
    for (int k = 0; k < STROKE_LAYERS; ++k) {
        keys[k] = imageLoad(stroke_layers, ivec3(pixel, k)).r;
        if (keys[k] == 0u) break;
        imageStore(stroke_layers, ivec3(pixel, k), uvec4(0u));
    }
    for (int k = STROKE_LAYERS - 1; k >= 0; --k) {
        uint key = keys[k];
        if (key == 0u) continue;
        uint stroke = (key >> 8) - 1u;
        // NB: racing fragments can leave one stroke in two adjacent layers: the larger
        // (above) is its coverage.
        if (k > 0 && (keys[k - 1] >> 8) == (key >> 8)) continue;
        float a = float(key & 255u) / 255.0;
        vec3 c = texelFetch(stroke_colors, ivec2(int(stroke) % width, int(stroke) / width), 0).rgb;
        color = c * a + color * (1.0 - a);
        cover = a + cover * (1.0 - a);
    }
    frag_color = vec4(color, cover);
}
