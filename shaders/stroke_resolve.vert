#version 410 core
// stroke_resolve.vert — one triangle covering the viewport, for the resolve pass of
// viewer/lines.py's StrokeCompositor. No inputs: positions come from gl_VertexID.
// Uniforms: resolve_depth (NDC z of the triangle; 0 unless set: viewer.gl.stroke_layers
// draws at 1).
// Outputs: gl_Position (clip space).

uniform float resolve_depth;

void main() {
    vec2 corner = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
    gl_Position = vec4(corner * 2.0 - 1.0, resolve_depth, 1.0);
}
