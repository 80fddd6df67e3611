// `raylab diff A B`: RMSE, relative MSE, means and the fraction of differing pixels of two images (B is the
// reference).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/image.h"
#include "tools/commands.h"

namespace rl {

namespace {

// Fraction of pixels whose colour differs beyond float rounding: some channel off by more than 1e-3 relative
// (+1e-6 absolute), or not finite. Same-seed CPU and GPU pixels differ only where one of their paths took
// another branch; unlike the RMSE, this count is immune to fireflies.
double differingPixels(const Image& a, const Image& b) {
    const size_t n = size_t(a.width) * size_t(a.height);
    size_t differing = 0;
    for (size_t i = 0; i < n; ++i) {
        bool d = false;
        for (int c = 0; c < 3; ++c) {
            const float x = a.rgb[3 * i + c], y = b.rgb[3 * i + c];
            if (!std::isfinite(x) || !std::isfinite(y) ||
                std::fabs(x - y) > 1e-3f * std::max(std::fabs(x), std::fabs(y)) + 1e-6f)
                d = true;
        }
        differing += d ? 1 : 0;
    }
    return n ? double(differing) / double(n) : 0.0;
}

}  // namespace

void addDiffCommand(CLI::App& app) {
    static std::pair<std::string, std::string> storage;  // CLI11 binds options to it for the whole run
    auto* files = &storage;
    CLI::App* cmd = app.add_subcommand("diff", "Compare two images (EXR, PFM, HDR, PNG); B is the reference");
    cmd->add_option("a", files->first, "Image A")->required();
    cmd->add_option("b", files->second, "Image B (reference)")->required();
    cmd->callback([files]() {
        Image a = loadImage(files->first), b = loadImage(files->second);
        ImageDiff d = diffImages(a, b);
        std::printf("rmse %.6g  relmse %.6g  mean_a %.6g  mean_b %.6g  differing %.6g", d.rmse, d.relativeMse, d.meanA,
                    d.meanB, differingPixels(a, b));
        if (d.nonFinite) std::printf("  non_finite %ld", d.nonFinite);
        std::printf("\n");
    });
}

void addConvertCommand(CLI::App& app) {
    static std::pair<std::string, std::string> files;  // CLI11 binds options to it for the whole run
    static float exposure = 0.f;
    CLI::App* cmd = app.add_subcommand("convert", "Convert an image (EXR, PFM, HDR, PNG in; EXR, PFM, PNG out)");
    cmd->add_option("input", files.first, "Input image")->required();
    cmd->add_option("output", files.second, "Output image")->required();
    cmd->add_option("--exposure", exposure, "PNG exposure in stops");
    cmd->callback([]() { saveImage(loadImage(files.first), files.second, exposure); });
}

}  // namespace rl
