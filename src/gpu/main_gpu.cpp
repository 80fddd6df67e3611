// `raylab-gpu SCENE ...`: the path tracer on the CUDA back end. Host-only code
// (CLI11, loaders, image files), compiled by the host compiler; everything CUDA
// is behind gpu/gpu_renderer.h. Exit codes: 0 ok, 1 error, 2 bad scene or
// image, 3 no CUDA device.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <fstream>
#include <stdexcept>
#include <string>

#include "core/image.h"
#include "gpu/gpu_renderer.h"
#include "gpu/mapping_bidir.h"
#include "gpu/mapping_pt.h"
#include "gpu/mapping_streaming_bpt.h"
#include "render/mapping/bidir_mapping_renderer.h"
#include "render/mapping/mapping_json.h"
#include "render/renderer.h"
#include "scene/scene.h"
#include "scene/scene_loader.h"

namespace {

struct Options {
    std::string scene;
    uint32_t spp = 16;
    std::string size;
    uint32_t maxDepth = 0;  // 0: the scene file's value, else kDefaultMaxDepth (as `raylab render`)
    uint32_t seed = 0;
    std::string mis = "power";
    std::string output = "gpu.exr";
    std::string compare;
    // Wide-SIMD mapping (docs/mappings.md); empty: the one-thread-per-pixel renderer.
    std::string mapping;
    uint32_t kernels = 0;
    uint64_t pathsPerFrame = 0;
    uint32_t poolSize = 0;
    std::string stats;
    // Bidirectional and photon-mapping mappings: as `raylab render` (RenderSettings' defaults).
    float radius = 0.003f, alpha = 0.75f;
    std::string photonGrid = "full", photonQuery = "while";
};

std::string replaceExtension(const std::string& path, const std::string& ext) {
    size_t dot = path.find_last_of('.');
    size_t slash = path.find_last_of('/');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return path + ext;
    return path.substr(0, dot) + ext;
}

// "WxH", as `raylab render --size` accepts it (src/tools/scene_args.cpp).
void parseSize(const std::string& s, int& width, int& height) {
    int w = 0, h = 0;
    char x = 0, extra = 0;
    if (std::sscanf(s.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X') || w <= 0 || h <= 0 ||
        w > 65536 || h > 65536)
        throw std::invalid_argument("--size '" + s + "': expected WxH, e.g. 1280x720");
    width = w;
    height = h;
}

// Fraction of pixels whose colour differs beyond float rounding: some channel off by more than
// 1e-3 relative (+1e-6 absolute), or not finite. Same-seed CPU and GPU pixels differ only where
// one of their paths took another branch; unlike the RMSE, this count is immune to fireflies.
double differingPixels(const rl::Image& a, const rl::Image& b) {
    if (a.width != b.width || a.height != b.height) throw rl::ImageError("--compare: the images differ in size");
    size_t n = size_t(a.width) * size_t(a.height), differing = 0;
    for (size_t i = 0; i < n; ++i) {
        bool d = false;
        for (int c = 0; c < 3; ++c) {
            float x = a.rgb[3 * i + c], y = b.rgb[3 * i + c];
            if (!std::isfinite(x) || !std::isfinite(y) ||
                std::fabs(x - y) > 1e-3f * std::max(std::fabs(x), std::fabs(y)) + 1e-6f)
                d = true;
        }
        differing += d ? 1 : 0;
    }
    return n ? double(differing) / double(n) : 0.0;
}

int run(const Options& o) {
    // The options first, then the device (a machine without a GPU says so before any loading:
    // GpuUnavailable, exit code 3), then the scene.
    if (o.spp == 0) throw std::invalid_argument("--spp must be at least 1");
    // Every mapping has a CUDA driver; its algorithm is the catalog's (a mapping names its estimator).
    std::string algorithm = "pt";
    for (const rl::MappingInfo& m : rl::mappingCatalog())
        if (o.mapping == m.name) algorithm = m.algorithm;
    const bool bptMapping = o.mapping == "streaming-bpt" || o.mapping == "multi-bpt";
    const bool bidirMapping = rl::isBidirMapping(o.mapping);
    if (!o.mapping.empty()) rl::validateMapping(algorithm, o.mapping, o.kernels);
    rl::RenderSettings st;
    st.maxDepth = o.maxDepth;
    st.seed = o.seed;
    st.radius = o.radius;
    st.alpha = o.alpha;
    st.photonGrid = o.photonGrid;
    st.photonQuery = o.photonQuery;
    if (o.mis == "power")
        st.heuristic = rl::MisHeuristic::Power;
    else if (o.mis == "balance")
        st.heuristic = rl::MisHeuristic::Balance;
    else
        throw std::invalid_argument("--mis must be power or balance");
    // The resolution is set where `raylab render` sets it: after the default camera, before finalize().
    rl::LoadOptions load;
    if (!o.size.empty()) {
        int w = 0, h = 0;
        parseSize(o.size, w, h);
        load.beforeFinalize = [w, h](rl::Scene& s) {
            s.camera.width = w;
            s.camera.height = h;
        };
    }
    rl::gpuDeviceDescription();

    rl::Scene scene = rl::loadScene(o.scene, load);
    // The same parameters as `raylab render` with these options, so that the images can be compared.
    rl::PathTracerParams params = rl::pathTracerParams(scene, st);

    if (!o.mapping.empty()) {
        rl::MappingConfig mc;
        mc.name = o.mapping;
        mc.kernels = o.kernels;
        mc.pathsPerFrame = o.pathsPerFrame;
        mc.poolSize = o.poolSize;
        rl::GpuMappingResult m;
        if (bptMapping || bidirMapping) {
            rl::RenderSettings bst = st;
            bst.algorithm = algorithm;
            bst.mapping = mc;
            m = bptMapping ? rl::renderStreamingBptMappingGpu(scene, bst, o.spp)
                           : rl::renderBidirMappingGpu(scene, bst, o.spp);
        } else {
            m = rl::renderPtMappingGpu(scene, params, mc, o.spp);
        }
        rl::saveImage(m.image, o.output);
        std::string png = replaceExtension(o.output, ".png");
        if (png != o.output) rl::saveImage(m.image, png);
        std::printf(
            "%s: mapping %s %dx%d, %u spp in %u frames, %.3f ms/frame, %.1f Mrays/s (%llu rays + %llu shadow rays, "
            "%llu NaN/Inf dropped; BVH build %.0f ms, upload %.1f ms) on %s -> %s\n",
            o.scene.c_str(), o.mapping.c_str(), m.image.width, m.image.height, o.spp, m.frames, m.msPerFrame,
            m.raysPerSecond * 1e-6, (unsigned long long)m.rays, (unsigned long long)m.shadowRays,
            (unsigned long long)m.droppedSamples, m.bvhBuildMs, m.uploadMs, m.device.c_str(), o.output.c_str());
        std::printf("%s", rl::formatMappingStats(m.stats).c_str());
        if (!o.stats.empty()) {
            nlohmann::json j;
            j["scene"] = o.scene;
            j["device"] = m.device;
            j["spp"] = o.spp;
            j["ms_per_frame"] = m.msPerFrame;
            j["rays_per_second"] = m.raysPerSecond;
            j["closest_hit_rays"] = m.rays;
            j["shadow_rays"] = m.shadowRays;
            rl::addMappingStatsJson(m.stats, j);
            std::ofstream(o.stats) << j.dump(2) << "\n";
        }
        if (!o.compare.empty()) {
            rl::Image cpu = rl::loadImage(o.compare);
            rl::ImageDiff d = rl::diffImages(m.image, cpu);
            std::printf("compare: rmse %.6g  relmse %.6g  mean_gpu %.6g  mean_cpu %.6g  differing %.6g  (%s)\n", d.rmse,
                        d.relativeMse, d.meanA, d.meanB, differingPixels(m.image, cpu), o.compare.c_str());
        }
        return 0;
    }
    if (o.kernels || o.pathsPerFrame || o.poolSize || !o.stats.empty())
        throw std::invalid_argument("--kernels, --paths-per-frame, --pool-size and --stats need --mapping");
    rl::GpuRenderResult r = rl::renderPathTracerGpu(scene, params, o.spp);

    rl::saveImage(r.image, o.output);
    std::string png = replaceExtension(o.output, ".png");
    if (png != o.output) rl::saveImage(r.image, png);
    std::printf(
        "%s: pt %dx%d, %u iterations, %.3f ms/iteration, %.1f Mrays/s (%llu rays + %llu shadow rays, %llu NaN/Inf "
        "dropped; BVH build %.0f ms, upload %.1f ms, %.1f MiB on the device) on %s -> %s\n",
        o.scene.c_str(), r.image.width, r.image.height, r.iterations, r.msPerIteration, r.raysPerSecond * 1e-6,
        (unsigned long long)r.rays, (unsigned long long)r.shadowRays, (unsigned long long)r.droppedSamples,
        r.bvhBuildMs, r.uploadMs, double(r.deviceBytes) / (1024.0 * 1024.0), r.device.c_str(), o.output.c_str());

    if (!o.compare.empty()) {
        rl::Image cpu = rl::loadImage(o.compare);
        rl::ImageDiff d = rl::diffImages(r.image, cpu);  // the CPU image is the reference
        std::printf("compare: rmse %.6g  relmse %.6g  mean_gpu %.6g  mean_cpu %.6g  differing %.6g", d.rmse,
                    d.relativeMse, d.meanA, d.meanB, differingPixels(r.image, cpu));
        if (d.nonFinite) std::printf("  non_finite %ld", d.nonFinite);
        std::printf("  (%s)\n", o.compare.c_str());
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"raylab-gpu: the path tracer on the CUDA back end"};
    Options o;
    app.add_option("scene", o.scene, "Scene file (.obj, .ply, .xml) or built-in name (smallvcm:0..3, furnace:A)")
        ->required();
    app.add_option("--spp", o.spp, "Iterations (one path per pixel each)");
    app.add_option("--size", o.size, "Image size WxH (overrides the scene's)");
    app.add_option("--max-depth", o.maxDepth, "Maximum path segments (camera to first hit is one)");
    app.add_option("--seed", o.seed, "Random seed");
    app.add_option("--mis", o.mis, "MIS heuristic: power or balance");
    app.add_option("-o,--output", o.output, "Output image (.exr, .pfm); a PNG of the same name is written too");
    app.add_option("--compare", o.compare,
                   "Print the RMSE and the fraction of differing pixels against this (CPU) image");
    app.add_option("--mapping", o.mapping,
                   "Mapping: naive-mk, naive-sk, regeneration-mk, regeneration-sk, streaming-mk (pt); streaming-bpt, "
                   "multi-bpt, naive-bpt (bpt), lvc-bpt-sk, lvc-bpt-mk (lvc-bpt), ppm, sppm, pbpm, vcm-sk, vcm-mk "
                   "(--spp = iterations of the bidirectional ones) (docs/mappings.md)");
    app.add_option("--kernels", o.kernels,
                   "Kernels per step of regeneration-mk / streaming-mk: 1, 2, 3 (4: streaming-mk)");
    app.add_option("--paths-per-frame", o.pathsPerFrame, "Paths per frame of a mapping (default: one per pixel)");
    app.add_option("--pool-size", o.poolSize, "Persistent lanes / path-state slots (default 132 x 2048)");
    app.add_option("--stats", o.stats, "JSON of the mapping's SIMT statistics");
    app.add_option("--radius", o.radius, "Initial merge radius, a fraction of the scene radius (as raylab render)");
    app.add_option("--alpha", o.alpha, "Radius reduction alpha (as raylab render)");
    app.add_option("--photon-grid", o.photonGrid,
                   "Photon search: full, stochastic-rectified, stochastic-original, kdtree");
    app.add_option("--photon-query", o.photonQuery, "Photon query: naive or while");
    try {
        app.parse(argc, argv);
        return run(o);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    } catch (const rl::GpuUnavailable& e) {
        std::fprintf(stderr, "raylab-gpu: %s\n", e.what());
        return 3;
    } catch (const rl::SceneError& e) {
        std::fprintf(stderr, "raylab-gpu: error: %s\n", e.what());
        return 2;
    } catch (const rl::ImageError& e) {
        std::fprintf(stderr, "raylab-gpu: error: %s\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "raylab-gpu: error: %s\n", e.what());
        return 1;
    }
}
