// Pinhole perspective camera. Raster coordinates: x to the right, y down,
// (0, 0) the top-left corner of the image, pixel (i, j) covers [i, i+1) x [j, j+1).
#pragma once

#include <cstdint>
#include <string>

#include "core/filter.h"
#include "core/vec.h"

namespace rl {

// The largest image raylab renders: 2^26 pixels (8192 x 8192) and at most 65536 on a side. A render holds a
// double RGB film and float images, about 40 bytes a pixel (2.5 GiB at the limit); larger requests are refused
// where they enter (--size, a scene's film) before anything is allocated.
constexpr uint64_t kMaxImagePixels = uint64_t(1) << 26;
constexpr int64_t kMaxImageSide = 65536;
// Empty if w x h may be rendered, else why not.
inline std::string imageSizeProblem(int64_t w, int64_t h) {
    if (w < 1 || h < 1 || w > kMaxImageSide || h > kMaxImageSide)
        return std::to_string(w) + " x " + std::to_string(h) + ": each side must be in [1, " +
               std::to_string(kMaxImageSide) + "]";
    if (uint64_t(w) * uint64_t(h) > kMaxImagePixels)
        return std::to_string(w) + " x " + std::to_string(h) + " = " + std::to_string(uint64_t(w) * uint64_t(h)) +
               " pixels, more than the " + std::to_string(kMaxImagePixels) +
               " (8192 x 8192) a render may have (about 40 bytes each)";
    return {};
}

struct Camera {
    Vec3 position{0.f};
    Vec3 forward{0.f, 0.f, -1.f}, right{1.f, 0.f, 0.f}, up{0.f, 1.f, 0.f};  // orthonormal
    float tanHalfFovX = 0.41421356f;                                        // 45 degrees horizontal field of view
    int width = 512, height = 512;
    PixelFilter filter;  // the pixel reconstruction filter (core/filter.h); the unit box by default

    // Builds the orthonormal frame from a look direction and an up hint.
    void setLookDirection(const Vec3& pos, const Vec3& fwd, const Vec3& upHint, float horizontalFovDegrees) {
        position = pos;
        forward = normalize(fwd);
        right = normalize(cross(forward, upHint));
        up = cross(right, forward);
        tanHalfFovX = tanf(0.5f * horizontalFovDegrees * kPi / 180.f);
    }
    RL_HD float tanHalfFovY() const { return tanHalfFovX * float(height) / float(width); }

    // Unit direction through raster position (px, py).
    RL_HD Vec3 directionThrough(float px, float py) const {
        float sx = (2.f * px / float(width) - 1.f) * tanHalfFovX;
        float sy = (1.f - 2.f * py / float(height)) * tanHalfFovY();
        return normalize(forward + right * sx + up * sy);
    }

    // Projects a world point to raster coordinates; false when behind the camera or more than `margin` pixels
    // outside the image (a wide filter's pixels reach beyond the border).
    RL_HD bool rasterize(const Vec3& p, Vec2& raster, float margin = 0.f) const {
        Vec3 d = p - position;
        float z = dot(d, forward);
        if (z <= 0.f) return false;
        float sx = dot(d, right) / (z * tanHalfFovX);
        float sy = dot(d, up) / (z * tanHalfFovY());
        raster = Vec2((sx + 1.f) * 0.5f * float(width), (1.f - sy) * 0.5f * float(height));
        return raster.x >= -margin && raster.x < float(width) + margin && raster.y >= -margin &&
               raster.y < float(height) + margin;
    }

    // Area of the image plane at distance 1 from the pinhole (the camera's importance normalization).
    RL_HD float imagePlaneArea() const { return 4.f * tanHalfFovX * tanHalfFovY(); }
};

}  // namespace rl
