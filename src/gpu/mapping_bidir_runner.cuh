// The host side of the bidirectional mappings on the CUDA back end: the schedule of the CPU's
// BidirMappingRunner (render/mapping/bidir_cpu_runner.h) step by step, the same kernels and launches,
// over device memory (DeviceBuffer, every call checked). Between the light and the camera pass the
// appended light vertices and splats are downloaded, put into path order and the photon search is
// built on the host (the CPU's code: the same cache, grid and film order), then the cache and the
// search arrays are uploaded (docs/gpu.md). Queue lengths are read back per launch, as on the CPU.
#pragma once

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "gpu/device_buffer.h"
#include "gpu/mapping_backend.cuh"
#include "render/bidir/bidir_renderer.h"
#include "render/mapping/bidir_cache.h"
#include "render/mapping/bidir_mk.h"
#include "render/mapping/pt_driver.h"
#include "render/photon/photon_search.h"

namespace rl::bidirgpu {

using Clock = std::chrono::steady_clock;
inline double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// As bidirmap::Kernel (record blocks; multi-kernel: kCamera = extend, kCameraRegen = connect).
enum Kernel : uint32_t { kLight, kLightRegen, kCamera, kCameraRegen, kShadow, kMerge, kPrepare, kNumKernels };

// A device array whose capacity only grows (contents are not kept when it grows).
template <class T>
T* upload(DeviceBuffer<T>& d, const T* host, size_t n) {
    if (n > d.size()) d.allocate(n);
    if (n) RL_CUDA_CHECK(cudaMemcpy(d.data(), host, n * sizeof(T), cudaMemcpyHostToDevice));
    return n ? d.data() : nullptr;
}
template <class T>
void download(const DeviceBuffer<T>& d, std::vector<T>& host, size_t n) {
    host.resize(n);
    d.download(host.data(), n);
}

class GpuBidirRunner {
 public:
    GpuBidirRunner(GpuMappingBackend& b, const SceneView& host, const SceneView& device, const BvhTracer& t,
                   const RenderSettings& st, uint32_t maxDepth)
        : backend_(b), view_(device), tracer_(t), name_(st.mapping.name), naive_(name_ == "naive-bpt"),
          mk_(name_.size() > 3 && name_.substr(name_.size() - 3) == "-mk") {
        base_ = bidirBaseParams(host, st, maxDepth);
        gridType_ = photonGridType(st.photonGrid);
        queryMode_ = st.photonQuery == "naive" ? PhotonQueryMode::Naive : PhotonQueryMode::While;
        baseRadius_ = st.radius * host.sceneRadius;
        alpha_ = st.alpha;
        n_ = uint32_t(host.camera.width) * uint32_t(host.camera.height);
        const uint64_t cap = (uint64_t(n_) + kWarpSize - 1) / kWarpSize * kWarpSize;
        pool_ = uint32_t(std::min<uint64_t>(st.mapping.poolSize ? st.mapping.poolSize : kDefaultPoolSize, cap));
        pool_ = (pool_ + kWarpSize - 1) / kWarpSize * kWarpSize;
        perPath_ = base_.maxDepth + 1;
        laneVertices_.allocate(size_t(pool_) * perPath_);
        laneSplats_.allocate(size_t(pool_) * perPath_);
        pathVertices_.allocate(size_t(n_) * 2);
        pathSplats_.allocate(size_t(n_) * 2);
        results_.allocate(size_t(n_) * 3);
        pathVertices_.zero();  // defined contents (every path rewrites its entries each iteration)
        pathSplats_.zero();
        results_.zero();
        if (!naive_) staged_.allocate(n_);
        splats_.allocate(n_);
        counters_.allocate(kNumMkCounters);
        totals_.allocate(kNumBidirTotals);
        records_.allocate(kNumKernels * kMaxSteps);
        records_.zero();
        launches_.assign(kNumKernels, 0);
        pathStart_.allocate(size_t(n_) + 1);
        if (base_.lvc) prepare();
        if (mk_) {
            if (base_.lvcConnections + 1 > kMaxMkShadowRays)
                throw std::invalid_argument("multi-kernel mappings: at most " + std::to_string(kMaxMkShadowRays - 1) +
                                            " cache connections per vertex");
            const uint32_t e = 1 + base_.lvcConnections;
            slotWords_.allocate(size_t(pool_) * CameraSlots::kWords);
            contribWords_.allocate(size_t(pool_) * ContributionSlots::words(e));
            queueWords_.allocate(size_t(pool_) * e * ShadowQueue::kWords);
        }
    }

    double averageLength() const { return averageLength_; }

