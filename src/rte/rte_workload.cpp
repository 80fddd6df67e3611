// AO and path-tracing workloads in the two shader models of thesis 3.2.1.
#include "rte/rte_workload.h"

#include <deque>
#include <stdexcept>
#include <utility>

#include "rte/rte_accel.h"
#include "rte/rte_traverse.h"

namespace rl {
namespace {

class UnitSink final : public RteRaySink {
 public:
    explicit UnitSink(RteUnit& unit) : unit_(unit) {}
    void submit(const Ray& ray, uint32_t tag, RteQueueEnd end) override { unit_.submit(ray, tag, end); }

 private:
    RteUnit& unit_;
};

// The immediate caster's input queue, with the unit's front/back discipline.
class QueueSink final : public RteRaySink {
 public:
    void submit(const Ray& ray, uint32_t tag, RteQueueEnd end) override {
        if (end == RteQueueEnd::Front)
            queue.emplace_front(ray, tag);
        else
            queue.emplace_back(ray, tag);
    }
    std::deque<std::pair<Ray, uint32_t>> queue;
};

// Ambient occlusion: at the primary hit, aoRays cosine-weighted rays around the
// geometric normal facing the viewer, of length aoRadius x the bounding-box
// diagonal; the pixel is the fraction that reaches no geometry. Misses are 0.
class AoWorkload final : public RteShadingWorkload {
 public:
    AoWorkload(const SceneView& scene, const RteWorkloadOptions& o)
        : RteShadingWorkload(scene, o), maxDistance_(o.aoRadius * length(scene.boundsMax - scene.boundsMin)) {
        if (o.aoRays == 0) throw std::invalid_argument("ao: at least one AO ray per pixel");
        if (!(o.aoRadius > 0.f)) throw std::invalid_argument("--ao-radius must be positive");
    }

 private:
    struct PathState {
        Vec3 p, n;  // primary hit and its normal
        uint32_t next = 0;
    };
    void begin(RteRaySink& sink) override { emitPrimaries(sink); }
    void reset() override {
        if (options_.shader == RteShader::Continuation) states_.assign(size_t(pixels_) * options_.spp, PathState{});
    }
    // Each unoccluded ray adds 1; integer sums are exact in any order, so both shader models agree bitwise.
    double filmScale() const override { return 1.0 / (double(options_.spp) * options_.aoRays); }

    // AO ray k of a path: sampler dimensions 2 + 2k and 3 + 2k (0 and 1 are the camera's).
    Payload aoRay(uint32_t path, const Vec3& p, const Vec3& n, uint32_t k) const {
        Sampler rng = sampler(path, 2 + 2 * k);
        float u0 = rng.next(), u1 = rng.next();
        Payload a;
        a.st.ray = spawnRay(p, n, Frame(n).toWorld(sampleCosineHemisphere(u0, u1)));
        a.st.ray.tmax = maxDistance_;
        a.path = path;
        a.kind = RteRayKind::Ao;
        return a;
    }

    void shade(const Payload& pl, const Hit& hit, RteRaySink& sink) override {
        const bool tail = options_.shader == RteShader::TailRecursive;
        if (pl.kind == RteRayKind::Primary) {
            if (!hit.valid()) return;
            const Ray& r = pl.st.ray;
            Vec3 p = r.origin + r.dir * hit.t, n = normalize(hit.ng);
            if (dot(n, r.dir) > 0.f) n = -n;
            if (tail) {  // all rays at once, each carrying its pixel (line 2610)
                for (uint32_t k = 0; k < options_.aoRays; ++k) emit(sink, aoRay(pl.path, p, n, k), RteQueueEnd::Front);
            } else {  // one ray in flight per path (line 2625)
                states_[pl.path] = {p, n, 1};
                emit(sink, aoRay(pl.path, p, n, 0), RteQueueEnd::Front);
            }
            return;
        }
        if (!hit.valid()) addToPixel(pl.path, Vec3(1.f));
        if (tail) return;
        PathState& s = states_[pl.path];
        if (s.next < options_.aoRays) emit(sink, aoRay(pl.path, s.p, s.n, s.next++), RteQueueEnd::Front);
    }

    float maxDistance_;
    std::vector<PathState> states_;
};

// The path tracer of render/integrators/path_tracer.h, vertex by vertex (shadeVertex). A shadow
// ray is occluded when the unit (closest hit only) finds any hit in [tmin, tmax]:
// spawnShadowRay already ends it at distance * (1 - 1e-4) minus the origin offsets.
class PtWorkload final : public RteShadingWorkload {
 public:
    PtWorkload(const SceneView& scene, const RteWorkloadOptions& o) : RteShadingWorkload(scene, o) {
        if (o.maxDepth == 0) throw std::invalid_argument("--max-depth must be at least 1");
        params_.maxDepth = o.maxDepth;
        params_.heuristic = o.heuristic;
        params_.seed = o.seed;
    }

