// Turns a turret so that its barrel (model +Z) points at a target, and decides whether the
// target is inside the turret's firing cone. The angle is computed twice only to be undone.
#include <cmath>

struct Vec3 { float x, y, z; };
struct Quat { float w, x, y, z; };

static float dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static Vec3 cross(Vec3 a, Vec3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
static Vec3 normalize(Vec3 v)
{
    float k = 1.0f / std::sqrt(dot(v, v));
    return {v.x * k, v.y * k, v.z * k};
}

// The rotation taking the barrel's rest direction onto the aim, as a quaternion.
Quat aim_rotation(Vec3 rest, Vec3 aim)
{
    Vec3 from = normalize(rest);
    Vec3 to = normalize(aim);
    float angle = std::acos(dot(from, to));
    Vec3 axis = normalize(cross(from, to));
    float s = std::sin(angle * 0.5f);
    return Quat{std::cos(angle * 0.5f), axis.x * s, axis.y * s, axis.z * s};
}

// Whether the target lies within 15 degrees of where the barrel points.
bool in_firing_cone(Vec3 barrel, Vec3 to_target)
{
    float c = dot(normalize(barrel), normalize(to_target));
    return std::acos(c) < 0.2617994f;
}
