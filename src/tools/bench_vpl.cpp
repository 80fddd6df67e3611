// `raylab bench vpl`: the structure of thesis Table 5.1 on the glossy scenes -- per method the numbers of
// global lights, clusters and local lights, the time of every stage (row render, visibility clustering,
// global render, local render, total) -- and, at equal wall time, the relative RMSE against a long path
// traced reference, over the whole image and over the pixels whose first surface is glossy (where the
// thesis claims gll's advantage over vsl and mrcs).
#include <sys/stat.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "accel/ray_caster.h"
#include "core/atomic_file.h"
#include "core/image.h"
#include "core/log.h"
#include "render/driver/driver.h"
#include "render/shading/bsdf.h"
#include "render/shading/interaction.h"
#include "scene/scene_loader.h"
#include "tools/cli_checks.h"
#include "tools/commands.h"
#include "tools/reference_cache.h"
#include "tools/vpl_stats_json.h"

namespace rl {

namespace {

struct VplBenchArgs {
    std::vector<std::string> scenes = {"scenes/glossy/cornell-glossy.xml", "scenes/glossy/bitterli-glossy.xml",
                                       "scenes/glossy/sponza-glossy.xml"};
    std::vector<std::string> methods = {"gll", "mrcs", "vsl", "pt"};
    std::string size = "800x600";
    double seconds = 60.0;      // per method and scene
    double refSeconds = 600.0;  // the pt reference, cached
    int threads = 0;
    std::string refDir = "bench/refs", outDir = "bench/vpl-out", json;
    VplOptions vpl;
};

// Pixels whose centre ray first meets a glossy surface.
std::vector<uint8_t> glossyMask(const Scene& scene) {
    SceneView v = scene.view();
    RayCaster caster(v, kDefaultAccel);
    std::vector<uint8_t> mask(size_t(v.camera.width) * v.camera.height, 0);
    caster.visit([&](const auto& tracer) {
        for (int y = 0; y < v.camera.height; ++y)
            for (int x = 0; x < v.camera.width; ++x) {
                Ray ray;
                ray.origin = v.camera.position;
                ray.dir = v.camera.directionThrough(float(x) + 0.5f, float(y) + 0.5f);
                Hit hit;
                if (!tracer.intersect(ray, hit)) continue;
                SurfaceHit sh = computeSurfaceHit(v, ray, hit);
                mask[size_t(y) * v.camera.width + x] = isGlossy(v.materials[sh.material]) ? 1 : 0;
            }
    });
    return mask;
}

// RMSE over the masked pixels (all channels) divided by the reference's mean there.
double relativeRmse(const Image& img, const Image& ref, const std::vector<uint8_t>* mask) {
    double se = 0, sum = 0;
    size_t n = 0;
    for (size_t p = 0; p < size_t(ref.width) * ref.height; ++p) {
        if (mask && !(*mask)[p]) continue;
        for (int c = 0; c < 3; ++c) {
            double d = double(img.rgb[p * 3 + c]) - ref.rgb[p * 3 + c];
            se += d * d;
            sum += ref.rgb[p * 3 + c];
            ++n;
        }
    }
    return n && sum > 0 ? std::sqrt(se / n) / (sum / n) : 0.0;
}

Image referenceOf(const VplBenchArgs& a, const std::string& spec, const Scene& scene) {
    const ReferenceKey key{spec, a.size, "pt", a.refSeconds, a.threads, 1000};
    return cachedReference(a.refDir, key, [&] {
        RenderSettings st;
        st.threads = a.threads;
        st.timeLimit = a.refSeconds;
        st.seed = key.seed;
        return renderProgressive(scene, st).image;
    });
}

void runVplBench(const VplBenchArgs& a) {
    warningsQuiet() = true;
    // Every input and output checked before any work.
    const VplParams params = vplParamsOf(a.vpl);
    for (const std::string& m : a.methods) parseAlgorithm(m, "--methods");
    if (!(a.seconds > 0) || !std::isfinite(a.seconds)) throw std::invalid_argument("--seconds must be > 0");
    if (!(a.refSeconds > 0) || !std::isfinite(a.refSeconds)) throw std::invalid_argument("--ref-seconds must be > 0");
    for (const std::string* dir : {&a.refDir, &a.outDir}) {
        mkdir(dir->c_str(), 0755);
        struct stat st;
        if (stat(dir->c_str(), &st) != 0 || !S_ISDIR(st.st_mode) || access(dir->c_str(), W_OK) != 0)
            throw std::invalid_argument("'" + *dir + "': cannot create or write this folder");
    }
    checkWritable(a.json, "--json");
    nlohmann::json out = nlohmann::json::array();
    for (const std::string& spec : a.scenes) {
        SceneArgs sa;
        sa.spec = spec;
        sa.size = a.size;
        Scene scene;
        loadSceneForCommand(sa, scene);
        Image ref = referenceOf(a, spec, scene);
        std::vector<uint8_t> mask = glossyMask(scene);
        const size_t glossyPixels = size_t(std::count(mask.begin(), mask.end(), uint8_t(1)));
        std::printf("\n%s %s, %.0f s per method, glossy pixels %.1f %%\n", spec.c_str(), a.size.c_str(), a.seconds,
                    100.0 * double(glossyPixels) / double(mask.size()));
        std::printf("  %-7s %9s %8s %10s %8s %8s %8s %8s %8s %5s %9s %9s\n", "method", "glob.lts", "clusters",
                    "loc.lts", "rows s", "clust s", "global s", "local s", "total s", "its", "rel.RMSE", "glossy");
        for (const std::string& m : a.methods) {
            RenderSettings st;
            st.algorithm = parseAlgorithm(m, "--methods");
            st.threads = a.threads;
            st.timeLimit = a.seconds;
            st.seed = 1;
            st.vpl = params;
            RenderResult r = renderProgressive(scene, st);
            saveImage(r.image, a.outDir + "/" + sceneFileStem(spec) + "_" + m + ".png");
            saveImage(r.image, a.outDir + "/" + sceneFileStem(spec) + "_" + m + ".exr");
            VplIterationStats total;
            for (const VplIterationStats& v : r.stats.vpl) total += v;
            const VplIterationStats mean = total.meanOver(r.stats.vpl.size());
            const double all = relativeRmse(r.image, ref, nullptr), glossy = relativeRmse(r.image, ref, &mask);
            std::printf("  %-7s %9llu %8llu %10llu %8.2f %8.2f %8.2f %8.2f %8.2f %5u %9.4f %9.4f\n", m.c_str(),
                        (unsigned long long)mean.globalLights, (unsigned long long)mean.clusters,
                        (unsigned long long)mean.localLights, mean.rowSeconds, mean.clusteringSeconds,
                        mean.globalSeconds, mean.localSeconds,
                        r.stats.vpl.empty() ? r.stats.seconds / std::max(1u, r.stats.iterations) : mean.totalSeconds,
                        r.stats.iterations, all, glossy);
            std::fflush(stdout);
            nlohmann::json row = {{"scene", spec},
                                  {"method", m},
                                  {"size", a.size},
                                  {"seconds", r.stats.seconds},
                                  {"iterations", r.stats.iterations},
                                  {"relative_rmse", all},
                                  {"relative_rmse_glossy", glossy},
                                  {"glossy_pixel_fraction", double(glossyPixels) / double(mask.size())}};
            if (!r.stats.vpl.empty()) row["per_iteration_mean"] = vplIterationJson(mean);
            out.push_back(row);
        }
    }
    if (!a.json.empty()) {
        writeFileAtomically(a.json, out.dump(2) + "\n");
    }
}

}  // namespace

void addVplBenchCommand(CLI::App* bench) {
    static VplBenchArgs args;
    CLI::App* c = bench->add_subcommand("vpl", "Thesis Table 5.1: many-light stages and equal-time error");
    c->add_option("--scenes", args.scenes, "Scenes (default: the glossy scenes of scenes/glossy)");
    c->add_option("--methods", args.methods, "Algorithms compared at equal time");
    c->add_option("--size", args.size, "Image size WxH");
    c->add_option("--seconds", args.seconds, "Seconds per method and scene")->check(finiteIn(0, 1e6, true));
    c->add_option("--ref-seconds", args.refSeconds, "Seconds of the pt reference (cached in --ref-dir by its settings)")
        ->check(finiteIn(0, 1e7, true));
    c->add_option("--threads", args.threads, "Threads (0: all cores)")->check(threadCount());
    c->add_option("--ref-dir", args.refDir, "Folder of cached references");
    c->add_option("--out", args.outDir, "Folder of the methods' images");
    c->add_option("--json", args.json, "Write the results as JSON");
    addVplOptions(c, args.vpl);
    c->callback([]() { runVplBench(args); });
}

}  // namespace rl
