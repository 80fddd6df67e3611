// The host side of the bidirectional mappings, written once over the back end
// B (CpuMappingBackend, GpuMappingBackend). Per frame (= one iteration of the
// reference, bidir/bidir_integrator.cpp): the light pass as one launch of
// persistent lanes (filling a stochastic photon grid as they store vertices);
// the splats added in path order on the host; the cache put into path order and
// the full grid built by back-end kernels (bidir_cache.h; the kd-tree on the
// host); the camera pass as one launch (single kernel, bidir_sk.h) or as a
// loop of extend / connect / shadow / merge launches (multi-kernel,
// bidir_mk.h); naive-bpt is one launch doing both passes. The film adds what the reference adds, in its order.
// On the CPU the host views are the arrays themselves; on a GPU they are
// downloads and uploads (docs/gpu.md). Queue lengths are read back per launch.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "render/bidir/bidir_params.h"
#include "render/integrator.h"
#include "render/mapping/bidir/bidir_cache.h"
#include "render/mapping/bidir/bidir_mk.h"
#include "render/mapping/pt/pt_runner.h"

namespace rl::bidirmap {

using Clock = std::chrono::steady_clock;
inline double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Record blocks; multi-kernel: kCamera = extend, kCameraRegen = connect.
enum Kernel : uint32_t { kLight, kLightRegen, kCamera, kCameraRegen, kShadow, kMerge, kPrepare, kNumKernels };

template <class T>
inline uint64_t bytesOf(const std::vector<T>& v) {
    return uint64_t(v.size()) * sizeof(T);
}

// A frame of these mappings is one iteration: width x height light and camera paths.
inline void checkBidirFrame(const SceneView& view, const MappingConfig& m) {
    const uint64_t pixels = uint64_t(view.camera.width) * uint64_t(view.camera.height);
    if (m.pathsPerFrame && m.pathsPerFrame != pixels)
        throw std::invalid_argument(std::string("--paths-per-frame: a frame of ") + nameOf(m.id) +
                                    " is one iteration, width x height = " + std::to_string(pixels) + " paths");
}

template <class B, class Tracer>
class BidirMappingRunner {
    template <class T>
    using Buffer = typename B::template Buffer<T>;

 public:
    // view: the scene as the kernels see it (device pointers on a GPU).
    BidirMappingRunner(B& backend, const SceneView& view, const Tracer& t, const RenderSettings& st, uint32_t maxDepth)
        : b_(backend),
          view_(view),
          tracer_(t),
          mapping_(st.mapping.id),
          naive_(mapping_ == Mapping::NaiveBpt),
          mk_(mapping_ == Mapping::LvcBptMk || mapping_ == Mapping::VcmMk) {
        base_ = bidirBaseParams(view, st, maxDepth);
        gridType_ = st.photonGrid;
        queryMode_ = st.photonQuery;
        baseRadius_ = st.radius * view.sceneRadius;
        alpha_ = st.alpha;
        n_ = uint32_t(view.camera.width) * uint32_t(view.camera.height);
        perPath_ = base_.maxDepth + 1;
        // Each lane keeps one light path's vertices and splats: perPath of each.
        pool_ = lanePool(st.mapping, n_, double(perPath_) * double(sizeof(LightVertex) + sizeof(SplatRecord)),
                         "light-path vertices and splats at --max-depth " + std::to_string(base_.maxDepth),
                         b_.template residentLanes<CameraPassKernel<Tracer>>(kDefaultPoolSize));
        laneVertices_.allocate(size_t(pool_) * perPath_);
        laneSplats_.allocate(size_t(pool_) * perPath_);
        pathVertices_.allocate(size_t(n_) * 2);
        pathSplats_.allocate(size_t(n_) * 2);
        results_.allocate(size_t(n_) * 3);
        pathVertices_.zero();  // defined contents (every path rewrites its entries each iteration)
        pathSplats_.zero();
        results_.zero();
        if (!naive_) staged_.allocate(n_);  // naive-bpt keeps its vertices in the lanes
        splats_.allocate(n_);
        counters_.allocate(kNumMkCounters);
        totals_.allocate(kNumBidirTotals);
        records_.allocate(kNumKernels * kMaxSteps);
        records_.zero();
        launches_.assign(kNumKernels, 0);
        if (base_.lvc) prepare();
        if (base_.useVM && isStochastic(gridType_)) {  // filled by the light pass (photon/stochastic_grid.h)
            checkPhotonKeys(n_, perPath_);
            photonCells_.allocate(stochasticTableSize(n_));
        }
        if (mk_) {
            if (base_.lvcConnections + 1 > kMaxMkShadowRays)
                throw std::invalid_argument("multi-kernel mappings: at most " + std::to_string(kMaxMkShadowRays - 1) +
                                            " cache connections per vertex");
            const uint32_t e = 1 + base_.lvcConnections;
            slotWords_.allocate(2 * size_t(pool_) * CameraSlots::kWords);  // threadsIn, threadsOut
            contribWords_.allocate(size_t(pool_) * ContributionSlots::words(e));
            queueWords_.allocate(size_t(pool_) * e * ShadowQueue::kWords);
        }
    }