    // One iteration, as BidirMappingRunner::iterate: `frame` gets the reference's per-iteration image.
    BidirIterationStats iterate(uint32_t it, std::vector<float>& frame, BidirTotals& totals) {
        BidirIterationStats is;
        VcmParams p = bidirIterationParams(base_, baseRadius_, alpha_, it);
        is.radius = p.radius;
        frame.assign(size_t(n_) * 3, 0.f);
        BidirFrame f;
        auto t0 = Clock::now();
        const std::vector<LaunchRecord> saved = records_.download();
        for (;;) {  // again with grown buffers if the lanes appended more than they hold
            counters_.zero();
            totals_.zero();
            f = frameFor(p, it);
            if (naive_)
                launch(NaiveBptKernel<BvhTracer>{f, rec(kLight), rec(kCamera)}, pool_);
            else
                launch(PersistentPassKernel<BvhTracer>{f, true, rec(kLight), rec(kLightRegen)}, pool_);
            readCounters();
            const uint32_t nv = hc_[kBidirVertexCount], ns = hc_[kBidirSplatCount];
            if (nv <= staged_.size() && ns <= splats_.size()) break;
            records_.upload(saved);
            if (nv > staged_.size()) staged_.allocate(size_t(std::ceil(nv * 1.1)));
            if (ns > splats_.size()) splats_.allocate(size_t(std::ceil(ns * 1.1)));
        }
        ++launches_[kLight];
        ++launches_[kLightRegen];
        // Splats in path order, as the reference reduces its chunks.
        download(pathSplats_, hPathSplats_, size_t(n_) * 2);
        download(splats_, hSplats_, hc_[kBidirSplatCount]);
        for (uint32_t i = 0; i < n_; ++i)
            for (uint32_t k = 0; k < hPathSplats_[2 * i]; ++k) {
                const SplatRecord& s = hSplats_[hPathSplats_[2 * i + 1] + k];
                float* px = &frame[size_t(s.pixel) * 3];
                px[0] += s.value.x;
                px[1] += s.value.y;
                px[2] += s.value.z;
            }
        is.lightPassSeconds = since(t0);
        if (!naive_) cameraPass(p, f, is);
        download(results_, hResults_, size_t(n_) * 3);
        for (size_t i = 0; i < frame.size(); ++i) frame[i] += hResults_[i];
        unsigned long long tot[kNumBidirTotals];
        totals_.download(tot, kNumBidirTotals);
        is.connections = tot[kTotalConnections];
        is.merges = tot[kTotalMerges];
        totals.dropped += tot[kTotalDropped];
        return is;
    }

    // Closest-hit and shadow rays of all launches so far (the records of the rendering kernels).
    void rays(uint64_t& rays, uint64_t& shadowRays) const {
        const std::vector<LaunchRecord> r = records_.download();
        rays = shadowRays = 0;
        for (uint32_t k = 0; k < kPrepare; ++k)
            for (uint32_t s = 0; s < kMaxSteps; ++s) {
                rays += r[k * kMaxSteps + s].rays;
                shadowRays += r[k * kMaxSteps + s].shadowRays;
            }
    }

    // BidirMappingRunner::collect with the device buffers' sizes.
    void collect(MappingStats& ms, uint64_t frames) const {
        ms.mapping = name_;
        ms.kernelCount = naive_ ? 1 : mk_ ? (base_.useVM ? 5 : 4) : 2;
        ms.pathsPerFrame = n_;
        ms.poolSize = pool_;
        ms.frames = frames;
        ms.liveAfterStep = live_;
        uint64_t grid = 0;
        for (const DeviceBuffer<unsigned char>& g : gridArrays_) grid += g.bytes();
        ms.memory = {{"light vertex cache (appended)", staged_.bytes()},
                     {"light vertex cache (path order)", cache_.bytes()},
                     {"lane light vertices (local)", laneVertices_.bytes()},
                     {"lane splats (local)", laneSplats_.bytes()},
                     {"splats", splats_.bytes()},
                     {"per-path counts and offsets",
                      pathVertices_.bytes() + pathSplats_.bytes() + (naive_ ? 0 : pathStart_.bytes())},
                     {"photon positions", positions_.bytes()},
                     {"photon grid", grid},
                     {"camera path state (SoA)", slotWords_.bytes()},
                     {"connection contributions", contribWords_.bytes()},
                     {"shadow rays", queueWords_.bytes()},
                     {"camera results", results_.bytes()},
                     {"film (double, host)", uint64_t(n_) * 3 * 8}};
        std::erase_if(ms.memory, [](const auto& m) { return m.second == 0; });
        ms.memoryBytes = 0;
        for (const auto& m : ms.memory) ms.memoryBytes += m.second;
        const std::vector<LaunchRecord> records = records_.download();
        if (naive_) {  // one kernel: its two loops, no separate launches
            std::vector<LaunchRecord> r(records.begin(), records.begin() + kMaxSteps);
            r.insert(r.end(), records.begin() + kCamera * kMaxSteps, records.begin() + (kCamera + 1) * kMaxSteps);
            collectMappingStats({"bpt:light", "bpt:camera"}, {launches_[kLight], launches_[kLight]}, r, ms);
            return;
        }
        const std::vector<std::string> n =
            mk_ ? std::vector<std::string>{"light", "light:regenerate", "extend", "connect", "shadow", "merge",
                                           "prepare"}
                : std::vector<std::string>{"light", "light:regenerate", "camera", "camera:regenerate", "", "",
                                           "prepare"};
        std::vector<std::string> kn;
        std::vector<uint64_t> kl;
        std::vector<LaunchRecord> kr;
        for (uint32_t k = 0; k < kNumKernels; ++k) {
            if (n[k].empty() || (k == kPrepare && !base_.lvc) || (k == kMerge && !base_.useVM)) continue;
            kn.push_back(n[k]);
            kl.push_back(launches_[k]);
            kr.insert(kr.end(), records.begin() + k * kMaxSteps, records.begin() + (k + 1) * kMaxSteps);
        }
        collectMappingStats(kn, kl, kr, ms);
    }

