#version 410 core
// surface.vert: passes one control point of a surface's indexed Bezier net through.
//
// Inputs (viewer/gl/surfaces.py SurfaceMesh: the distinct control points of all patches,
// uploaded once; 16 indices per patch, [i * 4 + j] with i along u and j along v):
//   in_point = (position relative to the surface's float64 origin, weight; 1 polynomial).
// Outputs: vs_point (the same), vs_index (the point's index in the net, gl_VertexID of
// the indexed draw: it orders each patch edge canonically in surface.tesc).

layout(location = 0) in vec4 in_point;

out vec4 vs_point;
flat out int vs_index;

void main()
{
    vs_point = in_point;
    vs_index = gl_VertexID;
}
