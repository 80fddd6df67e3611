// The host side of the bidirectional mappings on the CPU back end: per frame
// (= one iteration of the reference, bidir_renderer.cpp) the light pass as one
// launch of persistent lanes, the cache compaction and photon-search build,
// the camera pass as one launch (single kernel, bidir_sk.h) or as a loop of
// extend / connect / shadow / merge launches (multi-kernel, bidir_mk.h);
// naive-bpt is one launch doing both passes. The host reorders what the lanes
// appended (vertices, splats) into path order, so the film adds what the
// reference adds, in its order.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/parallel.h"
#include "render/bidir/bidir_renderer.h"
#include "render/mapping/bidir_cache.h"
#include "render/mapping/bidir_mk.h"
#include "render/mapping/pt_driver.h"

namespace rl::bidirmap {

using Clock = std::chrono::steady_clock;
inline double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// A launch: a parallelFor over warps of 32 consecutive lanes (CpuWarp), as in mapping_cpu.cpp.
template <class K, class Tracer>
inline void launch(const K& k, uint32_t lanes, const Tracer& tracer) {
    const int64_t warps = (int64_t(lanes) + kWarpSize - 1) / kWarpSize;
    parallelFor(warps, [&](int64_t wi) {
        CpuWarp w{uint32_t(wi) * kWarpSize, lanes};
        k.run(w, tracer);
    }, 1);
}

template <class T>
inline uint64_t bytesOf(const std::vector<T>& v) {
    return uint64_t(v.size()) * sizeof(T);
}

// Record blocks; multi-kernel: kCamera = extend, kCameraRegen = connect.
enum Kernel : uint32_t { kLight, kLightRegen, kCamera, kCameraRegen, kShadow, kMerge, kPrepare, kNumKernels };

template <class Tracer>
class BidirMappingRunner {
 public:
    BidirMappingRunner(const SceneView& v, const Tracer& t, const RenderSettings& st, uint32_t maxDepth)
        : view_(v), tracer_(t), naive_(st.mapping.name == "naive-bpt"), mk_(st.mapping.name.size() > 3 &&
                                                                            st.mapping.name.substr(st.mapping.name.size() - 3) == "-mk") {
        base_ = bidirBaseParams(v, st, maxDepth);
        gridType_ = photonGridType(st.photonGrid);
        queryMode_ = st.photonQuery == "naive" ? PhotonQueryMode::Naive : PhotonQueryMode::While;
        baseRadius_ = st.radius * v.sceneRadius;
        alpha_ = st.alpha;
        n_ = uint32_t(v.camera.width) * uint32_t(v.camera.height);
        const uint64_t cap = (uint64_t(n_) + kWarpSize - 1) / kWarpSize * kWarpSize;
        pool_ = uint32_t(std::min<uint64_t>(st.mapping.poolSize ? st.mapping.poolSize : kDefaultPoolSize, cap));
        pool_ = (pool_ + kWarpSize - 1) / kWarpSize * kWarpSize;
        perPath_ = base_.maxDepth + 1;
        laneVertices_.resize(size_t(pool_) * perPath_);
        laneSplats_.resize(size_t(pool_) * perPath_);
        pathVertices_.resize(size_t(n_) * 2);
        pathSplats_.resize(size_t(n_) * 2);
        results_.resize(size_t(n_) * 3);
        if (!naive_) staged_.resize(n_);  // naive-bpt keeps its vertices in the lanes
        splats_.resize(n_);
        records_.assign(kNumKernels * kMaxSteps, LaunchRecord{});
        launches_.assign(kNumKernels, 0);
        if (base_.lvc) prepare();
        if (mk_) {
            if (base_.lvcConnections + 1 > kMaxMkShadowRays)
                throw std::invalid_argument("multi-kernel mappings: at most " + std::to_string(kMaxMkShadowRays - 1) +
                                            " cache connections per vertex");
            const uint32_t e = 1 + base_.lvcConnections;
            slotWords_.resize(size_t(pool_) * CameraSlots::kWords);
            contribWords_.resize(size_t(pool_) * ContributionSlots::words(e));
            queueWords_.resize(size_t(pool_) * e * ShadowQueue::kWords);
        }
    }

