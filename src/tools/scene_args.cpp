// Scene loading shared by the commands: --env / --sun lights and --size.
#include <charconv>
#include <cmath>
#include <cstdio>
#include <optional>
#include <stdexcept>

#include "scene/scene_loader.h"
#include "tools/cli_checks.h"
#include "tools/commands.h"

namespace rl {

namespace {

Vec3 colour(const std::vector<float>& v, size_t first, const char* option) {
    size_t n = v.size() - first;
    if (n == 1) return Vec3(v[first]);
    if (n == 3) return Vec3(v[first], v[first + 1], v[first + 2]);
    throw std::invalid_argument(std::string(option) + ": expected 1 or 3 radiance values");
}

// WxH with both in the range imageSizeProblem allows; digits only, no wrap-around (from_chars into 64 bits).
void parseSize(const std::string& size, int& width, int& height) {
    const size_t x = size.find_first_of("xX");
    int64_t w = 0, h = 0;
    auto number = [](const std::string& s, int64_t& v) {
        const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
        return !s.empty() && s[0] != '-' && s[0] != '+' && r.ec == std::errc() && r.ptr == s.data() + s.size();
    };
    if (x == std::string::npos || !number(size.substr(0, x), w) || !number(size.substr(x + 1), h))
        throw std::invalid_argument("--size '" + size + "': expected WxH, e.g. 1280x720");
    const std::string problem = imageSizeProblem(w, h);
    if (!problem.empty()) throw std::invalid_argument("--size " + problem);
    width = int(w);
    height = int(h);
}

}  // namespace

void addSceneOptions(CLI::App* cmd, SceneArgs& a) {
    cmd->add_option("--size", a.size, "Image size WxH (overrides the scene's; each side <= 65536, <= 8192^2 pixels)");
    cmd->add_option("--env", a.env, "Constant environment radiance (1 or 3 values)")
        ->expected(1, 3)
        ->check(finiteIn(0, 1e30));
    cmd->add_option("--sun", a.sun, "Sun: direction travelled (3 values) and irradiance (1 or 3 values)")
        ->expected(4, 6)
        ->check(finiteIn(-1e30, 1e30));
    cmd->add_option("--lookat", a.lookat, "Camera: position (3), target (3), optionally up (3; default 0 1 0)")
        ->expected(6, 9)
        ->check(finiteIn(-1e30, 1e30));
    cmd->add_option("--fov", a.fov, "Camera: horizontal field of view in degrees")->check(finiteIn(0, 179, true));
    cmd->add_option("--filter", a.filter,
                    "Pixel reconstruction filter: " + joinNames(filterNames()) +
                        " (default: the scene file's, else box; docs/render.md)");
    cmd->add_option("--filter-radius", a.filterRadius, "Pixel filter radius in pixels (default: the filter's own)")
        ->check(finiteIn(0, kMaxFilterRadius, true));
}

void loadSceneForCommand(const SceneArgs& args, Scene& scene, bool defaultSunIfUnlit) {
    LoadOptions options;
    if (!args.env.empty()) options.envRadiance = colour(args.env, 0, "--env");
    if (!args.sun.empty()) {
        if (args.sun.size() < 4) throw std::invalid_argument("--sun: expected DX DY DZ E [E E]");
        Vec3 dir(args.sun[0], args.sun[1], args.sun[2]);
        if (!(length(dir) > 0.f)) throw std::invalid_argument("--sun: the direction must not be zero");
        const Vec3 e = colour(args.sun, 3, "--sun");
        if (e.x < 0.f || e.y < 0.f || e.z < 0.f) throw std::invalid_argument("--sun: the irradiance must be >= 0");
        options.sun = std::make_pair(dir, e);
    }
    if (defaultSunIfUnlit)
        options.beforeFinalize = [](Scene& s) {
            if (!hasEmitters(s)) {
                std::fprintf(stderr, "raylab: the scene has no light; adding a sun (0.3, -1, -0.4), irradiance 5\n");
                addDefaultLights(s, Vec3(0.2f), std::make_pair(Vec3(0.3f, -1.f, -0.4f), Vec3(5.f)));
            }
        };
    if (!args.size.empty()) {
        int w = 0, h = 0;
        parseSize(args.size, w, h);
        auto inner = options.beforeFinalize;
        options.beforeFinalize = [w, h, inner](Scene& s) {
            if (inner) inner(s);
            s.camera.width = w;
            s.camera.height = h;
        };
    }
    if (!args.lookat.empty() || args.fov > 0.f) {
        const std::vector<float>& l = args.lookat;
        if (!l.empty() && l.size() != 6 && l.size() != 9)
            throw std::invalid_argument("--lookat: expected 6 or 9 values");
        if (args.fov < 0.f || args.fov >= 180.f) throw std::invalid_argument("--fov must be in (0, 180)");
        auto inner = options.beforeFinalize;
        options.beforeFinalize = [l, fov = args.fov, inner](Scene& s) {
            if (inner) inner(s);
            Camera& c = s.camera;
            float fovDeg = fov > 0.f ? fov : 2.f * std::atan(c.tanHalfFovX) * 180.f / kPi;
            if (l.empty()) {
                c.tanHalfFovX = std::tan(0.5f * fovDeg * kPi / 180.f);
                return;
            }
            Vec3 pos(l[0], l[1], l[2]), target(l[3], l[4], l[5]);
            Vec3 up = l.size() == 9 ? Vec3(l[6], l[7], l[8]) : Vec3(0.f, 1.f, 0.f);
            if (!(length(target - pos) > 0.f) || !(length(cross(target - pos, up)) > 0.f))
                throw std::invalid_argument("--lookat: target equals position, or up is parallel to the view");
            c.setLookDirection(pos, target - pos, up, fovDeg);
        };
    }
    if (!args.filter.empty() || args.filterRadius > 0.f) {
        // Validated before the scene loads: a bad name is an error naming the option, not a late failure.
        const std::optional<FilterType> type =
            args.filter.empty() ? std::nullopt : std::optional<FilterType>(parseFilter(args.filter, "--filter"));
        auto inner = options.beforeFinalize;
        options.beforeFinalize = [type, radius = args.filterRadius, inner](Scene& s) {
            if (inner) inner(s);
            const PixelFilter& was = s.camera.filter;
            // --filter alone: the filter's own radius; --filter-radius alone: the scene's filter, resized.
            const FilterType t = type.value_or(was.type);
            float r = radius;
            if (!(r > 0.f) && !type) r = was.radius;
            const float sigma = t == FilterType::Gaussian && r > 0.f ? r / 3.f : 0.5f;
            try {
                s.camera.filter = makePixelFilter(t, r, sigma, was.b, was.c);
            } catch (const std::invalid_argument& e) {
                throw std::invalid_argument(std::string("--filter / --filter-radius: ") + e.what());
            }
        };
    }
    scene = loadScene(args.spec, options);
}

}  // namespace rl
