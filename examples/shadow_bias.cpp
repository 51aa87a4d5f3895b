// Shading helpers of a small CPU renderer: a slope-scaled shadow bias and a
// Kajiya-Kay hair term. Both go from a cosine to an angle and straight back.
#include <algorithm>
#include <cmath>

struct Vec3 {
    float x, y, z;
};

static float dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

// Steeper light angles need more depth bias: base * tan(theta), capped.
float shadow_bias(const Vec3& normal, const Vec3& to_light, float base)
{
    float cos_theta = std::clamp(dot(normal, to_light), 0.01f, 1.0f);
    float bias = base * std::tan(std::acos(cos_theta));
    return std::min(bias, 0.01f);
}

// Diffuse term of the Kajiya-Kay hair model: the sine of the angle between the
// strand tangent and the light direction (both unit length).
float hair_diffuse(const Vec3& tangent, const Vec3& to_light)
{
    float t_dot_l = dot(tangent, to_light);
    float theta = std::acos(t_dot_l);
    return std::sin(theta);
}
