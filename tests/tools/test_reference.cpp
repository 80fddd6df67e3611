// `raylab reference`: the per-pixel variance from independent batches predicts the error between two
// independent references (and a wrong variance is caught), finished batches are read back, and a reference
// stopped by SIGINT resumes from its checkpoint to the same image as an uninterrupted one.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <thread>

#include "core/image.h"
#include "test_preview_util.h"

namespace {

namespace fs = std::filesystem;

// pt (every pixel its own paths, so pixels are independent), a fixed iteration count.
std::string referenceArgs(const fs::path& stem, unsigned seed, unsigned spp = 256, int batches = 8) {
    return "reference smallvcm:3 --algo pt --size 48x48 --threads 2 --spp " + std::to_string(spp) + " --batches " +
           std::to_string(batches) + " --seed " + std::to_string(seed) + " -o " + stem.string();
}

// z of mean((a - b)^2) against mean(scale * (varA + varB)), the standard errors of both means from the
// per-value spread (Var of the mean of N values = sample variance / N).
double varianceZ(const rl::Image& a, const rl::Image& b, const rl::Image& va, const rl::Image& vb, double scale) {
    const size_t n = a.rgb.size();
    double sd = 0, sd2 = 0, sv = 0, sv2 = 0;
    for (size_t i = 0; i < n; ++i) {
        const double d = double(a.rgb[i]) - b.rgb[i], d2 = d * d, v = scale * (double(va.rgb[i]) + vb.rgb[i]);
        sd += d2, sd2 += d2 * d2, sv += v, sv2 += v * v;
    }
    const double md = sd / n, mv = sv / n;
    const double se2 = (sd2 / n - md * md) / (n - 1) + (sv2 / n - mv * mv) / (n - 1);
    return (md - mv) / std::sqrt(se2);
}

TEST(Reference, VariancePredictsTheErrorBetweenIndependentReferences) {
    const fs::path dir = processTempDir("reference_var");
    for (unsigned seed : {0u, 1u}) {
        const RunResult r = runRaylab(referenceArgs(dir / ("s" + std::to_string(seed)), seed));
        ASSERT_EQ(r.exitCode, 0) << r.output;
        EXPECT_NE(r.output.find("noise floor"), std::string::npos) << r.output;
    }
    const rl::Image a = rl::loadImage((dir / "s0.exr").string()), b = rl::loadImage((dir / "s1.exr").string());
    const rl::Image va = rl::loadImage((dir / "s0.variance.exr").string()),
                    vb = rl::loadImage((dir / "s1.variance.exr").string());
    // E[(a - b)^2] = Var a + Var b for independent unbiased estimates of one image.
    const double z = varianceZ(a, b, va, vb, 1.0);
    EXPECT_LT(std::fabs(z), 4.0) << "the batches' variance does not predict the error between two references";
    std::printf("z of the variance: %.3g (x2: %.3g, x0.5: %.3g)\n", z, varianceZ(a, b, va, vb, 2.0),
                varianceZ(a, b, va, vb, 0.5));
    // The negative control: a variance off by a factor of 2 is detected.
    EXPECT_GT(std::fabs(varianceZ(a, b, va, vb, 2.0)), 4.0);
    EXPECT_GT(std::fabs(varianceZ(a, b, va, vb, 0.5)), 4.0);
    const std::string json = fileBytes(dir / "s0.json");
    EXPECT_NE(json.find("\"noise_floor_rmse\""), std::string::npos) << json;
    EXPECT_NE(json.find("\"batches\": 8"), std::string::npos) << json;

    // Resume at batch granularity: batches removed are rendered again, the others read back, same image.
    const std::string before = fileBytes(dir / "s0.exr");
    for (int b = 5; b < 8; ++b) fs::remove(dir / "s0.batches" / ("batch-" + std::to_string(b) + ".exr"));
    const RunResult again = runRaylab(referenceArgs(dir / "s0", 0));
    ASSERT_EQ(again.exitCode, 0) << again.output;
    EXPECT_NE(again.output.find("batch 5/8 read back"), std::string::npos) << again.output;
    EXPECT_NE(again.output.find("batch 6/8 rendered"), std::string::npos) << again.output;
    EXPECT_EQ(fileBytes(dir / "s0.exr"), before);
    // Other settings into the same batches are refused rather than mixed.
    const RunResult other = runRaylab(referenceArgs(dir / "s0", 0, 128));
    EXPECT_NE(other.exitCode, 0);
    EXPECT_NE(other.output.find("key.json holds batches of other settings"), std::string::npos) << other.output;
    fs::remove_all(dir);
}

TEST(Reference, InterruptedReferenceResumesToTheSameImage) {
    const fs::path dir = processTempDir("reference_resume");
    // About two seconds per batch on 2 cores; a checkpoint of the batch in progress every 0.2 s.
    const std::string args =
        "reference smallvcm:1 --algo pt --size 32x32 --threads 2 --spp 3000 --batches 2 "
        "--checkpoint-every 0.2 -o ";
    {
        preview_test::RaylabProcess p(args + (dir / "cut").string());
        p.line();  // the plan: rendering has started
        std::this_thread::sleep_for(std::chrono::milliseconds(1200));
        std::string rest;
        EXPECT_EQ(p.interruptAndWait(&rest), 130) << rest;
        EXPECT_NE(rest.find("run the same command again to resume"), std::string::npos) << rest;
    }
    EXPECT_FALSE(fs::exists(dir / "cut.exr"));
    EXPECT_TRUE(fs::exists(dir / "cut.batches" / "batch-0.ckpt") || fs::exists(dir / "cut.batches" / "batch-1.ckpt"));
    const RunResult resumed = runRaylab(args + (dir / "cut").string());
    ASSERT_EQ(resumed.exitCode, 0) << resumed.output;
    const RunResult whole = runRaylab(args + (dir / "whole").string());
    ASSERT_EQ(whole.exitCode, 0) << whole.output;
    EXPECT_EQ(fileBytes(dir / "cut.exr"), fileBytes(dir / "whole.exr"));
    EXPECT_EQ(fileBytes(dir / "cut.variance.exr"), fileBytes(dir / "whole.variance.exr"));
    fs::remove_all(dir);
}

TEST(Reference, BadOptionsAreRefused) {
    RunResult r = runRaylab("reference smallvcm:1 --time 0");
    EXPECT_NE(r.exitCode, 0);
    EXPECT_NE(r.output.find("--time"), std::string::npos) << r.output;
    r = runRaylab("reference smallvcm:1 --time 1 --seconds 3");
    EXPECT_NE(r.output.find("exactly one of --time HOURS, --seconds S and --spp N"), std::string::npos) << r.output;
    r = runRaylab("reference smallvcm:1 --spp 4 --batches 1");
    EXPECT_NE(r.output.find("--batches"), std::string::npos) << r.output;
    const fs::path dir = processTempDir("reference_bad");
    std::ofstream(dir / "file") << "not a folder";
    r = runRaylab("reference smallvcm:1 --size 8x8 --seconds 0.1 -o " + (dir / "file" / "ref").string());
    EXPECT_NE(r.exitCode, 0);
    EXPECT_NE(r.output.find((dir / "file").string()), std::string::npos) << r.output;
    fs::remove_all(dir);
}

}  // namespace
