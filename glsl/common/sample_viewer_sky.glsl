// Shared by the composite (post/tonemap.frag) and what transmission sees behind a surface
// (forward_layered.frag), so the sky through glass continues the sky around it. Include after
// the `frame` uniform block.

// The glTF Sample Viewer's background (cubemap.vert): a cube of half-size 1 around the camera,
// its view-projection's translation column replaced by (0, 0, 0, 0.1), so clip w = -z + 0.1.
// A pixel then sees the cube from 0.1 behind the camera along its own ray direction, and the
// cube map is read at the point hit (perspective-correct interpolation of the corner
// directions finds exactly that point).
vec3 sample_viewer_sky_direction(vec3 dir) {
    // The camera's backward axis in world space: the view matrix's third row.
    vec3 back = vec3(frame.view[0][2], frame.view[1][2], frame.view[2][2]);
    vec3 origin = 0.1 * back;
    vec3 safe = mix(dir, vec3(1e-8), lessThan(abs(dir), vec3(1e-8)));
    vec3 to_wall = (sign(safe) - origin) / safe;
    float t = min(to_wall.x, min(to_wall.y, to_wall.z));
    return origin + t * dir;
}
