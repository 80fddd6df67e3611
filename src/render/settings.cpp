// Validation of RenderSettings against the catalog, and the parameters every integrator derives from them.
#include "render/settings.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "render/integrator.h"
#include "scene/builtin_scenes.h"
#include "vpl/local_lights.h"

namespace rl {

Algorithm algorithmOf(const RenderSettings& st) {
    if (st.algorithm) return *st.algorithm;
    if (st.mapping.id != Mapping::None) return info(st.mapping.id).algorithm;
    return Algorithm::Pt;
}

// --sampler, --rr, --rr-depth, --light-select: where they are implemented (docs/render.md).
static void validateSamplingOptions(const RenderSettings& st, Algorithm algo) {
    const AlgorithmInfo& a = info(algo);
    if (st.rrDepth > kMaxRouletteDepth)
        throw std::invalid_argument("--rr-depth must be in [1, " + std::to_string(kMaxRouletteDepth) + "]");
    if (a.manyLight &&
        (st.sampler != SamplerKind::Tea || st.rr || st.rrDepth || st.lightSelect != LightSelection::Uniform))
        throw std::invalid_argument(
            std::string("--sampler, --rr, --rr-depth and --light-select are not implemented for --algo ") + a.name +
            " (the many-light methods use TEA, albedo roulette and uniform selection)");
    if (a.bidirectional && ((st.rr && *st.rr != RouletteRule::Albedo) || st.rrDepth))
        throw std::invalid_argument(
            std::string("--rr throughput and --rr-depth are implemented for pt only, not --algo ") + a.name +
            " (the bidirectional family keeps the albedo rule from the first vertex)");
}

void validateSettings(const RenderSettings& st) {
    const Algorithm algo = algorithmOf(st);
    const MappingConfig& m = st.mapping;
    if (m.id == Mapping::None) {
        if (m.kernels || m.pathsPerFrame || m.poolSize)
            throw std::invalid_argument("--kernels, --paths-per-frame and --pool-size need --mapping");
        if (!(info(algo).devices & deviceBit(st.device)))
            throw std::invalid_argument(std::string("--algo ") + nameOf(algo) + " does not run on --device " +
                                        nameOf(st.device) +
                                        " without a mapping (its mappings: " + mappingNamesOf(&algo) + ")");
    } else {
        const MappingInfo& mi = info(m.id);
        if (mi.algorithm != algo)
            throw std::invalid_argument(std::string("mapping '") + mi.name + "' maps --algo " + nameOf(mi.algorithm) +
                                        ", not --algo " + nameOf(algo) + " (mappings of " + nameOf(algo) + ": " +
                                        mappingNamesOf(&algo) + ")");
        if (m.kernels && !mi.kernelConfigs)
            throw std::invalid_argument(std::string("--kernels does not apply to ") + mi.name + " (it applies to " +
                                        kernelConfigsText() + ")");
        if (m.kernels && (m.kernels >= 32 || !(mi.kernelConfigs & (1u << m.kernels))))
            throw std::invalid_argument("--kernels " + std::to_string(m.kernels) + ": " + mi.name +
                                        " has the configurations " + kernelConfigsOf(mi));
        if (!(mi.devices & deviceBit(st.device)))
            throw std::invalid_argument(std::string("mapping '") + mi.name + "' does not run on --device " +
                                        nameOf(st.device));
    }
    if (!st.iterations && !(st.timeLimit > 0)) throw std::invalid_argument("give a number of iterations or a time");
    if (!std::isfinite(st.timeLimit) || st.timeLimit < 0)
        throw std::invalid_argument("--time must be a finite number of seconds >= 0");
    if (st.threads < 0) throw std::invalid_argument("--threads must be >= 0 (0: all cores)");
    if (!(st.radius > 0.f) || !std::isfinite(st.radius))
        throw std::invalid_argument("--radius must be a positive fraction of the scene's bounding-sphere radius");
    if (!(st.alpha > 0.f && st.alpha <= 1.f)) throw std::invalid_argument("--alpha must be in (0, 1]");
    validateVplParams(st.vpl);
    validateSamplingOptions(st, algo);
    if (info(algo).manyLight && st.device == Device::Cuda && st.vpl.visibility != VplVisibility::Ray)
        throw std::invalid_argument(
            "--device cuda renders the many-light methods with shadow rays only: add "
            "--visibility ray (the cube shadow maps are rasterised on the CPU)");
}

static_assert(VplLimits::connectionRays == kMaxConnectionRays, "one limit: local_lights.h sizes its array by it");

void validateVplParams(const VplParams& v) {
    auto positive = [](uint32_t value, const char* option, uint32_t max) {
        if (value < 1 || value > max)
            throw std::invalid_argument(std::string(option) + " must be in [1, " + std::to_string(max) + "]");
    };
    using L = VplLimits;
    positive(v.globalLightPaths, "--global-lights", L::globalLightPaths);
    positive(v.clusters, "--clusters", L::clusters);
    positive(v.rows, "--rows", L::rows);
    positive(v.tile, "--tile", L::tile);
    positive(v.aa, "--aa", L::aa);
    positive(v.shadowMapResolution, "--shadow-map-resolution", L::shadowMapResolution);
    positive(v.compensationRays, "--compensation-rays", L::compensationRays);
    positive(v.vslNeighbours, "--vsl-neighbours", L::vslNeighbours);
    if (v.connectionRays > L::connectionRays)
        throw std::invalid_argument("--connection-rays must be in [0, " + std::to_string(L::connectionRays) + "]");
    positive(v.vslConeSamples, "--vsl-samples", L::vslConeSamples);
    positive(v.clusterRefinement, "--cluster-refinement", L::clusterRefinement);
    if (!(v.localLightsPerPixel >= 0.f) || !std::isfinite(v.localLightsPerPixel) ||
        v.localLightsPerPixel > L::localLightsPerPixel)
        throw std::invalid_argument("--local-lights-per-pixel must be in [0, 4096]");
    if (!(v.clamp > 0.f))
        throw std::invalid_argument("--clamp must be > 0 (in units of 1 / scene radius^2; inf: none)");
    if (!(v.localClamp > 0.f)) throw std::invalid_argument("--local-clamp must be > 0 (inf: none)");
    if (!(v.shadowMapBias >= 0.f) || !std::isfinite(v.shadowMapBias))
        throw std::invalid_argument("--shadow-bias must be a finite number of texel footprints >= 0");
}

RouletteRule defaultRoulette(const Scene& scene, Algorithm algo) {
    // Loaders name a scene by its file; built-in scenes by their spec; hand-made ones stay unnamed.
    const bool fromFile = !scene.name.empty() && !isBuiltinSceneName(scene.name);
    return fromFile && algo == Algorithm::Pt ? RouletteRule::Throughput : RouletteRule::Albedo;
}

PathTracerParams pathTracerParams(const Scene& scene, const RenderSettings& st) {
    PathTracerParams p;
    p.heuristic = st.heuristic;
    p.seed = st.seed;
    p.sampler = st.sampler;
    p.lightSelect = st.lightSelect;
    p.rr = st.rr ? *st.rr : defaultRoulette(scene, algorithmOf(st));
    p.rrDepth = st.rrDepth ? st.rrDepth : (p.rr == RouletteRule::Albedo ? 1u : kDefaultThroughputRouletteDepth);
    if (st.maxDepth > 0)
        p.maxDepth = st.maxDepth;
    else if (scene.maxDepth > 0)
        p.maxDepth = uint32_t(scene.maxDepth);
    else
        p.maxDepth = kDefaultMaxDepth;
    return p;
}

Image Film::resolve() const {
    Image img(width, height);
    const uint64_t n = pixels();
    for (uint64_t p = 0; p < n; ++p) {
        const uint64_t c = pixelSampleCount(paths, n, p);
        const double inv = c ? 1.0 / double(c) : 0.0;
        for (int ch = 0; ch < 3; ++ch) img.rgb[p * 3 + ch] = float(sum[p * 3 + ch] * inv);
    }
    return img;
}

}  // namespace rl
