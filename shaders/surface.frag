#version 410 core
// surface.frag: shades a surface by one of the modes surface designers judge it with.
//
// Mirrors viewer.layers.SurfaceStyle (the modes, SHADING_MODES, and the curvature colour
// map CURVATURE_COLORS, both passed in by viewer/gl/surfaces.py).
// Inputs: te_position (the surface's frame), te_normal (unit, Su × Sv), te_curvature
//   (K, H), te_uv (the patch's parameters), from surface.tese; built with
//   SURFACE_FRAGMENT_CURVATURE (the curvature modes), te_net: the patch's points.
// Uniforms:
//   int   shading          SHADING_LIT, _ZEBRA, _ISOPHOTES, _GAUSSIAN, _MEAN, _NORMALS
//   vec4  color            the surface's colour (RGBA 0..1)
//   vec4  eye              the eye in the surface's frame (w = 1), or the direction
//                          toward it (w = 0: orthographic)
//   vec3  view_right, view_up   the picture's right and up directions in the scene
//   float stripes          zebra: stripes over 180 degrees of reflected directions;
//                          isophotes: bands of n · l from 0 to 1
//   vec2  curvature_range  the values drawn as the colour map's first and last colour
//   vec3  colormap[5]      CURVATURE_COLORS, evenly spaced over the range
//   vec2  isocurves        lines at u = k / isocurves.x and v = k / isocurves.y per
//                          patch (0: none), in iso_u_color and iso_v_color, 1.5 px wide
// Output: frag_color = (colour, 0): opaque with depth, alpha left 0 (the strokes'
//   scratch, viewer/gl/lines.py).

in vec3 te_position;
in vec3 te_normal;
in vec2 te_curvature;
in vec2 te_uv;
#ifdef SURFACE_FRAGMENT_CURVATURE
// The curvature modes evaluate K and H here, at the fragment's own (u, v): interpolated
// between vertices they would lose the peaks of a patch that is flat on screen (few
// triangles) yet curved (a paraboloid's vertex).
flat in vec4 te_net[16];
vec4 surface_point(int i, int j)
{
    return te_net[i * 4 + j];
}
#include "surface.glsl"
#endif

uniform int shading;
uniform vec4 color;
uniform vec4 eye;
uniform vec3 view_right;
uniform vec3 view_up;
uniform float stripes;
uniform vec2 curvature_range;
uniform vec3 colormap[5];
uniform vec2 isocurves;
uniform vec4 iso_u_color;
uniform vec4 iso_v_color;

out vec4 frag_color;

const float PI = 3.14159265358979;

vec3 false_color(float value)
{
    float t = clamp((value - curvature_range.x) / (curvature_range.y - curvature_range.x),
                    0.0, 1.0) * 4.0;
    int k = int(min(floor(t), 3.0));
    return mix(colormap[k], colormap[k + 1], t - float(k));
}

// 1 on a band edge of width `pixels` of the function f's integer levels, 0 away from it.
float level_line(float f, float pixels)
{
    float distance = abs(fract(f + 0.5) - 0.5) / max(fwidth(f), 1e-12);
    return clamp(0.5 * pixels + 0.5 - distance, 0.0, 1.0);
}

void main()
{
    vec3 n = normalize(te_normal);
    vec3 to_eye = eye.w > 0.5 ? normalize(eye.xyz - te_position) : normalize(eye.xyz);
    // Two-sided: the side facing the eye is lit.
    vec3 facing_n = dot(n, to_eye) < 0.0 ? -n : n;
    float diffuse = max(dot(facing_n, to_eye), 0.0);
    vec3 lit = color.rgb * (0.25 + 0.75 * diffuse) + 0.25 * pow(diffuse, 40.0);
    vec3 result = lit;
    vec2 curvature = te_curvature;
#ifdef SURFACE_FRAGMENT_CURVATURE
    vec3 unused_normal;
    patch_normal_curvature(te_uv.x, te_uv.y, unused_normal, curvature);
#endif
    if (shading == SHADING_ZEBRA) {
        // Reflection lines: the environment is stripes of constant angle around the
        // picture's up axis; the reflected view direction picks the stripe.
        vec3 r = reflect(-to_eye, facing_n);
        vec3 toward = normalize(cross(view_right, view_up));
        float angle = atan(dot(r, view_right), dot(r, toward));
        float f = angle / PI * stripes;
        // A band edge smoothed over one pixel (multisampling shades once per pixel).
        float across = abs(fract(f) - 0.5) * 2.0;       // 0 mid-white, 1 mid-black
        float band = 1.0 - smoothstep(0.5 - fwidth(f), 0.5 + fwidth(f), across);
        result = mix(vec3(0.08), vec3(0.97), band) * (0.8 + 0.2 * diffuse);
    } else if (shading == SHADING_ISOPHOTES) {
        float f = diffuse * stripes;
        result = mix(lit, vec3(0.05), level_line(f, 1.5));
    } else if (shading == SHADING_GAUSSIAN) {
        result = false_color(curvature.x);
    } else if (shading == SHADING_MEAN) {
        result = false_color(curvature.y);
    } else if (shading == SHADING_NORMALS) {
        result = 0.5 + 0.5 * n;
    }
    if (isocurves.x > 0.0)
        result = mix(result, iso_u_color.rgb, iso_u_color.a * level_line(te_uv.x * isocurves.x, 1.5));
    if (isocurves.y > 0.0)
        result = mix(result, iso_v_color.rgb, iso_v_color.a * level_line(te_uv.y * isocurves.y, 1.5));
    frag_color = vec4(min(result, vec3(1.0)), 0.0);
}
