// The Embree ray caster of a build without Embree (RAYLAB_EMBREE=OFF, the GPU bundle's build:
// scripts/gpu-bundle): every use is a clear error naming the option, not a missing library. The GPU back
// end and --accel bvh use raylab's own BVH and need none of it.
#if !RAYLAB_HAVE_EMBREE
#include <stdexcept>

#include "accel/embree_tracer.h"

namespace rl {

namespace {
[[noreturn]] void noEmbree() {
    throw std::runtime_error(
        "this raylab was built without Embree (-DRAYLAB_EMBREE=OFF): use --accel bvh (raylab's own BVH); "
        "Embree's comparisons (rte validation, bench raycast) need a build with Embree");
}
}  // namespace

struct EmbreeScene::ErrorState {};

EmbreeScene::EmbreeScene(const SceneView&) { noEmbree(); }
EmbreeScene::~EmbreeScene() = default;
EmbreeScene::EmbreeScene(EmbreeScene&& o) noexcept = default;
EmbreeScene& EmbreeScene::operator=(EmbreeScene&& o) noexcept = default;
void EmbreeScene::release() {}
EmbreeTracer EmbreeScene::tracer() const { noEmbree(); }
bool EmbreeTracer::intersect(const Ray&, Hit&) const { noEmbree(); }
bool EmbreeTracer::occluded(const Ray&) const { noEmbree(); }

}  // namespace rl
#endif