    double averageLength() const { return averageLength_; }
    // The light vertex cache capacity (0: unlimited), which an overflow grows for later iterations.
    uint64_t cacheCapacity() const { return capacity_; }
    void setCacheCapacity(uint64_t c) { capacity_ = c; }

    // One iteration: `frame` gets the reference's per-iteration image.
    BidirIterationStats iterate(uint32_t it, std::vector<float>& frame, BidirTotals& totals) {
        BidirIterationStats is;
        VcmParams p = bidirIterationParams(base_, baseRadius_, alpha_, it);
        is.radius = p.radius;
        frame.assign(size_t(n_) * 3, 0.f);
        BidirFrame f;
        auto t0 = Clock::now();
        // Light pass (naive-bpt: the whole iteration), again with grown buffers if the lanes appended more.
        const std::vector<LaunchRecord> saved = records_.download();
        for (;;) {
            counters_.zero();
            totals_.zero();
            f = frameFor(p, it);
            if (!photonCells_.empty()) {  // stochastic grid: emptied, then filled as the light lanes store vertices
                photonCells_.zero();
                f.photonGrid =
                    stochasticGridWriter(photonCells_.data(), uint32_t(photonCells_.size()), p.radius,
                                         gridType_ == PhotonGridType::StochasticRectified, p.seed, it, perPath_);
            }
            if (naive_)
                b_.launch(NaiveBptKernel<Tracer>{f, rec(kLight), rec(kCamera)}, pool_, tracer_);
            else
                b_.launch(LightPassKernel<Tracer>{f, rec(kLight), rec(kLightRegen)}, pool_, tracer_);
            readCounters();
            const uint32_t nv = hc_[kBidirVertexCount], ns = hc_[kBidirSplatCount];
            if (nv <= staged_.size() && ns <= splats_.size()) break;
            records_.upload(saved);
            if (nv > staged_.size()) staged_.allocate(size_t(std::ceil(nv * kCacheHeadroom)));
            if (ns > splats_.size()) splats_.allocate(size_t(std::ceil(ns * kCacheHeadroom)));
        }
        ++launches_[kLight];
        ++launches_[kLightRegen];
        // Splats in path order, as the reference reduces its chunks.
        const uint32_t* pathSplats = b_.hostView(pathSplats_, size_t(n_) * 2, hPathSplats_);
        const SplatRecord* splats = b_.hostView(splats_, hc_[kBidirSplatCount], hSplats_);
        for (uint32_t i = 0; i < n_; ++i)
            for (uint32_t k = 0; k < pathSplats[2 * i]; ++k) {
                const SplatRecord& s = splats[pathSplats[2 * i + 1] + k];
                float* px = &frame[size_t(s.pixel) * 3];
                px[0] += s.value.x;
                px[1] += s.value.y;
                px[2] += s.value.z;
            }
        is.lightPassSeconds = since(t0);
        if (!naive_) cameraPass(p, f, is);
        const float* results = b_.hostView(results_, size_t(n_) * 3, hResults_);
        for (size_t i = 0; i < frame.size(); ++i) frame[i] += results[i];
        unsigned long long tot[kNumBidirTotals];
        totals_.download(tot, kNumBidirTotals);
        is.connections = tot[kTotalConnections];
        is.merges = tot[kTotalMerges];
        totals.dropped += tot[kTotalDropped];
        // Closest-hit and shadow rays of all launches so far (the records of the rendering kernels).
        const LaunchRecord* r = b_.hostView(records_, records_.size(), hRecords_);
        totals.rays = totals.shadowRays = 0;
        for (uint32_t k = 0; k < kPrepare; ++k)
            for (uint32_t s = 0; s < kMaxSteps; ++s) {
                totals.rays += r[k * kMaxSteps + s].rays;
                totals.shadowRays += r[k * kMaxSteps + s].shadowRays;
            }
        return is;
    }

