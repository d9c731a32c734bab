#version 410 core
// line.vert — vertex stage for CPU-side polylines (control graph, hull, tangents, points).
//
// Mirrors: viewer/lines.py (LineRenderer), which uploads the points and their cumulative
// distance along the polyline in window pixels (for dashes).
// Inputs:   in_position (vec3, scene units; 2D points have z = 0), in_along (float, px)
// Uniforms: mvp (mat4, scene -> clip space, from viewer.camera.gl_matrix)
// Outputs:  gl_Position (clip space), v_along (float, px) -> line.geom

in vec3 in_position;
in float in_along;

uniform mat4 mvp;

out float v_along;

void main() {
    gl_Position = mvp * vec4(in_position, 1.0);
    v_along = in_along;
}
