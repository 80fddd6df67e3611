// The reference integrator of the bidirectional algorithms (lt, bpt, lvc-bpt,
// ppm, sppm, pbpm, vcm): one iteration = light pass (vcm_light.h), cache
// compaction and photon search build, camera pass (vcm_camera.h).
// Determinism: light paths run in fixed chunks of kChunk paths whose vertices
// and splats are concatenated and reduced in chunk order; camera paths own
// their pixels. So the image depends only on (seed, iteration), and for
// lvc-bpt / vcm on the cache capacity (grown after an overflow), never on the
// thread count or the scheduling.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "accel/ray_caster.h"
#include "core/log.h"
#include "core/parallel.h"
#include "render/bidir/bidir_params.h"
#include "render/bidir/vcm_camera.h"
#include "render/bidir/vcm_light.h"
#include "render/integrators/cpu_integrators.h"
#include "render/photon/photon_search.h"

namespace rl {

namespace {

using Clock = std::chrono::steady_clock;
constexpr uint32_t kChunk = 1024;
constexpr uint32_t kPreparationPaths = kLvcPreparationPaths;  // thesis Algorithm LVC-BPT
constexpr uint32_t kPreparationIteration = kLvcPreparationIteration;

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

BidirMode modeOf(Algorithm a) {
    switch (a) {
        case Algorithm::Lt:
            return BidirMode::LightTrace;
        case Algorithm::Bpt:
            return BidirMode::Bpt;
        case Algorithm::LvcBpt:
            return BidirMode::LvcBpt;
        case Algorithm::Ppm:
            return BidirMode::Ppm;
        case Algorithm::Sppm:
            return BidirMode::Sppm;
        case Algorithm::Pbpm:
            return BidirMode::Pbpm;
        case Algorithm::Vcm:
            return BidirMode::Vcm;
        default:
            break;
    }
    throw std::invalid_argument(std::string("not a bidirectional algorithm: '") + nameOf(a) + "'");
}

}  // namespace

namespace {

struct ChunkOutput {
    std::vector<LightVertex> vertices;
    std::vector<uint32_t> pathCounts;
    std::vector<std::pair<uint32_t, Vec3>> splats;
    BidirCounters counters;
};

}  // namespace

VcmParams bidirBaseParams(const SceneView& v, const RenderSettings& st, uint32_t maxDepth) {
    VcmParams base;
    base.mode = modeOf(algorithmOf(st));
    base.heuristic = st.heuristic;
    base.maxDepth = maxDepth;
    base.seed = st.seed;
    base.sampler = st.sampler;
    base.lightSelect = st.lightSelect;
    base.numLightPaths = float(v.camera.width) * float(v.camera.height);
    base.pixelsPerUnitArea = base.numLightPaths / v.camera.imagePlaneArea();
    switch (base.mode) {
        case BidirMode::LightTrace:
            base.useVC = false;
            base.useVM = false;
            break;
        case BidirMode::Bpt:
            base.useVC = true;
            base.useVM = false;
            break;
        case BidirMode::LvcBpt:
            base.useVC = true;
            base.useVM = false;
            base.lvc = true;
            break;
        case BidirMode::Ppm:
        case BidirMode::Sppm:
        case BidirMode::Pbpm:
            base.useVC = false;
            base.useVM = true;
            break;
        case BidirMode::Vcm:
            base.useVC = true;
            base.useVM = st.vcmMerging;
            base.lvc = true;
            break;
    }
    return base;
}

VcmParams bidirIterationParams(const VcmParams& base, float baseRadius, float alpha, uint32_t it) {
    VcmParams p = base;
    // Knaus-Zwicker's global radius schedule r_i = r_0 / (i + 1)^((1 - alpha) / 2).
    p.radius = std::max(1e-7f, baseRadius / std::pow(float(it) + 1.f, 0.5f * (1.f - alpha)));
    p.radiusSqr = p.radius * p.radius;
    float etaVcm = kPi * p.radiusSqr * p.numLightPaths;  // report eq. 20
    p.vmNormalization = 1.f / etaVcm;
    p.misVmWeightFactor = p.useVM && p.useVC ? p.mis(etaVcm) : 0.f;
    p.misVcWeightFactor = p.useVM && p.useVC ? p.mis(1.f / etaVcm) : 0.f;
    // Pure merging algorithms weight only among merges: SmallVCM's BPM keeps the connection factor at 0.
    if (p.mode == BidirMode::Pbpm) p.misVcWeightFactor = 0.f;
    return p;
}

uint64_t lightCacheCapacity(double vertices, double bytesPerVertex, bool afterOverflow) {
    const uint64_t capacity = std::max<uint64_t>(1, uint64_t(std::ceil(vertices * kCacheHeadroom)));
    const double bytes = double(capacity) * bytesPerVertex, gib = double(1u << 30);
    if (bytes > kLightCacheBudgetBytes && afterOverflow) {
        // Mid-render: keep the budget and go on dropping the excess (counted in the stats), rather than
        // throwing away the iterations rendered so far.
        warn("the light vertex cache stays at its " + std::to_string(int(kLightCacheBudgetBytes / gib)) +
             " GiB budget; vertices beyond it are dropped and counted");
        return uint64_t(kLightCacheBudgetBytes / bytesPerVertex);
    }
    if (bytes > kLightCacheBudgetBytes) {
        char line[320];
        std::snprintf(line, sizeof line,
                      "the light vertex cache would hold %llu vertices x %.0f B = %.1f GiB, more than the %.0f GiB it "
                      "may take: lower --size or --max-depth",
                      (unsigned long long)capacity, bytesPerVertex, bytes / gib, kLightCacheBudgetBytes / gib);
        throw std::invalid_argument(line);
    }
    return capacity;
}

uint64_t restoredCacheCapacity(const std::vector<uint64_t>& state, uint64_t prepared, double bytesPerVertex) {
    if (state.size() != 1) throw std::invalid_argument("the saved state is not one light vertex cache capacity");
    const uint64_t c = state[0];
    if ((c == 0) != (prepared == 0))
        throw std::invalid_argument(prepared
                                        ? "the saved state has no light vertex cache capacity"
                                        : "the saved state has a light vertex cache capacity, this algorithm none");
    // The capacity only grows (after an overflow), and never beyond the budget.
    if (c && (c < prepared || double(c) * bytesPerVertex > kLightCacheBudgetBytes))
        throw std::invalid_argument("the saved light vertex cache capacity " + std::to_string(c) + " is outside [" +
                                    std::to_string(prepared) + ", the budget]");
    return c;
}

namespace {

template <class Tracer>
struct BidirIntegrator : Integrator {
    BidirTotals totals;
    double averageLength = 0.0;
    int width = 0, height = 0;
    std::vector<float> frame;
    SceneView view;
    Tracer tracer;
    VcmParams base;
    float baseRadius = 0.f, alpha = 0.75f;
    uint64_t capacity = 0;  // 0: unlimited (classic algorithms)
    std::vector<ChunkOutput> chunks;
    std::vector<LightVertex> cache;
    std::vector<Vec3> positions;
    std::vector<uint32_t> pathStart;
    PhotonSearch grid;
    PhotonGridType gridType = PhotonGridType::Full;
    PhotonQueryMode queryMode = PhotonQueryMode::While;