    double averageLength() const { return averageLength_; }
    std::vector<std::string> names() const {
        if (mk_) return {"light", "light:regenerate", "extend", "connect", "shadow", "merge", "prepare"};
        return {"light", "light:regenerate", "camera", "camera:regenerate", "", "", "prepare"};
    }

    // One iteration: `frame` gets the reference's per-iteration image.
    BidirIterationStats iterate(uint32_t it, std::vector<float>& frame, BidirTotals& totals) {
        BidirIterationStats is;
        VcmParams p = bidirIterationParams(base_, baseRadius_, alpha_, it);
        is.radius = p.radius;
        frame.assign(size_t(n_) * 3, 0.f);
        BidirFrame f = frameFor(p, it);
        auto t0 = Clock::now();
        // Light pass (naive-bpt: the whole iteration), again with grown buffers if the lanes appended more.
        const std::vector<LaunchRecord> saved = records_;
        for (;;) {
            std::fill(counters_, counters_ + kNumBidirCounters, 0u);
            std::fill(totals_, totals_ + kNumBidirTotals, 0ull);
            f = frameFor(p, it);
            if (naive_) {
                launch(NaiveBptKernel<Tracer>{f, rec(kLight), rec(kCamera)}, pool_, tracer_);
            } else {
                launch(PersistentPassKernel<Tracer>{f, true, rec(kLight), rec(kLightRegen)}, pool_, tracer_);
            }
            const uint32_t nv = counters_[kBidirVertexCount], ns = counters_[kBidirSplatCount];
            if (nv <= staged_.size() && ns <= splats_.size()) break;
            records_ = saved;
            if (nv > staged_.size()) staged_.resize(size_t(std::ceil(nv * 1.1)));
            if (ns > splats_.size()) splats_.resize(size_t(std::ceil(ns * 1.1)));
        }
        ++launches_[kLight];
        ++launches_[kLightRegen];
        // Splats in path order, as the reference reduces its chunks.
        for (uint32_t i = 0; i < n_; ++i)
            for (uint32_t k = 0; k < pathSplats_[2 * i]; ++k) {
                const SplatRecord& s = splats_[pathSplats_[2 * i + 1] + k];
                float* px = &frame[size_t(s.pixel) * 3];
                px[0] += s.value.x;
                px[1] += s.value.y;
                px[2] += s.value.z;
            }
        is.lightPassSeconds = since(t0);
        if (!naive_) cameraPass(p, f, is);
        for (size_t i = 0; i < frame.size(); ++i) frame[i] += results_[i];
        is.connections = totals_[kTotalConnections];
        is.merges = totals_[kTotalMerges];
        totals.dropped += totals_[kTotalDropped];
        totals.rays = totals.shadowRays = 0;
        for (uint32_t k = 0; k < kPrepare; ++k)
            for (uint32_t s = 0; s < kMaxSteps; ++s) {
                totals.rays += records_[k * kMaxSteps + s].rays;
                totals.shadowRays += records_[k * kMaxSteps + s].shadowRays;
            }
        return is;
    }

