// The time-to-quality methodology of thesis section 4.7 (methodology.h).
#include "tools/experiment/methodology.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <stdexcept>

#include "render/driver/driver.h"
#include "tools/commands.h"
#include "tools/experiment/experiment.h"
#include "tools/reference_cache.h"

namespace rl {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

std::vector<double> sortedFiniteLast(std::vector<double> v) {
    for (double& d : v)
        if (std::isnan(d)) d = kInf;
    std::sort(v.begin(), v.end());
    return v;
}
}  // namespace

double median(std::vector<double> v) {
    if (v.empty()) return 0.0;
    v = sortedFiniteLast(std::move(v));
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

Spread spreadOf(const std::vector<double>& v) {
    if (v.empty()) return {};
    const std::vector<double> s = sortedFiniteLast(v);
    return {median(v), s.front(), s.back()};
}

double timeToRmse(const std::vector<ConvergencePoint>& curve, double target) {
    for (size_t i = 0; i < curve.size(); ++i) {
        if (!(curve[i].rmse <= target)) continue;
        if (i == 0) return curve[0].seconds;
        const ConvergencePoint &a = curve[i - 1], &b = curve[i];
        if (!(a.seconds > 0) || !(b.rmse > 0)) return b.seconds;
        // Monte-Carlo error falls as a power of time: a straight line in log-log (thesis Figure 4.10).
        const double la = std::log(a.rmse), lb = std::log(b.rmse), lt = std::log(target);
        const double f = la > lb ? (la - lt) / (la - lb) : 1.0;
        return std::exp(std::log(a.seconds) + f * (std::log(b.seconds) - std::log(a.seconds)));
    }
    return kInf;
}

double finalRmse(const RenderStats& stats) { return stats.curve.empty() ? kInf : stats.curve.back().rmse; }

TimeToQuality timeToQuality(const std::vector<RenderResult>& baseline,
                            const std::vector<std::vector<RenderResult>>& candidates) {
    TimeToQuality q;
    std::vector<double> finals, times;
    for (const RenderResult& r : baseline) finals.push_back(finalRmse(r.stats));
    q.target = median(finals);
    for (const RenderResult& r : baseline) times.push_back(timeToRmse(r.stats.curve, q.target));
    q.baselineSeconds = spreadOf(times);
    for (const std::vector<RenderResult>& runs : candidates) {
        std::vector<double> t;
        for (const RenderResult& r : runs) t.push_back(timeToRmse(r.stats.curve, q.target));
        const Spread s = spreadOf(t);
        q.seconds.push_back(s);
        q.speedup.push_back(std::isfinite(s.median) && s.median > 0 ? q.baselineSeconds.median / s.median : 0.0);
    }
    return q;
}

RenderSettings experimentSettings(const ExperimentOptions& options) {
    RenderSettings st;
    st.device = parseDevice(options.device);
    st.threads = options.threads;
    st.seed = options.seed;
    return st;
}

void setAlgorithmForDevice(RenderSettings& settings, Algorithm algorithm) {
    settings.algorithm = algorithm;
    if (info(algorithm).devices & deviceBit(settings.device)) return;
    for (const MappingInfo& m : mappingCatalog())
        if (m.algorithm == algorithm && (m.devices & deviceBit(settings.device))) {
            settings.mapping.id = m.id;
            return;
        }
    throw std::invalid_argument(std::string(nameOf(algorithm)) + " has no renderer on --device " +
                                nameOf(settings.device));
}

std::vector<RenderResult> repeatedRenders(const Scene& scene, RenderSettings settings, const ExperimentOptions& options,
                                          uint32_t seedOffset) {
    std::vector<RenderResult> runs;
    for (int r = 0; r < repeatsOf(options); ++r) {
        settings.seed = options.seed + uint32_t(r) + seedOffset;
        runs.push_back(renderProgressive(scene, settings));
    }
    return runs;
}

BatchedReference experimentReference(const ExperimentOptions& options, const std::string& spec, const Scene& scene,
                                     const std::string& algorithm, double seconds, int batches) {
    std::filesystem::create_directories(options.refDir);
    char tag[64];
    std::snprintf(tag, sizeof tag, "_%dx%d_%s_%gs", scene.camera.width, scene.camera.height, algorithm.c_str(),
                  seconds);
    ReferenceJob job;
    job.stem = (std::filesystem::path(options.refDir) / (sceneFileStem(spec) + tag)).string();
    job.batches = batches;
    job.secondsPerBatch = seconds / batches;
    job.description = {{"scene", spec},
                       {"size", std::to_string(scene.camera.width) + "x" + std::to_string(scene.camera.height)},
                       {"algorithm", algorithm},
                       {"seconds", seconds},
                       {"device", options.device}};
    job.verbose = false;
    RenderSettings rs = experimentSettings(options);
    setAlgorithmForDevice(rs, parseAlgorithm(algorithm));
    rs.seed = options.seed;
    return renderBatchedReference(scene, rs, job);
}

Scene loadExperimentScene(const std::string& spec, const std::string& size) {
    SceneArgs args;
    args.spec = spec;
    args.size = size;
    Scene scene;
    loadSceneForCommand(args, scene, /*defaultSunIfUnlit=*/true);
    return scene;
}

std::string sharedScene(const std::string& relative) {
    std::error_code ec;
    const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    // The binary lives in <checkout>/<build folder>/...: look upwards for a folder beside shared/.
    for (std::filesystem::path d = exe.parent_path(); !ec && !d.empty() && d != d.root_path(); d = d.parent_path()) {
        const std::filesystem::path p = d.parent_path() / "shared" / "scenes" / relative;
        if (std::filesystem::exists(p)) return p.string();
    }
    return "";
}

}  // namespace rl
