// pbrt-v4's transform operations (Translate, Rotate, LookAt) as raylab matrices, and the 3 x 3 determinant
// and affine inverse the loader's parts use.
#include <cmath>

#include "scene/pbrt_internal.h"

namespace rl::pbrt {

Mat4 translation(Vec3 t) {
    Mat4 m;
    m.m[0][3] = t.x, m.m[1][3] = t.y, m.m[2][3] = t.z;
    return m;
}

// pbrt's Rotate: theta degrees about `axis`, counter-clockwise looking down the axis (right-handed).
Mat4 rotation(const Loc& loc, float degrees, Vec3 axis) {
    if (!(lengthSquared(axis) > 0.f)) fail(loc, "Rotate axis is zero");
    return axisRotation(axis, degrees);
}

// pbrt's LookAt: camera-from-world of a camera at `eye` looking at `look`. Camera space is pbrt's
// left-handed one: +z forward, +y up, +x = normalize(cross(up, dir)) the image's right.
Mat4 lookAt(const Loc& loc, Vec3 eye, Vec3 look, Vec3 up) {
    Vec3 dir = look - eye;
    if (!(lengthSquared(dir) > 0.f)) fail(loc, "LookAt eye and look point are the same");
    dir = normalize(dir);
    if (!(lengthSquared(up) > 0.f)) fail(loc, "LookAt up vector is zero");
    Vec3 right = cross(normalize(up), dir);
    if (!(length(right) > 1e-6f)) fail(loc, "LookAt up vector is parallel to the viewing direction");
    right = normalize(right);
    Vec3 newUp = cross(dir, right);
    Mat4 worldFromCamera;
    for (int r = 0; r < 3; ++r)
        worldFromCamera.m[r][0] = right[r], worldFromCamera.m[r][1] = newUp[r], worldFromCamera.m[r][2] = dir[r],
        worldFromCamera.m[r][3] = eye[r];
    return inverseAffine(worldFromCamera);
}

float determinant3(const Mat4& m) {
    const auto& a = m.m;
    return a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
           a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
}

Mat4 inverseAffine(const Mat4& m) {
    const auto& a = m.m;
    float det = determinant3(m);
    Mat4 r;
    r.m[0][0] = (a[1][1] * a[2][2] - a[1][2] * a[2][1]) / det;
    r.m[0][1] = (a[0][2] * a[2][1] - a[0][1] * a[2][2]) / det;
    r.m[0][2] = (a[0][1] * a[1][2] - a[0][2] * a[1][1]) / det;
    r.m[1][0] = (a[1][2] * a[2][0] - a[1][0] * a[2][2]) / det;
    r.m[1][1] = (a[0][0] * a[2][2] - a[0][2] * a[2][0]) / det;
    r.m[1][2] = (a[0][2] * a[1][0] - a[0][0] * a[1][2]) / det;
    r.m[2][0] = (a[1][0] * a[2][1] - a[1][1] * a[2][0]) / det;
    r.m[2][1] = (a[0][1] * a[2][0] - a[0][0] * a[2][1]) / det;
    r.m[2][2] = (a[0][0] * a[1][1] - a[0][1] * a[1][0]) / det;
    for (int i = 0; i < 3; ++i) r.m[i][3] = -(r.m[i][0] * a[0][3] + r.m[i][1] * a[1][3] + r.m[i][2] * a[2][3]);
    return r;
}

}  // namespace rl::pbrt