 private:
    LaunchRecord* rec(uint32_t k, uint32_t step = 0) {
        return records_.data() + k * kMaxSteps + std::min(step, kMaxSteps - 1);
    }
    template <class K>
    void launch(const K& k, uint32_t lanes) {
        backend_.launch(k, lanes, tracer_);
    }
    void readCounters() { counters_.download(hc_, kNumMkCounters); }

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
        f.counters = counters_.data();
        f.totals = totals_.data();
        f.results = results_.data();
        return f;
    }

    // Thesis Algorithm LVC-BPT, preparation: a kernel over 10,000 light paths counting their vertices.
    void prepare() {
        BidirFrame f = frameFor(bidirIterationParams(base_, baseRadius_, alpha_, 0), 0);
        f.numPaths = kLvcPreparationPaths;
        totals_.zero();
        launch(PreparationKernel<BvhTracer>{f, rec(kPrepare)}, kLvcPreparationPaths);
        ++launches_[kPrepare];
        unsigned long long tot[kNumBidirTotals];
        totals_.download(tot, kNumBidirTotals);
        averageLength_ = double(tot[kTotalPrepared]) / kLvcPreparationPaths;
        capacity_ = std::max<uint64_t>(1, uint64_t(std::ceil(double(n_) * averageLength_ * 1.1)));
        base_.lvcConnections = std::max(1u, uint32_t(std::ceil(averageLength_)));
        staged_.allocate(size_t(capacity_));
    }

    // The cache in path order and the photon search, built on the host from the downloaded light pass
    // (BidirMappingRunner::cameraPass's code), uploaded; then the camera pass.
    void cameraPass(VcmParams& p, BidirFrame& f, BidirIterationStats& is) {
        auto t0 = Clock::now();
        const uint64_t produced = hc_[kBidirVertexCount];
        download(pathVertices_, hPathVertices_, size_t(n_) * 2);
        download(staged_, hStaged_, produced);
        const uint64_t stored = bidirmap::buildPathOrderedCache(hStaged_.data(), hPathVertices_.data(), n_, produced,
                                                                capacity_, p, f.iteration, gridType_, queryMode_,
                                                                grid_, ordered_, is);
        const LightVertex* cache = upload(cache_, ordered_.cache.data(), stored);
        const Vec3* positions = upload(positions_, ordered_.positions.data(), stored);
        const uint32_t* pathStart = upload(pathStart_, ordered_.pathStart.data(), ordered_.pathStart.size());
        if (p.useVM) {
            size_t slot = 0;  // the search's arrays, each into a device buffer of its own
            f.gv = grid_.view().relocated([&](const auto* host, size_t count) {
                using T = std::remove_cv_t<std::remove_pointer_t<decltype(host)>>;
                DeviceBuffer<unsigned char>& d = gridArrays_.at(slot++);
                const size_t bytes = count * sizeof(T);
                if (bytes > d.size()) d.allocate(bytes);
                RL_CUDA_CHECK(cudaMemcpy(d.data(), host, bytes, cudaMemcpyHostToDevice));
                return reinterpret_cast<const T*>(d.data());
            });
        }
        is.buildSeconds = since(t0);

        t0 = Clock::now();
        if (p.lvc) p.lvcScale = stored ? float(stored) / (float(p.lvcConnections) * p.numLightPaths) : 0.f;
        f.p = p;
        f.lv = LightVertexSet{cache, positions, pathStart, uint32_t(stored)};
        backend_.write(counters_.data() + kBidirQueueHead, 0);
        hc_[kBidirQueueHead] = 0;
        if (mk_) {
            multiKernelCameraPass(f);
        } else {
            launch(PersistentPassKernel<BvhTracer>{f, false, rec(kCamera), rec(kCameraRegen)}, pool_);
            ++launches_[kCamera];
            ++launches_[kCameraRegen];
        }
        is.cameraPassSeconds = since(t0);
    }