    BidirIntegrator(const Tracer& t, const Scene& scene, const RenderSettings& st) : view(scene.view()), tracer(t) {
        const SceneView& v = view;
        width = v.camera.width;
        height = v.camera.height;
        base = bidirBaseParams(v, st, pathTracerParams(scene, st).maxDepth);
        gridType = st.photonGrid;
        queryMode = st.photonQuery;
        baseRadius = st.radius * v.sceneRadius;
        alpha = st.alpha;
        chunks.resize((size_t(width) * height + kChunk - 1) / kChunk);
        if (base.lvc) prepareCache();
        if (base.useVM && isStochastic(gridType)) checkPhotonKeys(uint64_t(width) * height, base.maxDepth + 1);
    }

    // Thesis Algorithm LVC-BPT, preparation: the average number of stored vertices per light path.
    void prepareCache() {
        VcmParams p = iterationParams(0);
        std::atomic<uint64_t> total{0};
        parallelForChunks(kPreparationPaths, [&](int64_t b, int64_t e) {
            BidirCounters c;
            uint64_t n = 0;
            auto noSplat = [](uint32_t, const Vec3&) {};
            for (int64_t i = b; i < e; ++i)
                n += traceLightPath(view, tracer, p, uint32_t(i), kPreparationIteration, nullptr, 0, c, noSplat);
            total += n;
        });
        averageLength = double(total.load()) / kPreparationPaths;
        capacity = lightCacheCapacity(double(width) * height * averageLength, sizeof(LightVertex));
        base.lvcConnections = std::max(1u, uint32_t(std::ceil(averageLength)));
    }

