// Trigonometry where it belongs: an angle typed by a person, a field of view, a
// wave over time, and an angle that is the output. notrig reports nothing here.
#include <cmath>
#include <cstdio>

struct Mat2 {
    float m00, m01, m10, m11;
};

// Perspective projection: the vertical field of view comes from a config file.
float focal_length(float fov_y_radians) { return 1.0f / std::tan(fov_y_radians * 0.5f); }

// A rotation from an angle the user typed, in degrees.
Mat2 rotation_from_degrees(float degrees)
{
    float r = degrees * 3.14159265f / 180.0f;
    float c = std::cos(r);
    float s = std::sin(r);
    return Mat2{c, -s, s, c};
}

// A bobbing animation driven by time.
float bob_height(float time_s, float amplitude) { return amplitude * std::sin(2.0f * time_s); }

// The heading is stored and printed: the angle is the result.
float heading_degrees(float dx, float dy) { return std::atan2(dy, dx) * 180.0f / 3.14159265f; }

void print_heading(float dx, float dy) { std::printf("heading: %.1f deg\n", heading_degrees(dx, dy)); }