    void collect(MappingStats& ms, uint64_t frames) const {
        ms.mapping = naive_ ? "naive-bpt" : mappingName_;
        ms.kernelCount = naive_ ? 1 : mk_ ? (base_.useVM ? 5 : 4) : 2;
        ms.pathsPerFrame = n_;
        ms.poolSize = pool_;
        ms.frames = frames;
        ms.liveAfterStep = live_;  // multi-kernel: camera slots at a vertex after each extend launch
        ms.memory = {{"light vertex cache (appended)", bytesOf(staged_)},
                     {"light vertex cache (path order)", bytesOf(ordered_.cache)},
                     {"lane light vertices (local)", bytesOf(laneVertices_)},
                     {"lane splats (local)", bytesOf(laneSplats_)},
                     {"splats", bytesOf(splats_)},
                     {"per-path counts and offsets", bytesOf(pathVertices_) + bytesOf(pathSplats_) + bytesOf(ordered_.pathStart)},
                     {"photon positions", bytesOf(ordered_.positions) + bytesOf(ordered_.arrival)},
                     {"photon grid", grid_.stats().bytes},
                     {"camera path state (SoA)", bytesOf(slotWords_)},
                     {"connection contributions", bytesOf(contribWords_)},
                     {"shadow rays", bytesOf(queueWords_)},
                     {"camera results", bytesOf(results_)},
                     {"film (double)", uint64_t(n_) * 3 * 8}};
        std::erase_if(ms.memory, [](const auto& m) { return m.second == 0; });
        ms.memoryBytes = 0;
        for (const auto& m : ms.memory) ms.memoryBytes += m.second;
        std::vector<std::string> n = names();
        std::vector<uint64_t> l = launches_;
        if (naive_) {  // one kernel: its two loops, no separate launches
            n = {"bpt:light", "bpt:camera"};
            std::vector<LaunchRecord> r(records_.begin(), records_.begin() + kMaxSteps);
            r.insert(r.end(), records_.begin() + kCamera * kMaxSteps, records_.begin() + (kCamera + 1) * kMaxSteps);
            collectMappingStats(n, {launches_[kLight], launches_[kLight]}, r, ms);
            return;
        }
        // The kernels this mapping has: no preparation without a cache, no merge kernel without merging.
        std::vector<std::string> kn;
        std::vector<uint64_t> kl;
        std::vector<LaunchRecord> kr;
        for (uint32_t k = 0; k < kNumKernels; ++k) {
            if (n[k].empty() || (k == kPrepare && !base_.lvc) || (k == kMerge && !base_.useVM)) continue;
            kn.push_back(n[k]);
            kl.push_back(l[k]);
            kr.insert(kr.end(), records_.begin() + k * kMaxSteps, records_.begin() + (k + 1) * kMaxSteps);
        }
        collectMappingStats(kn, kl, kr, ms);
    }
    std::string mappingName_;

 private:
    LaunchRecord* rec(uint32_t k, uint32_t step = 0) {
        return records_.data() + k * kMaxSteps + std::min(step, kMaxSteps - 1);
    }

    BidirFrame frameFor(const VcmParams& p, uint32_t it) {
        BidirFrame f;
        f.scene = view_;
        f.p = p;
        f.iteration = it;
        f.numPaths = n_;
        f.perPath = perPath_;
        f.laneVertices = laneVertices_.data();
        f.laneSplats = laneSplats_.data();
        f.vertices = staged_.data();
        f.splats = splats_.data();
        f.vertexCapacity = uint32_t(staged_.size());
        f.splatCapacity = uint32_t(splats_.size());
        f.pathVertices = pathVertices_.data();
        f.pathSplats = pathSplats_.data();
        f.counters = counters_;
        f.totals = totals_;
        f.results = results_.data();
        return f;
    }

    // Thesis Algorithm LVC-BPT, preparation: a kernel over 10,000 light paths counting their vertices.
    void prepare() {
        BidirFrame f = frameFor(bidirIterationParams(base_, baseRadius_, alpha_, 0), 0);
        f.numPaths = kLvcPreparationPaths;
        std::fill(totals_, totals_ + kNumBidirTotals, 0ull);
        launch(PreparationKernel<Tracer>{f, rec(kPrepare)}, kLvcPreparationPaths, tracer_);
        ++launches_[kPrepare];
        averageLength_ = double(totals_[kTotalPrepared]) / kLvcPreparationPaths;
        capacity_ = std::max<uint64_t>(1, uint64_t(std::ceil(double(n_) * averageLength_ * 1.1)));
        base_.lvcConnections = std::max(1u, uint32_t(std::ceil(averageLength_)));
        staged_.resize(size_t(capacity_));
    }

