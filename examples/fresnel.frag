#version 450
// Fragment shader with a Schlick Fresnel term. dot(H, V) is the cosine of half
// the angle between L and V; this shader gets it by halving the angle itself.
layout(location = 0) in vec3 vNormal;
layout(location = 1) in vec3 vToLight;
layout(location = 2) in vec3 vToEye;
layout(location = 0) out vec4 fragColor;

uniform vec3 uF0;
uniform vec3 uAlbedo;

vec3 schlick(vec3 f0, float cosTheta)
{
    return f0 + (1.0 - f0) * pow(1.0 - cosTheta, 5.0);
}

void main()
{
    vec3 n = normalize(vNormal);
    vec3 l = normalize(vToLight);
    vec3 v = normalize(vToEye);
    float cosLV = clamp(dot(l, v), -1.0, 1.0);
    float cosHalf = cos(0.5 * acos(cosLV));
    // A rim term from the sine of the angle between the normal and the eye.
    float rim = sin(acos(clamp(dot(n, v), 0.0, 1.0)));
    vec3 f = schlick(uF0, cosHalf);
    fragColor = vec4(uAlbedo * max(dot(n, l), 0.0) + f * rim, 1.0);
}