    // LVC-BPTmk / VCMmk: extend, connect, shadow (, merge) per step until the pixel queue is drained and
    // no slot is left at a vertex; the host reads the queue lengths after each launch that sets them.
    void multiKernelCameraPass(const BidirFrame& f) {
        const uint32_t e = 1 + f.p.lvcConnections;
        RL_CUDA_CHECK(cudaMemset(slotWords_.data(), 0xff, slotWords_.bytes()));  // kNoPath
        MkFrame m{f, CameraSlots{{slotWords_.data(), pool_}}, ContributionSlots{{contribWords_.data(), pool_}, e},
                  ShadowQueue{{queueWords_.data(), pool_ * e}}};
        const uint32_t zero[2] = {0, 0};
        for (uint32_t step = 0;; ++step) {
            RL_CUDA_CHECK(cudaMemcpy(counters_.data() + kMkLive, zero, sizeof zero, cudaMemcpyHostToDevice));
            const bool regenerate = hc_[kBidirQueueHead] < n_;
            launch(MkExtendKernel<BvhTracer>{m, regenerate, rec(kCamera, step)}, pool_);
            ++launches_[kCamera];
            readCounters();
            if (live_.size() <= step) live_.resize(step + 1, 0.0);
            live_[step] += hc_[kMkLive];
            if (hc_[kMkLive] == 0) {
                if (hc_[kBidirQueueHead] >= n_) break;
                continue;
            }
            launch(MkConnectKernel<BvhTracer>{m, rec(kCameraRegen, step)}, pool_);
            ++launches_[kCameraRegen];
            readCounters();
            if (const uint32_t sc = hc_[kMkShadowCount]) {
                launch(MkShadowKernel<BvhTracer>{m, sc, rec(kShadow, step)}, sc);
                ++launches_[kShadow];
            }
            if (f.p.useVM) {
                launch(MkMergeKernel<BvhTracer>{m, rec(kMerge, step)}, pool_);
                ++launches_[kMerge];
            }
        }
    }

    GpuMappingBackend& backend_;
    SceneView view_;  // device pointers
    BvhTracer tracer_;
    std::string name_;
    bool naive_, mk_;
    VcmParams base_;
    float baseRadius_ = 0.f, alpha_ = 0.75f;
    uint32_t n_ = 0, pool_ = 0, perPath_ = 0;
    uint64_t capacity_ = 0;  // 0: unlimited
    double averageLength_ = 0.0;
    PhotonGridType gridType_ = PhotonGridType::Full;
    PhotonQueryMode queryMode_ = PhotonQueryMode::While;
    // Device memory.
    DeviceBuffer<LightVertex> laneVertices_, staged_, cache_;
    DeviceBuffer<SplatRecord> laneSplats_, splats_;
    DeviceBuffer<uint32_t> pathVertices_, pathSplats_, pathStart_;
    DeviceBuffer<uint32_t> slotWords_, contribWords_, queueWords_;  // multi-kernel camera pass
    DeviceBuffer<Vec3> positions_;
    DeviceBuffer<float> results_;
    DeviceBuffer<uint32_t> counters_;
    DeviceBuffer<unsigned long long> totals_;
    DeviceBuffer<LaunchRecord> records_;
    std::array<DeviceBuffer<unsigned char>, 5> gridArrays_;  // PhotonSearchView::relocated's arrays
    // Host copies and the host-built photon search.
    uint32_t hc_[kNumMkCounters] = {};
    std::vector<LightVertex> hStaged_;
    bidirmap::PathOrderedCache ordered_;
    std::vector<SplatRecord> hSplats_;
    std::vector<uint32_t> hPathVertices_, hPathSplats_;
    std::vector<float> hResults_;
    PhotonSearch grid_;
    std::vector<uint64_t> launches_;
    std::vector<double> live_;
};

}  // namespace rl::bidirgpu
