#version 410 core
// disc.vert — control points as point sprites: one vertex per disc, no geometry stage.
//
// Mirrors: viewer/lines.py (LineRenderer.discs), which uploads the centres in the line
// stage's vertex layout (in_along is unused here).
// Inputs:   in_position (vec3, scene units; 2D points have z = 0)
// Uniforms: mvp (mat4, scene -> clip space), disc_diameter (float, px)
// Outputs:  gl_Position (clip space), gl_PointSize (diameter + the 1 px ramp margin)

in vec3 in_position;

uniform mat4 mvp;
uniform float disc_diameter;

void main() {
    gl_Position = mvp * vec4(in_position, 1.0);
    gl_PointSize = disc_diameter + 2.0;
}
