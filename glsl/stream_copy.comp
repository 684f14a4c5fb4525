#version 450
// A streaming copy, vec4 in -> vec4 out: the bandwidth the roofline of a shading pass uses.
layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer In { vec4 src[]; };
layout(std430, binding = 1) writeonly buffer Out { vec4 dst[]; };
layout(push_constant) uniform Push { uint count; } pc;
void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i < pc.count) dst[i] = src[i];
}
