// Small vector and frame types used by all kernels (plain structs, host and device).
#pragma once

#include "core/common.h"

namespace rl {

struct Vec2 {
    float x = 0.f, y = 0.f;
    Vec2() = default;
    RL_HD constexpr Vec2(float a, float b) : x(a), y(b) {}
};

struct Vec3 {
    float x = 0.f, y = 0.f, z = 0.f;
    Vec3() = default;
    RL_HD constexpr explicit Vec3(float s) : x(s), y(s), z(s) {}
    RL_HD constexpr Vec3(float a, float b, float c) : x(a), y(b), z(c) {}
    RL_HD float operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
    RL_HD float& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
    RL_HD Vec3 operator-() const { return {-x, -y, -z}; }
    RL_HD Vec3& operator+=(const Vec3& b) {
        x += b.x;
        y += b.y;
        z += b.z;
        return *this;
    }
    RL_HD Vec3& operator-=(const Vec3& b) {
        x -= b.x;
        y -= b.y;
        z -= b.z;
        return *this;
    }
    RL_HD Vec3& operator*=(const Vec3& b) {
        x *= b.x;
        y *= b.y;
        z *= b.z;
        return *this;
    }
    RL_HD Vec3& operator*=(float s) {
        x *= s;
        y *= s;
        z *= s;
        return *this;
    }
    RL_HD Vec3& operator/=(float s) {
        float r = 1.f / s;
        x *= r;
        y *= r;
        z *= r;
        return *this;
    }
};

RL_HD inline Vec3 operator+(const Vec3& a, const Vec3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
RL_HD inline Vec3 operator-(const Vec3& a, const Vec3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
RL_HD inline Vec3 operator*(const Vec3& a, const Vec3& b) { return {a.x * b.x, a.y * b.y, a.z * b.z}; }
RL_HD inline Vec3 operator/(const Vec3& a, const Vec3& b) { return {a.x / b.x, a.y / b.y, a.z / b.z}; }
RL_HD inline Vec3 operator*(const Vec3& a, float s) { return {a.x * s, a.y * s, a.z * s}; }
RL_HD inline Vec3 operator*(float s, const Vec3& a) { return {a.x * s, a.y * s, a.z * s}; }
RL_HD inline Vec3 operator/(const Vec3& a, float s) {
    float r = 1.f / s;
    return {a.x * r, a.y * r, a.z * r};
}
RL_HD inline Vec2 operator+(const Vec2& a, const Vec2& b) { return {a.x + b.x, a.y + b.y}; }
RL_HD inline Vec2 operator-(const Vec2& a, const Vec2& b) { return {a.x - b.x, a.y - b.y}; }
RL_HD inline Vec2 operator*(const Vec2& a, float s) { return {a.x * s, a.y * s}; }

RL_HD inline float dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
RL_HD inline Vec3 cross(const Vec3& a, const Vec3& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
RL_HD inline float lengthSquared(const Vec3& a) { return dot(a, a); }
RL_HD inline float length(const Vec3& a) { return sqrtf(dot(a, a)); }
RL_HD RL_FORCE_INLINE Vec3 normalize(const Vec3& a) { return a * (1.f / length(a)); }
RL_HD inline Vec3 vmin(const Vec3& a, const Vec3& b) { return {minf(a.x, b.x), minf(a.y, b.y), minf(a.z, b.z)}; }
RL_HD inline Vec3 vmax(const Vec3& a, const Vec3& b) { return {maxf(a.x, b.x), maxf(a.y, b.y), maxf(a.z, b.z)}; }
RL_HD inline Vec3 vabs(const Vec3& a) { return {fabsf(a.x), fabsf(a.y), fabsf(a.z)}; }
RL_HD inline float maxComponent(const Vec3& a) { return maxf(a.x, maxf(a.y, a.z)); }
RL_HD inline float minComponent(const Vec3& a) { return minf(a.x, minf(a.y, a.z)); }
RL_HD inline float sumComponents(const Vec3& a) { return a.x + a.y + a.z; }
// Rec. 709 luminance, the weighting SmallVCM uses to pick BSDF components.
RL_HD inline float luminance(const Vec3& c) { return 0.212671f * c.x + 0.715160f * c.y + 0.072169f * c.z; }
RL_HD inline bool isBlack(const Vec3& c) { return c.x == 0.f && c.y == 0.f && c.z == 0.f; }
RL_HD inline bool isFiniteVec(const Vec3& c) { return isFiniteF(c.x) && isFiniteF(c.y) && isFiniteF(c.z); }
RL_HD inline Vec3 reflect(const Vec3& w, const Vec3& n) { return 2.f * dot(w, n) * n - w; }  // w points away

// Orthonormal basis around a unit vector z (Duff et al. 2017, branchless and continuous).
struct Frame {
    Vec3 x, y, z;
    RL_HD Frame() : x(1, 0, 0), y(0, 1, 0), z(0, 0, 1) {}
    RL_HD explicit Frame(const Vec3& n) : z(n) {
        float s = copysignf(1.f, n.z);
        float a = -1.f / (s + n.z);
        float b = n.x * n.y * a;
        x = Vec3(1.f + s * n.x * n.x * a, s * b, -s * n.x);
        y = Vec3(b, s + n.y * n.y * a, -n.y);
    }
    RL_HD Vec3 toLocal(const Vec3& v) const { return {dot(v, x), dot(v, y), dot(v, z)}; }
    RL_HD Vec3 toWorld(const Vec3& v) const { return x * v.x + y * v.y + z * v.z; }
};

// Row-major affine 4x4 transform (the last row is kept for completeness; loaders
// accept only affine matrices).
struct Mat4 {
    float m[4][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};
    RL_HD Vec3 transformPoint(const Vec3& p) const {
        return {m[0][0] * p.x + m[0][1] * p.y + m[0][2] * p.z + m[0][3],
                m[1][0] * p.x + m[1][1] * p.y + m[1][2] * p.z + m[1][3],
                m[2][0] * p.x + m[2][1] * p.y + m[2][2] * p.z + m[2][3]};
    }
    RL_HD Vec3 transformVector(const Vec3& v) const {
        return {m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z, m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
                m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z};
    }
};

RL_HD inline Mat4 operator*(const Mat4& a, const Mat4& b) {
    Mat4 r;
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) {
            float s = 0.f;
            for (int k = 0; k < 4; ++k) s += a.m[i][k] * b.m[k][j];
            r.m[i][j] = s;
        }
    return r;
}

// Rotation by `degrees` about `axis` (any length but zero), counter-clockwise looking down the axis
// (right-handed; Rodrigues' formula): the scene files' rotate / Rotate.
inline Mat4 axisRotation(const Vec3& axis, float degrees) {
    const Vec3 a = normalize(axis);
    const float s = sinf(degrees * kPi / 180.f), c = cosf(degrees * kPi / 180.f);
    Mat4 m;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) m.m[i][j] = a[i] * a[j] * (1.f - c) + (i == j ? c : 0.f);
    m.m[0][1] -= a.z * s, m.m[0][2] += a.y * s;
    m.m[1][0] += a.z * s, m.m[1][2] -= a.x * s;
    m.m[2][0] -= a.y * s, m.m[2][1] += a.x * s;
    return m;
}

}  // namespace rl
