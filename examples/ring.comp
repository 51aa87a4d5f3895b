#version 430
// Places the vertices of a ring of particles: every iteration calls sin and cos of an angle
// that only ever grows by the same step.
layout(local_size_x = 64) in;

layout(std430, binding = 0) buffer Points { vec2 points[]; };

uniform float radius;

void main()
{
    uint ring = gl_GlobalInvocationID.x;
    const int count = 256;
    float step = 6.2831853 / float(count);
    for (int i = 0; i < count; i++) {
        float a = float(i) * step;
        points[ring * uint(count) + uint(i)] = radius * vec2(cos(a), sin(a));
    }
}
