// `raylab diff A B`: RMSE, relative MSE, means and the fraction of differing pixels of two images (B is the
// reference; differing: beyond float rounding, core/image_stats.h).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "core/image.h"
#include "core/image_stats.h"
#include "tools/commands.h"

namespace rl {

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
                    d.meanB,
                    double(countDifferingBeyondRounding(a, b)) / double(std::max<size_t>(a.rgb.size() / 3, 1)));
        if (d.nonFinite) std::printf("  non_finite %ld", d.nonFinite);
        std::printf("\n");
        // Figures over the finite values alone would look like agreement: not-finite values are an error.
        if (d.nonFinite)
            throw std::runtime_error("diff: " + std::to_string(d.nonFinite) +
                                     " values are not finite (NaN or Inf); the figures above exclude them");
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
