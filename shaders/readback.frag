#version 410 core
// readback.frag: stores the value readback.geom computed, unchanged, in a float32 target.
// Input: rb_value (world position, total pieces). Output: fragment colour = rb_value.

flat in vec4 rb_value;
out vec4 frag_value;

void main()
{
    frag_value = rb_value;
}