    void collect(MappingStats& ms, uint64_t frames) const {
        ms.mapping = nameOf(mapping_);
        ms.kernelCount = naive_ ? 1 : mk_ ? (base_.useVM ? 5 : 4) : 2;
        ms.pathsPerFrame = n_;
        ms.poolSize = pool_;
        ms.frames = frames;
        ms.liveAfterStep = live_;  // multi-kernel: camera slots at a vertex after each extend launch
        // The host build's arrays (kd-tree) and the back-end build's (otherwise, bidir_cache.h).
        const uint64_t pathOrder = bytesOf(ordered_.cache) + resident_.cache.bytes(),
                       photons = bytesOf(ordered_.positions) + resident_.positions.bytes(),
                       starts = bytesOf(ordered_.pathStart) + resident_.pathStart.bytes(),
                       grid = grid_.stats().bytes + photonCells_.bytes() + resident_.grid.cellEnds.bytes() +
                              resident_.grid.indices.bytes();
        ms.memory = {{"light vertex cache (appended)", staged_.bytes()},
                     {"light vertex cache (path order)", pathOrder},
                     {"lane light vertices (local)", laneVertices_.bytes()},
                     {"lane splats (local)", laneSplats_.bytes()},
                     {"splats", splats_.bytes()},
                     {"per-path counts and offsets", pathVertices_.bytes() + pathSplats_.bytes() + starts},
                     {"photon positions", photons},
                     {"photon grid", grid},
                     {"camera path state (SoA)", slotWords_.bytes()},
                     {"connection contributions", contribWords_.bytes()},
                     {"shadow rays", queueWords_.bytes()},
                     {"camera results", results_.bytes()},
                     {"film (double)", uint64_t(n_) * 3 * 8}};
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
            mk_ ? std::vector<std::string>{"light", "light:regenerate", "extend", "connect", "shadow",
                                           "merge", "prepare"}
                : std::vector<std::string>{"light", "light:regenerate", "camera", "camera:regenerate", "",
                                           "",      "prepare"};
        // The kernels this mapping has: no preparation without a cache, no merge kernel without merging.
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
        b_.launch(PreparationKernel<Tracer>{f, rec(kPrepare)}, kLvcPreparationPaths, tracer_);
        ++launches_[kPrepare];
        unsigned long long tot[kNumBidirTotals];
        totals_.download(tot, kNumBidirTotals);
        averageLength_ = double(tot[kTotalPrepared]) / kLvcPreparationPaths;
        capacity_ = lightCacheCapacity(double(n_) * averageLength_, sizeof(LightVertex));
        base_.lvcConnections = std::max(1u, uint32_t(std::ceil(averageLength_)));
        staged_.allocate(size_t(capacity_));
    }

