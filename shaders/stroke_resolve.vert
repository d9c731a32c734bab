#version 410 core
// stroke_resolve.vert — one triangle covering the viewport, for the resolve pass of
// viewer/lines.py's StrokeCompositor. No inputs: positions come from gl_VertexID.
// Outputs: gl_Position (clip space).

void main() {
    vec2 corner = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
    gl_Position = vec4(corner * 2.0 - 1.0, 0.0, 1.0);
}
