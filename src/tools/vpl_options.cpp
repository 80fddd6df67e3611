// The many-light options of `raylab render` and `raylab bench vpl`, and their statistics in the JSON.
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "render/catalog.h"
#include "render/settings.h"
#include "tools/cli_checks.h"
#include "tools/commands.h"
#include "tools/vpl_stats_json.h"

namespace rl {

namespace {

// A positive number or "inf" (strtod accepts inf / infinity).
float parsePositiveOrInf(const std::string& text, const char* option) {
    errno = 0;
    char* end = nullptr;
    double v = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0' || errno == ERANGE || !(v > 0.0) || std::isnan(v))
        throw std::invalid_argument(std::string(option) + " '" + text + "': expected a number > 0 or inf");
    return float(v);
}

}  // namespace

void addVplOptions(CLI::App* cmd, VplOptions& o) {
    VplParams& p = o.params;
    const char* g = kVplOptionsGroup;
    using L = VplLimits;
    cmd->add_option("--global-lights", p.globalLightPaths,
                    "Light paths traced per iteration; each gives a direct light and VPLs at its bounces")
        ->check(integerIn(1, L::globalLightPaths))
        ->group(g);
    cmd->add_option("--clusters", p.clusters, "Visibility clusters (gll) or MRCS columns (mrcs)")
        ->check(integerIn(1, L::clusters))
        ->group(g);
    cmd->add_option("--rows", p.rows, "Sampled pixels of the reduced matrix (gll, mrcs)")
        ->check(integerIn(1, L::rows))
        ->group(g);
    cmd->add_option("--local-lights-per-pixel", p.localLightsPerPixel, "Local lights generated per pixel (gll)")
        ->check(finiteIn(0, L::localLightsPerPixel))
        ->group(g);
    const VplParams d;
    auto number = [](float v) {
        char b[32];
        std::snprintf(b, sizeof b, "%g", v);
        return std::string(b);
    };
    cmd->add_option("--clamp", o.clamp,
                    "Clamp c of Eq. 5.3 on fr G fr, in units of 1/sceneRadius^2: a number > 0 or inf (none); default " +
                        number(d.clamp))
        ->group(g);
    cmd->add_option("--tile", p.tile, "Tile side of local lights, pixels (gll)")
        ->check(integerIn(1, L::tile))
        ->group(g);
    cmd->add_option("--aa", p.aa, "Interleaved antialiasing: aa x aa sub-pixels")->check(integerIn(1, L::aa))->group(g);
    cmd->add_option(
           "--visibility", o.visibility,
           "Visibility of lights: " + joinNames(vplVisibilityNames()) + " (default " + nameOf(d.visibility) + ")")
        ->group(g);
    cmd->add_option("--shadow-map-resolution", p.shadowMapResolution, "Texels per cube shadow-map face")
        ->check(integerIn(1, L::shadowMapResolution))
        ->group(g);
    cmd->add_option("--shadow-bias", p.shadowMapBias, "Shadow-map depth bias in texel footprints")
        ->check(finiteIn(0, 1e30))
        ->group(g);
    cmd->add_option("--compensation-rays", p.compensationRays, "Kollig-Keller rays per sample (vpl-kk)")
        ->check(integerIn(1, L::compensationRays))
        ->group(g);
    cmd->add_option("--connection-rays", p.connectionRays,
                    "Clamp local-global connections and compensate them with this many Kollig-Keller rays (gll)")
        ->check(integerIn(0, L::connectionRays))
        ->group(g);
    cmd->add_option("--local-clamp", o.localClamp,
                    "Clamp of the luminance one local light adds to a sample (gll, biased): a number > 0 or inf "
                    "(none, the default)")
        ->group(g);
    cmd->add_option("--vsl-neighbours", p.vslNeighbours, "VSL radius: distance to this many nearest VPLs")
        ->check(integerIn(1, L::vslNeighbours))
        ->group(g);
    cmd->add_option("--vsl-samples", p.vslConeSamples, "VSL: cone directions per light and sample")
        ->check(integerIn(1, L::vslConeSamples))
        ->group(g);
    cmd->add_option("--cluster-refinement", p.clusterRefinement, "Assign/representative passes per split (gll)")
        ->check(integerIn(1, L::clusterRefinement))
        ->group(g);
}

VplParams vplParamsOf(const VplOptions& o) {
    VplParams p = o.params;
    if (!o.clamp.empty()) p.clamp = parsePositiveOrInf(o.clamp, "--clamp");
    if (!o.localClamp.empty()) p.localClamp = parsePositiveOrInf(o.localClamp, "--local-clamp");
    if (!o.visibility.empty()) p.visibility = parseVplVisibility(o.visibility);
    validateVplParams(p);
    return p;
}

void addVplStatsJson(const VplParams& p, const std::vector<VplIterationStats>& its, nlohmann::json& j) {
    nlohmann::json params = {
        {"global_light_paths", p.globalLightPaths},
        {"clusters", p.clusters},
        {"rows", p.rows},
        {"local_lights_per_pixel", p.localLightsPerPixel},
        {"clamp", std::isfinite(p.clamp) ? nlohmann::json(p.clamp) : nlohmann::json("inf")},
        {"tile", p.tile},
        {"aa", p.aa},
        {"visibility", nameOf(p.visibility)},
        {"shadow_map_resolution", p.shadowMapResolution},
        {"shadow_bias", p.shadowMapBias},
        {"compensation_rays", p.compensationRays},
        {"connection_rays", p.connectionRays},
        {"local_clamp", std::isfinite(p.localClamp) ? nlohmann::json(p.localClamp) : nlohmann::json("inf")},
        {"vsl_neighbours", p.vslNeighbours},
        {"vsl_samples", p.vslConeSamples},
        {"cluster_refinement", p.clusterRefinement}};
    j["vpl_params"] = params;
    nlohmann::json list = nlohmann::json::array();
    VplIterationStats sum;
    for (const VplIterationStats& v : its) {
        list.push_back(vplIterationJson(v));
        sum += v;
    }
    j["vpl_per_iteration"] = list;
    j["vpl_total"] = vplIterationJson(sum);
}

nlohmann::json vplIterationJson(const VplIterationStats& v) {
    return {{"global_lights", v.globalLights},
            {"direct_lights", v.directLights},
            {"clusters", v.clusters},
            {"local_lights", v.localLights},
            {"rejected_local_lights", v.rejectedLocalLights},
            {"shadow_maps", v.shadowMaps},
            {"deep_framebuffer_seconds", v.deepFramebufferSeconds},
            {"light_tracing_seconds", v.lightTracingSeconds},
            {"row_render_seconds", v.rowSeconds},
            {"visibility_clustering_seconds", v.clusteringSeconds},
            {"global_render_seconds", v.globalSeconds},
            {"local_render_seconds", v.localSeconds},
            {"total_seconds", v.totalSeconds}};
}

}  // namespace rl