 private:
    struct PathState {  // continuation: the path between its rays
        PathVertexState st;
        Vec3 radianceIfVisible{0.f};
        bool more = false, waitingForShadow = false;
    };
    void begin(RteRaySink& sink) override { emitPrimaries(sink); }
    void reset() override {
        if (options_.shader == RteShader::Continuation) states_.assign(size_t(pixels_) * options_.spp, PathState{});
    }
    double filmScale() const override { return 1.0 / double(options_.spp); }

    void shade(const Payload& pl, const Hit& hit, RteRaySink& sink) override {
        if (options_.shader == RteShader::TailRecursive)
            shadeTail(pl, hit, sink);
        else
            shadeContinuation(pl, hit, sink);
    }

    // Fire and forget: the vertex's emission goes to the pixel now, the shadow ray
    // carries its contribution, the extension ray the path state (radiance kept 0,
    // so shadeVertex's radianceIfVisible is exactly the contribution).
    void shadeTail(const Payload& pl, const Hit& hit, RteRaySink& sink) {
        if (pl.kind == RteRayKind::Shadow) {
            if (!hit.valid()) addToPixel(pl.path, pl.weight);
            return;
        }
        PathVertexState st = pl.st;
        st.radiance = Vec3(0.f);
        ShadowQuery q;
        bool more = step(pl.path, st, hit, q);
        if (!isBlack(st.radiance)) addToPixel(pl.path, st.radiance);
        if (q.valid) emit(sink, shadowPayload(pl.path, q, q.radianceIfVisible), RteQueueEnd::Front);
        if (more) emit(sink, extensionPayload(pl.path, st), RteQueueEnd::Front);
    }

    // One ray in flight per path: extension ray, wait; shadow ray, wait; ... The
    // radiance is summed in tracePath's order, so the image equals tracePath's.
    void shadeContinuation(const Payload& pl, const Hit& hit, RteRaySink& sink) {
        PathState& ps = states_[pl.path];
        if (pl.kind == RteRayKind::Shadow) {
            if (!hit.valid()) ps.st.radiance = ps.radianceIfVisible;
            ps.waitingForShadow = false;
        } else {
            if (pl.kind == RteRayKind::Primary) ps.st = pl.st;
            ShadowQuery q;
            ps.more = step(pl.path, ps.st, hit, q);
            if (q.valid) {
                ps.radianceIfVisible = q.radianceIfVisible;
                ps.waitingForShadow = true;
                emit(sink, shadowPayload(pl.path, q, Vec3(0.f)), RteQueueEnd::Front);
                return;
            }
        }
        if (ps.more) {
            emit(sink, extensionPayload(pl.path, ps.st), RteQueueEnd::Front);
            return;
        }
        bool dropped = false;
        addToPixel(pl.path, finishedRadiance(ps.st.radiance, &dropped));
        if (dropped) countDropped();
    }

    bool step(uint32_t path, PathVertexState& st, const Hit& hit, ShadowQuery& q) const {
        Sampler rng = sampler(path, st.dimension);
        bool more = shadeVertex(scene_, params_, st, hit.valid(), hit, rng, q);
        st.dimension = rng.dimension;
        return more;
    }
    static Payload shadowPayload(uint32_t path, const ShadowQuery& q, const Vec3& weight) {
        Payload s;
        s.st.ray = q.ray;
        s.weight = weight;
        s.path = path;
        s.kind = RteRayKind::Shadow;
        return s;
    }
    static Payload extensionPayload(uint32_t path, const PathVertexState& st) {
        Payload e;
        e.st = st;
        e.path = path;
        e.kind = RteRayKind::Extension;
        return e;
    }

