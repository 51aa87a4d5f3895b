/* Steering for the agents of a 2D game: each agent heads for its target at a
 * fixed speed. The heading angle is computed only to be turned back into a
 * direction. */
#include <math.h>

typedef struct {
    float x, y;
} vec2f;

vec2f seek_velocity(vec2f position, vec2f target, float speed)
{
    float dx = target.x - position.x;
    float dy = target.y - position.y;
    float heading = atan2f(dy, dx);
    vec2f velocity = { speed * cosf(heading), speed * sinf(heading) };
    return velocity;
}