    // The cache in path order and the photon search, built on the host from the light pass; then the camera pass.
    void cameraPass(VcmParams& p, BidirFrame& f, BidirIterationStats& is) {
        auto t0 = Clock::now();
        const uint64_t produced = hc_[kBidirVertexCount];
        const PhotonSearchChoice choice{gridType_, queryMode_, uint32_t(photonCells_.size())};
        uint64_t stored = 0;
        const LightVertex* cache = nullptr;
        const Vec3* positions = nullptr;
        const uint32_t* pathStart = nullptr;
        if (!p.useVM || gridType_ != PhotonGridType::KdTree) {  // kernels where the light pass left its output
            stored = resident_.build(b_, tracer_, staged_.data(), pathVertices_.data(), n_, produced, capacity_, p,
                                     choice, is);
            cache = resident_.cache.data();
            positions = resident_.positions.data();
            pathStart = resident_.pathStart.data();
            if (p.useVM) f.gv = {gridType_, queryMode_, resident_.fullGrid, {}};
        } else {  // the kd-tree is built on the host (docs/gpu.md)
            const uint32_t* pathVertices = b_.hostView(pathVertices_, size_t(n_) * 2, hPathVertices_);
            const LightVertex* staged = b_.hostView(staged_, produced, hStaged_);
            stored = ordered_.build({staged, pathVertices, n_, produced, f.iteration}, capacity_, p, choice, grid_, is);
            cache = b_.deviceView(cache_, ordered_.cache.data(), stored);
            positions = b_.deviceView(positions_, ordered_.positions.data(), stored);
            pathStart = b_.deviceView(pathStart_, ordered_.pathStart.data(), ordered_.pathStart.size());
            f.gv = b_.deviceView(grid_);
        }
        if (p.useVM && f.photonGrid.active())  // filled by the light pass
            f.gv = {gridType_, queryMode_, stochasticGridView(f.photonGrid, p.radius, pathStart), {}};
        is.buildSeconds = since(t0);

        t0 = Clock::now();
        if (p.lvc) p.lvcScale = stored ? float(stored) / (float(p.lvcConnections) * p.numLightPaths) : 0.f;
        f.p = p;
        f.lv = LightVertexSet{cache, positions, pathStart, uint32_t(stored)};
        b_.write(counters_.data() + kBidirQueueHead, 0);
        hc_[kBidirQueueHead] = 0;
        if (mk_) {
            multiKernelCameraPass(f);
        } else {
            b_.launch(CameraPassKernel<Tracer>{f, rec(kCamera), rec(kCameraRegen)}, pool_, tracer_);
            ++launches_[kCamera];
            ++launches_[kCameraRegen];
        }
        is.cameraPassSeconds = since(t0);
    }

    // LVC-BPTmk / VCMmk on StreamingPTmk (bidir_mk.h): per step, extend over the live camera paths of
    // threadsIn and the pixels regenerated behind them, compacting the paths left at a vertex into threadsOut;
    // then connect, shadow (, merge) over those alone; swap. Until the pixel queue is drained and no path is
    // live. The host reads the queue lengths after each launch that sets them.
    void multiKernelCameraPass(const BidirFrame& f) {
        const uint32_t e = 1 + f.p.lvcConnections;
        const CameraSlots pools[2] = {CameraSlots{{slotWords_.data(), pool_}},
                                      CameraSlots{{slotWords_.data() + size_t(pool_) * CameraSlots::kWords, pool_}}};
        MkFrame m{f, pools[0], ContributionSlots{{contribWords_.data(), pool_}, e},
                  ShadowQueue{{queueWords_.data(), pool_ * e}}};
        uint32_t in = 0, liveIn = 0, head = 0;  // threadsIn, its live paths, the next pixel
        for (uint32_t step = 0;; ++step) {
            const uint32_t fresh = std::min(pool_ - liveIn, n_ - head);
            if (liveIn + fresh == 0) break;
            b_.write(counters_.data() + kMkLive, 0);
            b_.write(counters_.data() + kMkShadowCount, 0);
            m.slots = pools[in];
            b_.launch(MkExtendKernel<Tracer>{m, pools[1 - in], liveIn, head, rec(kCamera, step)}, liveIn + fresh,
                      tracer_);
            ++launches_[kCamera];
            head += fresh;
            readCounters();
            liveIn = hc_[kMkLive];
            in = 1 - in;
            m.slots = pools[in];
            if (live_.size() <= step) live_.resize(step + 1, 0.0);
            live_[step] += liveIn;
            if (liveIn == 0) continue;
            b_.launch(MkConnectKernel<Tracer>{m, rec(kCameraRegen, step)}, liveIn, tracer_);
            ++launches_[kCameraRegen];
            readCounters();
            if (const uint32_t sc = hc_[kMkShadowCount]) {
                b_.launch(MkShadowKernel<Tracer>{m, sc, rec(kShadow, step)}, sc, tracer_);
                ++launches_[kShadow];
            }
            if (f.p.useVM) {
                b_.launch(MkMergeKernel<Tracer>{m, rec(kMerge, step)}, liveIn, tracer_);
                ++launches_[kMerge];
            }
        }
    }

