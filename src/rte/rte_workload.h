// Shader models and workloads that drive the RTE (thesis 3.2.1, simulator loop
// line 2573 on): all primary rays go into the input queue at start (line 2588),
// rays spawned by shading go in ahead of them (RteQueueEnd::Front, line 2596).
//
// Tail-recursive shaders fire rays and forget them: every ray carries its pixel
// and the contribution it adds when it returns (line 2610). Continuation shaders
// keep a per-path state machine that is resumed when its one ray in flight
// returns (line 2625). Workloads:
//   ao16: ambient occlusion, 16 cosine-weighted rays per primary hit (the thesis's workload);
//   pt:   the path tracer of render/integrators/path_tracer.h (next-event estimation, MIS, roulette),
//         its extension and shadow rays going through the unit.
// The same shading code runs with an immediate ray caster (runImmediate): the
// software renderer whose image the simulator's must equal.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/image.h"
#include "render/integrators/path_tracer.h"
#include "rte/rte_unit.h"
#include "scene/scene_view.h"

namespace rl {

struct RteAccel;

enum class RteShader : uint8_t { TailRecursive, Continuation };
enum class RteRayKind : uint8_t { Primary, Ao, Extension, Shadow };

// AO ray length as a fraction of the scene's bounding-box diagonal (the thesis gives
// none): 0.1 keeps AO a local effect, as in the usual "AO radius" of renderers.
constexpr float kRteDefaultAoRadius = 0.1f;

struct RteWorkloadOptions {
    RteShader shader = RteShader::TailRecursive;
    uint32_t seed = 0;
    uint32_t spp = 1;      // camera samples per pixel; sample s uses sampler iteration s
    uint32_t aoRays = 16;  // ao16
    float aoRadius = kRteDefaultAoRadius;
    uint32_t maxDepth = kDefaultMaxDepth;  // pt: path segments
    MisHeuristic heuristic = MisHeuristic::Power;
    bool record = true;  // keep every ray and its result (validation after the run)
};

// Where shading sends rays: the unit's input queue or the immediate caster's.
class RteRaySink {
 public:
    virtual ~RteRaySink() = default;
    virtual void submit(const Ray& ray, uint32_t tag, RteQueueEnd end) = 0;
};

// The part common to the workloads: per-ray payload slots (tag = slot index, so
// memory follows the rays in flight), the film, and the record of rays and results.
class RteShadingWorkload : public RteWorkload {
 public:
    RteShadingWorkload(const SceneView& scene, const RteWorkloadOptions& options);

    void start(RteUnit& unit) override;
    void consume(const RteResult& result, RteUnit& unit) override;
    // The software renderer: the same shading, rays cast at once by rteIntersect on
    // `accel`'s image, queued front/back exactly like the unit's input queue.
    void runImmediate(const RteAccel& accel);

    // Per pixel: ao16 the unoccluded fraction, pt the radiance, averaged over spp.
    Image image() const;
    uint32_t width() const { return width_; }
    uint32_t height() const { return height_; }
    const std::vector<Ray>& rays() const { return rays_; }  // by ray id (submission order)
    const std::vector<Hit>& hits() const { return hits_; }
    const std::vector<RteRayKind>& kinds() const { return kinds_; }
    uint64_t raysSubmitted() const { return submitted_; }
    uint64_t raysReturned() const { return returned_; }
    uint64_t droppedContributions() const { return dropped_; }  // NaN/Inf (pt)
    const RteWorkloadOptions& options() const { return options_; }

 protected:
    // What a ray carries (tail-recursive) or the handle of its path (continuation).
    // st.ray is the ray; for pt extension rays st is the path's state (thesis 4.3's
    // PathVertexState), for shadow rays `weight` is the contribution if unoccluded.
    struct Payload {
        PathVertexState st;
        Vec3 weight{0.f};
        uint32_t path = 0;  // sample * pixels + pixel
        RteRayKind kind = RteRayKind::Primary;
    };
    virtual void begin(RteRaySink& sink) = 0;
    virtual void shade(const Payload& ray, const Hit& hit, RteRaySink& sink) = 0;
    virtual void reset() = 0;
    virtual double filmScale() const = 0;  // film sum -> pixel value

    void emit(RteRaySink& sink, const Payload& payload, RteQueueEnd end);
    void emitPrimaries(RteRaySink& sink);  // every (sample, pixel): camera ray, dimensions 0 and 1
    Sampler sampler(uint32_t path, uint32_t dimension) const;
    uint32_t pixelOf(uint32_t path) const { return path % pixels_; }
    void addToPixel(uint32_t path, const Vec3& value);  // drops NaN/Inf
    void countDropped() { ++dropped_; }

    SceneView scene_;
    RteWorkloadOptions options_;
    uint32_t width_ = 0, height_ = 0, pixels_ = 0;
    std::vector<double> film_;  // rgb per pixel, sums over samples

 private:
    void prepare();
    void dispatch(uint32_t tag, const Hit& hit, RteRaySink& sink);
    std::vector<Payload> slots_;
    std::vector<uint32_t> slotRay_, freeSlots_;
    std::vector<Ray> rays_;
    std::vector<Hit> hits_;
    std::vector<RteRayKind> kinds_;
    uint64_t submitted_ = 0, returned_ = 0, dropped_ = 0;
};

// "ao16" or "pt"; throws std::invalid_argument for other names.
std::unique_ptr<RteShadingWorkload> makeRteWorkload(const std::string& name, const SceneView& scene,
                                                    const RteWorkloadOptions& options);
const char* rteShaderName(RteShader shader);

}  // namespace rl
