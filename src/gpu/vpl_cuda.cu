// The CUDA stages of the many-light methods (gpu/vpl_cuda.h): the same RL_HD kernels as the CPU renderer
// (shadeClamped, visibilityRay, evaluateLocalTerm in src/vpl), launched over the deep framebuffer in device
// memory.
#include <cub/block/block_reduce.cuh>

#include "gpu/cuda_scene.h"
#include "gpu/device_buffer.h"
#include "gpu/launch.cuh"
#include "gpu/vpl_cuda.h"

namespace rl {

namespace {

// Members [begin, end) of a group that shade one layer.
struct LayerRun {
    uint32_t layer, begin, end;
};

constexpr int kLocalThreads = 256;

// One block per local light: the density summed over its tile (a block reduction), then every tile sample's
// w2-weighted term divided by it, added atomically (tiles of different lights overlap).
__global__ void shadeLocalKernel(SceneView view, const DeepSample* samples, uint64_t pixels, const LocalLight* lights,
                                 const float* ramp, VplShadingParams p, float* sums) {
    const LocalLight l = lights[blockIdx.x];
    const int t = int(p.tile);
    const DeepSample* layer = samples + l.layer * pixels;
    float rho = 0.f;
    for (int k = int(threadIdx.x); k < t * t; k += kLocalThreads)
        if (const DeepSample* d = tileSample(layer, p.width, p.height, l, k % t, k / t))
            rho += evaluateLocalTerm(view, *d, l, p.clamp, p.perSample, p.maxDepth).density;
    using Reduce = cub::BlockReduce<float, kLocalThreads>;
    __shared__ typename Reduce::TempStorage storage;
    __shared__ float total;
    const float sum = Reduce(storage).Sum(rho);
    if (threadIdx.x == 0) total = sum;
    __syncthreads();
    if (!(total > 0.f)) return;
    for (int k = int(threadIdx.x); k < t * t; k += kLocalThreads) {
        const DeepSample* d = tileSample(layer, p.width, p.height, l, k % t, k / t);
        if (!d) continue;
        LocalTerm term = evaluateLocalTerm(view, *d, l, p.clamp, p.perSample, p.maxDepth);
        if (isBlack(term.value)) continue;
        Vec3 c = localContribution(term, 1.f / total, ramp[k % t], ramp[k / t], p.localClamp);
        float* s = &sums[3 * uint64_t(d - samples)];
        atomicAdd(s, c.x);
        atomicAdd(s + 1, c.y);
        atomicAdd(s + 2, c.z);
    }
}

class VplCuda : public VplGpuShader {
 public:
    explicit VplCuda(const Scene& scene) : cuda_(scene) { counter_.allocate(1); }

    void beginIteration(const std::vector<DeepSample>& samples, size_t pixels, const std::vector<VirtualLight>& lights,
                        const VplShadingParams& params) override {
        samples_.upload(samples);
        lights_.upload(lights);
        pixels_ = pixels;
        params_ = params;
        sums_.allocate(samples.size() * 3);
        sums_.zero();
    }

    uint64_t renderGroups(const std::vector<LightGroup>& groups) override {
        // Every group's members and layer runs in one upload; one launch per group keeps the groups' sums to
        // the same sample in order without atomics.
        std::vector<ShadedLight> members;
        std::vector<LayerRun> runs;
        std::vector<uint32_t> firstRun{0};
        for (const LightGroup& g : groups) {
            for (size_t b = 0; b < g.members.size();) {
                size_t e = b;
                while (e < g.members.size() && g.members[e].layer == g.members[b].layer) ++e;
                runs.push_back({g.members[b].layer, uint32_t(members.size() + b), uint32_t(members.size() + e)});
                b = e;
            }
            members.insert(members.end(), g.members.begin(), g.members.end());
            firstRun.push_back(uint32_t(runs.size()));
        }
        DeviceBuffer<ShadedLight> dMembers(members);
        DeviceBuffer<LayerRun> dRuns(runs);
        counter_.zero();
        const SceneView view = cuda_.device.view();
        const BvhTracer tracer = cuda_.tracer();
        const DeepSample* samples = samples_.data();
        const VirtualLight* lights = lights_.data();
        const ShadedLight* m = dMembers.data();
        const LayerRun* r = dRuns.data();
        const uint64_t pixels = pixels_;
        const VplShadingParams p = params_;
        float* sums = sums_.data();
        unsigned long long* rays = counter_.data();
        for (size_t gi = 0; gi < groups.size(); ++gi) {
            const uint32_t run0 = firstRun[gi], runs1 = firstRun[gi + 1];
            const uint32_t rep = groups[gi].representative;
            gpuParallelFor("vpl global shading", int64_t(runs1 - run0) * int64_t(pixels), [=] __device__(int64_t i) {
                const LayerRun run = r[run0 + uint32_t(uint64_t(i) / pixels)];
                const uint64_t idx = run.layer * pixels + uint64_t(i) % pixels;
                const DeepSample& x = samples[idx];
                if (!x.valid) return;
                const Vec3 sum = shadeMembers(view, x, lights, m, run.begin, run.end, p.clamp, p.maxDepth);
                if (isBlack(sum)) return;
                Ray ray;
                if (!visibilityRay(x, lights[rep], ray)) return;
                atomicAdd(rays, 1ull);
                if (tracer.occluded(ray)) return;
                sums[3 * idx] += sum.x;
                sums[3 * idx + 1] += sum.y;
                sums[3 * idx + 2] += sum.z;
            });
        }
        unsigned long long n = 0;
        counter_.download(&n, 1);  // synchronizes
        return n;
    }

    void shadeLocalLights(const std::vector<LocalLight>& lights, const std::vector<float>& ramp) override {
        if (lights.empty()) return;
        DeviceBuffer<LocalLight> dLights(lights);
        DeviceBuffer<float> dRamp(ramp);
        shadeLocalKernel<<<unsigned(lights.size()), kLocalThreads>>>(
            cuda_.device.view(), samples_.data(), pixels_, dLights.data(), dRamp.data(), params_, sums_.data());
        RL_CUDA_CHECK_KERNEL(std::string("vpl local shading"));
        RL_CUDA_CHECK(cudaDeviceSynchronize());  // before the light buffers are freed
    }

    void addSums(std::vector<Vec3>& out) override {
        std::vector<float> host = sums_.download();
        for (size_t i = 0; i < out.size() && 3 * i + 2 < host.size(); ++i)
            out[i] += Vec3(host[3 * i], host[3 * i + 1], host[3 * i + 2]);
    }

 private:
    CudaScene cuda_;
    DeviceBuffer<DeepSample> samples_;
    DeviceBuffer<VirtualLight> lights_;
    DeviceBuffer<float> sums_;
    DeviceBuffer<unsigned long long> counter_;
    uint64_t pixels_ = 0;
    VplShadingParams params_;
};

}  // namespace

std::unique_ptr<VplGpuShader> makeVplGpuShader(const Scene& scene) {
    prepareCudaDevice();
    return std::make_unique<VplCuda>(scene);
}

}  // namespace rl
