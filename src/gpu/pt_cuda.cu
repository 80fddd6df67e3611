// pt and the PT mappings on the CUDA back end. pt: the same per-path kernel as
// the CPU (tracePath<BvhTracer>, render/integrators/path_tracer.h), one thread
// per pixel per iteration; the PT mappings: the one PtMappingIntegrator over
// GpuMappingBackend (render/mapping/pt/pt_mapping_integrator.h).
#include "gpu/cuda_scene.h"
#include "gpu/device_buffer.h"
#include "gpu/launch.cuh"
#include "gpu/mapping_backend.cuh"
#include "render/mapping/pt/pt_mapping_integrator.h"

namespace rl {

namespace {

// Ray statistics of all iterations, in device memory.
struct RayCounters {
    unsigned long long rays, shadowRays, dropped;
};

// Adds the values of the lanes in `lanes` (all of which must call this) to *counter with one atomic
// per warp. The hardware reduction (sm_80+) sums 32-bit values, so 16-bit halves are summed
// separately: neither sum can overflow, whatever the per-path counts.
__device__ inline void warpAggregatedAdd(unsigned long long* counter, uint32_t value, unsigned lanes) {
#if defined(__CUDA_ARCH__) && __CUDA_ARCH__ < 800
    // No warp reduction instruction before sm_80 (builds for older GPUs only): one atomic per lane.
    (void)lanes;
    if (value != 0) atomicAdd(counter, (unsigned long long)value);
#else
    const unsigned lo = __reduce_add_sync(lanes, value & 0xffffu);
    const unsigned hi = __reduce_add_sync(lanes, value >> 16);
    const unsigned long long sum = (unsigned long long)hi * 65536ull + lo;
    const int lane = int(threadIdx.x & 31u);
    if (lane == __ffs(int(lanes)) - 1 && sum != 0) atomicAdd(counter, sum);
#endif
}

// One iteration: every pixel traces one path and adds it to its own film entry. Each pixel is owned by one
// thread and the launches of a stream run in order, so the film needs no atomics.
void launchIteration(const SceneView& view, const BvhTracer& tracer, const PathTracerParams& params, uint32_t iteration,
                     double* film, RayCounters* counters) {
    const int64_t width = view.camera.width, count = width * view.camera.height;
    gpuParallelFor(
        "pt iteration", count,
        [=] __device__(int64_t i) {
            const uint32_t px = uint32_t(i % width), py = uint32_t(i / width);
            PathResult r = tracePath(view, tracer, params, px, py, iteration);
            double* f = film + i * 3;
            f[0] += r.radiance.x;
            f[1] += r.radiance.y;
            f[2] += r.radiance.z;
            // Every lane with a pixel gets here, so the reductions also reconverge the warp.
            const unsigned lanes = gpuActiveLanes(i, count);
            warpAggregatedAdd(&counters->rays, r.rays, lanes);
            warpAggregatedAdd(&counters->shadowRays, r.shadowRays, lanes);
            warpAggregatedAdd(&counters->dropped, r.dropped ? 1u : 0u, lanes);
        },
        nullptr);
}

class PtCuda : public Integrator {
 public:
    PtCuda(const BvhTracer& tracer, const SceneView& view, const PathTracerParams& params)
        : tracer_(tracer), view_(view), params_(params) {
        film_.allocate(size_t(view.camera.width) * size_t(view.camera.height) * 3);
        film_.zero();
        counters_.allocate(1);
        counters_.zero();
        // Untimed warm-up: the first launch also loads the kernel (lazy module loading). Its result is discarded.
        launchIteration(view_, tracer_, params_, 0, film_.data(), counters_.data());
        RL_CUDA_CHECK(cudaDeviceSynchronize());
        film_.zero();
        counters_.zero();
    }
    void iterate(uint32_t it, Film& film, RenderStats& stats) override {
        launchIteration(view_, tracer_, params_, it, film_.data(), counters_.data());
        RayCounters c{};
        counters_.download(&c, 1);  // synchronizes
        film.paths += film.pixels();
        stats.rays = c.rays;
        stats.shadowRays = c.shadowRays;
        stats.droppedSamples = c.dropped;
    }
    void syncFilm(Film& film) override { film_.download(film.sum.data(), film.sum.size()); }
    void loadFilm(const Film& film) override { film_.upload(film.sum.data(), film.sum.size()); }

 private:
    BvhTracer tracer_;
    SceneView view_;
    PathTracerParams params_;
    DeviceBuffer<double> film_;
    DeviceBuffer<RayCounters> counters_;
};

struct PtMappingCuda : PtMappingIntegrator<GpuMappingBackend, BvhTracer> {
    PtMappingCuda(const BvhTracer& t, const SceneView& view, const Scene& scene, const RenderSettings& st)
        : PtMappingIntegrator<GpuMappingBackend, BvhTracer>(t, view, pathTracerParams(scene, st), st.mapping,
                                                            st.iterations) {
        warmUp();
    }
};

}  // namespace

void addPathsOnDevice(const PtFrame& f, const float* results, double* film, unsigned long long* dropped) {
    const uint64_t pixels = f.numPixels, first = f.firstPath, n = f.numPaths;
    gpuParallelFor("add paths to film", int64_t(pixels), [=] __device__(int64_t p) {
        uint32_t d = 0;
        for (uint64_t j = firstPathOfPixel(first, pixels, uint64_t(p)); j < n; j += pixels) {
            bool bad;
            Vec3 r = finishedRadiance(Vec3(results[3 * j], results[3 * j + 1], results[3 * j + 2]), &bad);
            d += bad;
            film[3 * p] += r.x;
            film[3 * p + 1] += r.y;
            film[3 * p + 2] += r.z;
        }
        if (d) atomicAdd(dropped, (unsigned long long)d);
    });
}

namespace {
template <class K>
std::string occupancyLine(const char* name, const GpuMappingBackend& b) {
    cudaFuncAttributes a{};
    RL_CUDA_CHECK(cudaFuncGetAttributes(&a, mappingWarpKernel<K>));
    return std::string("  ") + name + ": " + std::to_string(a.numRegs) + " registers/thread, " +
           std::to_string(a.localSizeBytes) + " B local (spills, stack), " + std::to_string(b.residentLanes<K>(0)) +
           " resident lanes\n";
}
}  // namespace

std::string ptMappingKernelOccupancy() {
    GpuMappingBackend b;
    return "PT mapping kernels (blocks of " + std::to_string(kLaunchBlockSize) + " threads):\n" +
           occupancyLine<SingleKernel>("path (naive-sk, regeneration-sk)", b) +
           occupancyLine<ExtendKernel>("extend (naive-mk, regeneration-mk)", b) +
           occupancyLine<StreamExtendKernel>("extend (streaming-mk)", b) +
           occupancyLine<PersistentTraceKernel>("trace (streaming-mk, 4 kernels)", b);
}

std::unique_ptr<Integrator> makePtIntegratorCuda(const Scene& scene, const RenderSettings& st) {
    return makeOnDevice<PtCuda>(scene, pathTracerParams(scene, st));
}

std::unique_ptr<Integrator> makePtMappingIntegratorCuda(const Scene& scene, const RenderSettings& st) {
    return makeOnDevice<PtMappingCuda>(scene, scene, st);
}

}  // namespace rl
