#version 450
// A full-screen fragment shader: a camera ray from the field of view and a
// water ripple driven by time. Trigonometry at the edges: no finding here.
layout(location = 0) in vec2 vUv;
layout(location = 0) out vec4 fragColor;

uniform float uFovY;
uniform float uAspect;
uniform float uTime;

void main()
{
    float halfHeight = tan(uFovY * 0.5);
    vec2 ndc = vUv * 2.0 - 1.0;
    vec3 ray = normalize(vec3(ndc.x * halfHeight * uAspect, ndc.y * halfHeight, -1.0));
    float ripple = 0.5 + 0.5 * sin(20.0 * length(ndc) - 3.0 * uTime);
    fragColor = vec4(ray * 0.5 + 0.5, 1.0) * ripple;
}
