// Embree 3 ray caster (CPU only): the reference the own BVH is checked and timed against.
#pragma once

#ifndef RAYLAB_HAVE_EMBREE
#define RAYLAB_HAVE_EMBREE 1
#endif
#if RAYLAB_HAVE_EMBREE
#include <embree3/rtcore.h>
#else  // RAYLAB_EMBREE=OFF: the types only, every use throws (accel/no_embree.cpp)
struct RTCDeviceTy;
struct RTCSceneTy;
using RTCDevice = RTCDeviceTy*;
using RTCScene = RTCSceneTy*;
struct RTCIntersectContext {};
#endif

#include <memory>

#include "accel/ray.h"
#include "scene/scene_view.h"

namespace rl {

struct EmbreeTracer {
    RTCScene scene = nullptr;
    uint32_t numTriangles = 0;    // global id of the first sphere
    RTCIntersectContext context;  // initialized once; copied per call (Embree writes instID into it)

    bool intersect(const Ray& ray, Hit& hit) const;  // closest hit; overwrites `hit`
    bool occluded(const Ray& ray) const;
};

// RAII Embree device + scene: geometry 0 the triangles (indices shared with the
// SceneView, which must outlive this; positions copied, since Embree needs 16
// readable bytes at the last vertex), geometry 1 the spheres as user geometry
// using the same intersectSphere as the BVH. Built with RTC_BUILD_QUALITY_HIGH.
// Embree errors throw std::runtime_error carrying Embree's message.
class EmbreeScene {
 public:
    explicit EmbreeScene(const SceneView& scene);
    ~EmbreeScene();
    EmbreeScene(EmbreeScene&& other) noexcept;
    EmbreeScene& operator=(EmbreeScene&& other) noexcept;
    EmbreeScene(const EmbreeScene&) = delete;
    EmbreeScene& operator=(const EmbreeScene&) = delete;

    EmbreeTracer tracer() const;
    RTCScene handle() const { return scene_; }

    struct ErrorState;  // the device error callback's record (heap-allocated, so moves keep it valid)

 private:
    void release();

    RTCDevice device_ = nullptr;
    RTCScene scene_ = nullptr;
    uint32_t numTriangles_ = 0;
    std::unique_ptr<ErrorState> errors_;
};

}  // namespace rl