    B& b_;
    SceneView view_;
    Tracer tracer_;
    Mapping mapping_;
    bool naive_, mk_;
    VcmParams base_;
    float baseRadius_ = 0.f, alpha_ = 0.75f;
    uint32_t n_ = 0, pool_ = 0, perPath_ = 0;
    uint64_t capacity_ = 0;  // 0: unlimited
    double averageLength_ = 0.0;
    PhotonGridType gridType_ = PhotonGridType::Full;
    PhotonQueryMode queryMode_ = PhotonQueryMode::While;
    // Back-end memory.
    Buffer<LightVertex> laneVertices_, staged_, cache_;
    Buffer<SplatRecord> laneSplats_, splats_;
    Buffer<uint32_t> pathVertices_, pathSplats_, pathStart_;
    Buffer<uint32_t> slotWords_, contribWords_, queueWords_;  // multi-kernel camera pass
    Buffer<Vec3> positions_;
    Buffer<unsigned long long> photonCells_;  // stochastic grids: count << 32 | kept key per cell
    Buffer<float> results_;
    Buffer<uint32_t> counters_;
    Buffer<unsigned long long> totals_;
    Buffer<LaunchRecord> records_;
    // Host copies (used by the CUDA back end only) and the host-built cache and photon search.
    uint32_t hc_[kNumMkCounters] = {};
    std::vector<LightVertex> hStaged_;
    std::vector<SplatRecord> hSplats_;
    std::vector<uint32_t> hPathVertices_, hPathSplats_;
    std::vector<float> hResults_;
    std::vector<LaunchRecord> hRecords_;
    PathOrderedCache ordered_;   // kd-tree: the host build
    ResidentCache<B> resident_;  // otherwise: built in back-end memory
    PhotonSearch grid_;
    std::vector<uint64_t> launches_;
    std::vector<double> live_;
};

// The integrator of the bidirectional mappings over either back end: a frame is one iteration of the
// reference (width x height light and camera paths), so the image is the reference's bit for bit.
template <class B, class Tracer>
class BidirMappingIntegrator : public Integrator {
 public:
    BidirMappingIntegrator(const Tracer& tracer, const SceneView& view, const RenderSettings& st, uint32_t maxDepth)
        : runner_(backend_, view, tracer, st, maxDepth) {}
    void iterate(uint32_t it, Film& film, RenderStats& stats) override {
        stats.bidir.push_back(runner_.iterate(it, frame_, totals_));
        film.addIteration(frame_);
        stats.rays = totals_.rays;
        stats.shadowRays = totals_.shadowRays;
        stats.droppedSamples = totals_.dropped;
        stats.averageLightPathLength = runner_.averageLength();
    }
    void finish(RenderStats& stats) override { runner_.collect(stats.mapping, stats.iterations); }
    std::vector<uint64_t> carriedState() const override { return {runner_.cacheCapacity()}; }
    void restoreState(const std::vector<uint64_t>& s) override {
        runner_.setCacheCapacity(restoredCacheCapacity(s, runner_.cacheCapacity(), sizeof(LightVertex)));
    }

 private:
    B backend_;
    BidirMappingRunner<B, Tracer> runner_;
    std::vector<float> frame_;
    BidirTotals totals_;
};

}  // namespace rl::bidirmap
