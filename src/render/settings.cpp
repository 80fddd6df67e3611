// Validation of RenderSettings against the catalog, and the parameters every integrator derives from them.
#include "render/settings.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "render/integrator.h"

namespace rl {

Algorithm algorithmOf(const RenderSettings& st) {
    if (st.algorithm) return *st.algorithm;
    if (st.mapping.id != Mapping::None) return info(st.mapping.id).algorithm;
    return Algorithm::Pt;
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
}

PathTracerParams pathTracerParams(const Scene& scene, const RenderSettings& st) {
    PathTracerParams p;
    p.heuristic = st.heuristic;
    p.seed = st.seed;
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