    VcmParams iterationParams(uint32_t it) const { return bidirIterationParams(base, baseRadius, alpha, it); }

    // The radius is a function of the iteration index alone (bidirIterationParams); the cache capacity is
    // the one state an iteration leaves for the next.
    std::vector<uint64_t> carriedState() const override { return {capacity}; }
    void restoreState(const std::vector<uint64_t>& s) override {
        capacity = restoredCacheCapacity(s, capacity, sizeof(LightVertex));
    }

    void iterate(uint32_t it, Film& film, RenderStats& stats) override {
        stats.bidir.push_back(iterate(it));
        film.addIteration(frame);
        stats.rays = totals.rays;
        stats.shadowRays = totals.shadowRays;
        stats.droppedSamples = totals.dropped;
        stats.averageLightPathLength = averageLength;
    }

    BidirIterationStats iterate(uint32_t it) {
        BidirIterationStats is;
        VcmParams p = iterationParams(it);
        is.radius = p.radius;
        const uint32_t numPaths = uint32_t(width) * uint32_t(height);
        frame.assign(size_t(numPaths) * 3, 0.f);

        // Light pass.
        auto t0 = Clock::now();
        const uint32_t perPath = p.maxDepth + 1;
        // A stochastic grid is filled while the photons are traced (thesis 4.5.2; stochastic_grid.h).
        const bool stochastic = p.useVM && isStochastic(gridType);
        const StochasticGridWriter photonGrid =
            stochastic ? grid.beginStochastic(gridType, queryMode, p.radius, stochasticTableSize(numPaths), p.seed, it,
                                              perPath)
                       : StochasticGridWriter{};
        parallelFor(int64_t(chunks.size()), [&](int64_t ci) {
            ChunkOutput& co = chunks[size_t(ci)];
            co.vertices.clear();
            co.pathCounts.clear();
            co.splats.clear();
            co.counters = BidirCounters();
            std::vector<LightVertex> tmp(perPath);
            auto splat = [&](uint32_t pixel, const Vec3& v) { co.splats.push_back({pixel, v}); };
            uint32_t b = uint32_t(ci) * kChunk, e = std::min(numPaths, b + kChunk);
            for (uint32_t i = b; i < e; ++i) {
                uint32_t n = traceLightPath(view, tracer, p, i, it, tmp.data(), perPath, co.counters, splat);
                n = std::min(n, perPath);
                for (uint32_t k = 0; k < n; ++k) photonGrid.insert(tmp[k].position, i * perPath + k);
                co.vertices.insert(co.vertices.end(), tmp.begin(), tmp.begin() + n);
                co.pathCounts.push_back(n);
            }
        });
        for (const ChunkOutput& co : chunks) {
            for (const auto& s : co.splats) {
                float* f = &frame[size_t(s.first) * 3];
                f[0] += s.second.x;
                f[1] += s.second.y;
                f[2] += s.second.z;
            }
            totals.rays += co.counters.rays;
            totals.shadowRays += co.counters.shadowRays;
            is.connections += co.counters.connections;
        }
        is.lightPassSeconds = since(t0);

        // Compaction into the cache (capacity-limited for the light vertex cache), then the search structure.
        t0 = Clock::now();
        uint64_t produced = 0;
        std::vector<uint64_t> offsets(chunks.size());
        for (size_t ci = 0; ci < chunks.size(); ++ci) {
            offsets[ci] = produced;
            produced += chunks[ci].vertices.size();
        }
        uint64_t stored = capacity ? std::min(produced, capacity) : produced;
        is.cacheCapacity = capacity;
        is.lightVertices = stored;
        is.droppedVertices = produced - stored;
        cache.resize(stored);
        positions.resize(stored);
        pathStart.resize(size_t(numPaths) + 1);
        parallelFor(int64_t(chunks.size()), [&](int64_t ci) {
            const ChunkOutput& co = chunks[size_t(ci)];
            uint64_t o = offsets[size_t(ci)];
            for (size_t k = 0; k < co.vertices.size() && o + k < stored; ++k) {
                cache[o + k] = co.vertices[k];
                positions[o + k] = co.vertices[k].position;
            }
            uint32_t first = uint32_t(ci) * kChunk;
            for (size_t k = 0; k < co.pathCounts.size(); ++k) {
                pathStart[first + k] = uint32_t(std::min(o, stored));
                o += co.pathCounts[k];
            }
        });
        pathStart[numPaths] = uint32_t(stored);
        if (is.droppedVertices)
            capacity = lightCacheCapacity(double(produced), sizeof(LightVertex), true);  // grow, never drop silently
        if (stochastic)
            grid.finishStochastic(pathStart.data());
        else if (p.useVM)
            grid.build(gridType, queryMode, positions.data(), uint32_t(stored), p.radius, p.seed, it);
        is.buildSeconds = since(t0);
        is.lightVertexBytes = stored * sizeof(LightVertex);
        is.photonBytes = p.useVM ? stored * sizeof(Vec3) : 0;
        is.gridBytes = p.useVM ? grid.stats().bytes : 0;

        // Camera pass.
        t0 = Clock::now();
        if (p.mode != BidirMode::LightTrace) {
            if (p.lvc) p.lvcScale = stored ? float(stored) / (float(p.lvcConnections) * p.numLightPaths) : 0.f;
            LightVertexSet lv{cache.data(), positions.data(), pathStart.data(), uint32_t(stored)};
            PhotonSearchView gv;
            if (p.useVM) gv = grid.view();
            std::atomic<uint64_t> rays{0}, shadow{0}, conn{0}, merges{0}, dropped{0};
            parallelForChunks(
                int64_t(numPaths),
                [&](int64_t b, int64_t e) {
                    BidirCounters c;
                    for (int64_t i = b; i < e; ++i) {
                        Vec3 col =
                            traceCameraPath(view, tracer, p, uint32_t(i % width), uint32_t(i / width), it, lv, gv, c);
                        float* f = &frame[size_t(i) * 3];
                        f[0] += col.x;
                        f[1] += col.y;
                        f[2] += col.z;
                    }
                    rays += c.rays;
                    shadow += c.shadowRays;
                    conn += c.connections;
                    merges += c.merges;
                    dropped += c.dropped;
                },
                256);
            totals.rays += rays;
            totals.shadowRays += shadow;
            totals.dropped += dropped;
            is.connections += conn;
            is.merges = merges;
        }
        is.cameraPassSeconds = since(t0);
        return is;
    }
};

}  // namespace

std::unique_ptr<Integrator> makeBidirIntegrator(const Scene& scene, const RenderSettings& st) {
    return makeOverRayCaster<Integrator, BidirIntegrator>(scene.view(), st.accel, scene, st);
}

}  // namespace rl
