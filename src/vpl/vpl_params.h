// Parameters and statistics of the many-light methods (thesis chapter 5): global virtual point lights,
// their clamping (Eq. 5.3), matrix row-column sampling, visibility clustering, local lights, virtual
// spherical lights. Part of RenderSettings; validated by validateVplParams.
#pragma once

#include <cstdint>
#include <limits>

namespace rl {

// How the visibility of a cluster representative (or of a light) is found.
enum class VplVisibility : uint32_t { ShadowMap, Ray };

struct VplParams {
    uint32_t globalLightPaths = 1024;  // light paths traced per iteration; each gives one direct light per
                                       // vertex on an emitter and one indirect VPL per non-specular bounce
    uint32_t clusters = 256;           // visibility clusters (gll) or MRCS columns (mrcs)
    uint32_t rows = 256;               // sampled pixels of the reduced matrix (gll, mrcs)
    float localLightsPerPixel = 4.f;   // gll: local lights generated per pixel (a fraction is a probability)
    // Clamping constant c of Eq. 5.3 in units of 1 / sceneRadius^2 (so that it means the same at any scene
    // scale): the product fr G fr is clamped to c. Infinity disables clamping.
    float clamp = 1.f;
    uint32_t tile = 32;  // gll: local lights shade a jittered tile x tile window
    uint32_t aa = 3;     // interleaved antialiasing: aa x aa sub-pixel samples per pixel (thesis 5.5)
    VplVisibility visibility = VplVisibility::ShadowMap;
    uint32_t shadowMapResolution = 256;  // texels per cube face
    float shadowMapBias = 2.f;           // depth bias in texel footprints
    uint32_t compensationRays = 1;       // vpl-kk: Kollig-Keller path-traced compensation rays per sample
    uint32_t connectionRays = 0;         // gll: 0, unclamped local-global connections; n > 0, connections
                                         // clamped to c and compensated by n Kollig-Keller rays (thesis 5.5)
    float localClamp = std::numeric_limits<float>::infinity();  // gll: optional clamp of the luminance a local
                                                                // light adds to one sample (biased)
    uint32_t vslNeighbours = 10;     // vsl: the sphere radius is the distance to this many nearest VPLs
    uint32_t vslConeSamples = 4;     // vsl: directions sampled in each sphere's cone
    uint32_t clusterRefinement = 2;  // gll: assign/representative passes per split (thesis: 1-2)
};

// The domains of VplParams' counts, [1, max] (connectionRays: [0, max]); validateVplParams and the CLI
// validators of src/tools/vpl_options.cpp both use them.
struct VplLimits {
    static constexpr uint32_t globalLightPaths = 1u << 24, clusters = 1u << 24, rows = 1u << 16, tile = 256, aa = 8,
                              shadowMapResolution = 4096, compensationRays = 1024, connectionRays = 10,
                              vslNeighbours = 1024, vslConeSamples = 1024, clusterRefinement = 16;
    static constexpr float localLightsPerPixel = 4096.f;
};

// Per-stage times and counts of one many-light iteration (the rows of thesis Table 5.1).
struct VplIterationStats {
    uint64_t globalLights = 0, directLights = 0, clusters = 0, localLights = 0, rejectedLocalLights = 0;
    uint64_t shadowMaps = 0;
    double deepFramebufferSeconds = 0.0, lightTracingSeconds = 0.0;
    double rowSeconds = 0.0, clusteringSeconds = 0.0, globalSeconds = 0.0, localSeconds = 0.0;
    double totalSeconds = 0.0;

    // Sums of counts and times (a run's total); scaled by 1 / iterations it is the per-iteration mean.
    VplIterationStats& operator+=(const VplIterationStats& o) {
        globalLights += o.globalLights;
        directLights += o.directLights;
        clusters += o.clusters;
        localLights += o.localLights;
        rejectedLocalLights += o.rejectedLocalLights;
        shadowMaps += o.shadowMaps;
        deepFramebufferSeconds += o.deepFramebufferSeconds;
        lightTracingSeconds += o.lightTracingSeconds;
        rowSeconds += o.rowSeconds;
        clusteringSeconds += o.clusteringSeconds;
        globalSeconds += o.globalSeconds;
        localSeconds += o.localSeconds;
        totalSeconds += o.totalSeconds;
        return *this;
    }
    VplIterationStats meanOver(uint64_t iterations) const {
        VplIterationStats m = *this;
        const double n = double(iterations ? iterations : 1);
        for (uint64_t* c :
             {&m.globalLights, &m.directLights, &m.clusters, &m.localLights, &m.rejectedLocalLights, &m.shadowMaps})
            *c = uint64_t(double(*c) / n + 0.5);
        for (double* t : {&m.deepFramebufferSeconds, &m.lightTracingSeconds, &m.rowSeconds, &m.clusteringSeconds,
                          &m.globalSeconds, &m.localSeconds, &m.totalSeconds})
            *t /= n;
        return m;
    }
};

}  // namespace rl