    // Cache compaction in path order (capacity-limited for the light vertex cache), the photon search, the camera pass.
    void cameraPass(VcmParams& p, BidirFrame& f, BidirIterationStats& is) {
        auto t0 = Clock::now();
        const uint64_t stored =
            buildPathOrderedCache(staged_.data(), pathVertices_.data(), n_, counters_[kBidirVertexCount], capacity_, p,
                                  f.iteration, gridType_, queryMode_, grid_, ordered_, is);
        is.buildSeconds = since(t0);

        t0 = Clock::now();
        if (p.lvc) p.lvcScale = stored ? float(stored) / (float(p.lvcConnections) * p.numLightPaths) : 0.f;
        f.p = p;
        f.lv = LightVertexSet{ordered_.cache.data(), ordered_.positions.data(), ordered_.pathStart.data(),
                              uint32_t(stored)};
        if (p.useVM) f.gv = grid_.view();
        counters_[kBidirQueueHead] = 0;
        if (mk_) {
            multiKernelCameraPass(f);
        } else {
            launch(PersistentPassKernel<Tracer>{f, false, rec(kCamera), rec(kCameraRegen)}, pool_, tracer_);
            ++launches_[kCamera];
            ++launches_[kCameraRegen];
        }
        is.cameraPassSeconds = since(t0);
    }

    // LVC-BPTmk / VCMmk (bidir_mk.h): extend, connect, shadow (, merge), one launch each per step, until the
    // pixel queue is drained and no slot is left at a vertex.
    void multiKernelCameraPass(const BidirFrame& f) {
        const uint32_t e = 1 + f.p.lvcConnections;
        std::fill(slotWords_.begin(), slotWords_.end(), kNoPath);
        MkFrame m{f, CameraSlots{{slotWords_.data(), pool_}}, ContributionSlots{{contribWords_.data(), pool_}, e},
                  ShadowQueue{{queueWords_.data(), pool_ * e}}};
        for (uint32_t step = 0;; ++step) {
            counters_[kMkLive] = counters_[kMkShadowCount] = 0;
            const bool regenerate = counters_[kBidirQueueHead] < n_;
            launch(MkExtendKernel<Tracer>{m, regenerate, rec(kCamera, step)}, pool_, tracer_);
            ++launches_[kCamera];
            if (live_.size() <= step) live_.resize(step + 1, 0.0);
            live_[step] += counters_[kMkLive];
            if (counters_[kMkLive] == 0) {
                if (counters_[kBidirQueueHead] >= n_) break;
                continue;
            }
            launch(MkConnectKernel<Tracer>{m, rec(kCameraRegen, step)}, pool_, tracer_);
            ++launches_[kCameraRegen];
            if (const uint32_t sc = counters_[kMkShadowCount]) {
                launch(MkShadowKernel<Tracer>{m, sc, rec(kShadow, step)}, sc, tracer_);
                ++launches_[kShadow];
            }
            if (f.p.useVM) {
                launch(MkMergeKernel<Tracer>{m, rec(kMerge, step)}, pool_, tracer_);
                ++launches_[kMerge];
            }
        }
    }

    SceneView view_;
    Tracer tracer_;
    bool naive_, mk_;
    VcmParams base_;
    float baseRadius_ = 0.f, alpha_ = 0.75f;
    uint32_t n_ = 0, pool_ = 0, perPath_ = 0;
    uint64_t capacity_ = 0;  // 0: unlimited
    double averageLength_ = 0.0;
    PhotonGridType gridType_ = PhotonGridType::Full;
    PhotonQueryMode queryMode_ = PhotonQueryMode::While;
    std::vector<LightVertex> laneVertices_, staged_;
    PathOrderedCache ordered_;
    std::vector<SplatRecord> laneSplats_, splats_;
    std::vector<uint32_t> pathVertices_, pathSplats_;
    std::vector<uint32_t> slotWords_, contribWords_, queueWords_;  // multi-kernel camera pass
    std::vector<float> results_;
    uint32_t counters_[kNumMkCounters] = {};
    unsigned long long totals_[kNumBidirTotals] = {};
    PhotonSearch grid_;
    std::vector<LaunchRecord> records_;
    std::vector<uint64_t> launches_;
    std::vector<double> live_;
};

}  // namespace rl::bidirmap