    PathTracerParams params_;
    std::vector<PathState> states_;
};

}  // namespace

const char* rteShaderName(RteShader shader) { return shader == RteShader::TailRecursive ? "tail" : "continuation"; }

RteShadingWorkload::RteShadingWorkload(const SceneView& scene, const RteWorkloadOptions& options)
    : scene_(scene), options_(options) {
    if (scene.numSpheres > 0)
        throw std::invalid_argument("the RTE unit intersects triangles only; the scene has " +
                                    std::to_string(scene.numSpheres) + " sphere(s)");
    if (options.spp == 0) throw std::invalid_argument("--spp must be at least 1");
    width_ = uint32_t(scene.camera.width), height_ = uint32_t(scene.camera.height);
    pixels_ = width_ * height_;
    if (pixels_ == 0 || uint64_t(pixels_) * options.spp > 0xffffffffu)
        throw std::invalid_argument("image size times --spp must be in [1, 2^32)");
}

void RteShadingWorkload::start(RteUnit& unit) {
    UnitSink sink(unit);
    prepare();
    begin(sink);
}

void RteShadingWorkload::consume(const RteResult& result, RteUnit& unit) {
    UnitSink sink(unit);
    dispatch(result.tag, result.hit, sink);
}

void RteShadingWorkload::runImmediate(const RteAccel& accel) {
    QueueSink sink;
    prepare();
    begin(sink);
    while (!sink.queue.empty()) {
        auto [ray, tag] = sink.queue.front();
        sink.queue.pop_front();
        Hit hit;
        rteIntersect(accel.bytes.data(), accel.bytes.size(), ray, hit);
        dispatch(tag, hit, sink);
    }
}

void RteShadingWorkload::prepare() {
    film_.assign(size_t(pixels_) * 3, 0.0);
    slots_.clear(), slotRay_.clear(), freeSlots_.clear();
    rays_.clear(), hits_.clear(), kinds_.clear();
    submitted_ = returned_ = dropped_ = 0;
    reset();
}

void RteShadingWorkload::emit(RteRaySink& sink, const Payload& payload, RteQueueEnd end) {
    uint32_t tag;
    if (!freeSlots_.empty()) {
        tag = freeSlots_.back();
        freeSlots_.pop_back();
        slots_[tag] = payload;
    } else {
        tag = uint32_t(slots_.size());
        slots_.push_back(payload);
        slotRay_.push_back(0);
    }
    slotRay_[tag] = uint32_t(submitted_);
    if (options_.record) {
        rays_.push_back(payload.st.ray);
        hits_.emplace_back();
        kinds_.push_back(payload.kind);
    }
    ++submitted_;
    sink.submit(payload.st.ray, tag, end);
}

void RteShadingWorkload::dispatch(uint32_t tag, const Hit& hit, RteRaySink& sink) {
    if (tag >= slots_.size() || slotRay_[tag] == kInvalidId)
        throw std::logic_error("RTE workload: a result for tag " + std::to_string(tag) + ", which is not in flight");
    Payload payload = slots_[tag];  // a copy: shading reuses the slot
    if (options_.record) hits_[slotRay_[tag]] = hit;
    slotRay_[tag] = kInvalidId;
    freeSlots_.push_back(tag);
    ++returned_;
    shade(payload, hit, sink);
}

void RteShadingWorkload::emitPrimaries(RteRaySink& sink) {
    for (uint32_t s = 0; s < options_.spp; ++s)
        for (uint32_t pixel = 0; pixel < pixels_; ++pixel) {
            uint32_t path = s * pixels_ + pixel;
            Sampler rng = sampler(path, 0);
            Payload p;
            p.st = startPath(scene_, rng, pixel % width_, pixel / width_);  // dimensions 0 and 1
            p.path = path;
            p.kind = RteRayKind::Primary;
            emit(sink, p, RteQueueEnd::Back);
        }
}

Sampler RteShadingWorkload::sampler(uint32_t path, uint32_t dimension) const {
    return Sampler(options_.seed, path / pixels_, path % pixels_, dimension);  // pixelSampler's key
}

void RteShadingWorkload::addToPixel(uint32_t path, const Vec3& value) {
    if (!isFiniteVec(value)) {
        ++dropped_;
        return;
    }
    double* f = &film_[size_t(pixelOf(path)) * 3];
    f[0] += value.x, f[1] += value.y, f[2] += value.z;
}

Image RteShadingWorkload::image() const {
    Image img{int(width_), int(height_)};
    double scale = filmScale();
    for (size_t i = 0; i < film_.size(); ++i) img.rgb[i] = float(film_[i] * scale);
    return img;
}

std::unique_ptr<RteShadingWorkload> makeRteWorkload(const std::string& name, const SceneView& scene,
                                                    const RteWorkloadOptions& options) {
    if (name == "ao16") return std::make_unique<AoWorkload>(scene, options);
    if (name == "pt") return std::make_unique<PtWorkload>(scene, options);
    throw std::invalid_argument("unknown RTE workload '" + name + "' (expected ao16 or pt)");
}

}  // namespace rl
