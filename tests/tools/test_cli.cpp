// The `raylab` command as a user runs it: every shared scene renders, bad
// input fails with a clear message and a non-zero exit, the outputs exist.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "core/image.h"
#include "run_raylab.h"

namespace fs = std::filesystem;

namespace {

std::string shared(const std::string& rel) { return std::string(RAYLAB_SHARED_SCENES) + "/" + rel; }

fs::path tempDir() {
    fs::path d = fs::temp_directory_path() / ("raylab_cli_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
}

// Renders a scene small and checks the image: finite, and not black.
void expectRenders(const std::string& scene, const std::string& extra) {
    fs::path out = tempDir() / "img.exr";
    RunResult r = runRaylab("render " + scene + " --size 48x32 --spp 2 --quiet -o " + out.string() + " " + extra);
    ASSERT_EQ(r.exitCode, 0) << r.output;
    rl::Image img = rl::loadImage(out.string());
    ASSERT_EQ(img.width, 48);
    ASSERT_EQ(img.height, 32);
    double sum = 0;
    for (float v : img.rgb) {
        ASSERT_TRUE(std::isfinite(v));
        sum += v;
    }
    EXPECT_GT(sum, 0.0) << scene << " rendered black";
    EXPECT_TRUE(fs::exists(tempDir() / "img.png"));
}

TEST(Cli, RendersBuiltinScenes) {
    for (int i = 0; i < 4; ++i) expectRenders("smallvcm:" + std::to_string(i), "");
}
TEST(Cli, RendersBitterliXml) { expectRenders(shared("bitterli-cornell-box/scene.xml"), "--max-depth 65"); }
TEST(Cli, RendersMcGuireBoxes) {
    for (const char* name :
         {"Original", "Sphere", "Glossy", "Mirror", "Water", "Empty-CO", "Empty-RG", "Empty-Squashed", "Empty-White"})
        expectRenders(shared(std::string("cornell-box-mcguire/CornellBox-") + name + ".obj"), "");
}
TEST(Cli, RendersGeometryOnlyScenesWithSunAndSky) {
    for (const char* s : {"sibenik/sibenik.obj", "dabrovic-sponza/sponza.obj", "stanford-bunny/bunny.obj"})
        expectRenders(shared(s), "--sun 0.3 -1 -0.4 5 --env 0.4");
}
TEST(Cli, OwnBvhAndEyeLight) {
    expectRenders("smallvcm:2", "--accel bvh");
    expectRenders("smallvcm:1", "--algo eye");
}

TEST(Cli, StatsAndConvergenceLog) {
    fs::path d = tempDir();
    fs::path ref = d / "ref.exr";
    ASSERT_EQ(runRaylab("render smallvcm:1 --size 32x32 --spp 8 --quiet -o " + ref.string()).exitCode, 0);
    RunResult r = runRaylab("render smallvcm:1 --size 32x32 --time 0.5 --seed 3 --quiet -o " + (d / "a.exr").string() +
                            " --reference " + ref.string() + " --log " + (d / "c.csv").string() + " --stats " +
                            (d / "s.json").string());
    ASSERT_EQ(r.exitCode, 0) << r.output;
    std::ifstream js(d / "s.json");
    nlohmann::json j = nlohmann::json::parse(js);
    for (const char* key : {"algo", "scene", "width", "height", "iterations", "seconds", "closest_hit_rays",
                            "shadow_rays", "rays_per_second", "nan_inf_dropped"})
        EXPECT_TRUE(j.contains(key)) << key;
    EXPECT_EQ(j["width"], 32);
    EXPECT_GT(j["closest_hit_rays"].get<double>(), 0);
    std::ifstream csv(d / "c.csv");
    std::string header, line;
    std::getline(csv, header);
    EXPECT_EQ(header, "seconds,iterations,rmse");
    int rows = 0;
    while (std::getline(csv, line)) ++rows;
    EXPECT_GE(rows, 2);
}

TEST(Cli, DiffPrintsMetrics) {
    fs::path d = tempDir();
    ASSERT_EQ(runRaylab("render smallvcm:3 --size 16x16 --spp 1 --quiet -o " + (d / "a.exr").string()).exitCode, 0);
    RunResult r = runRaylab("diff " + (d / "a.exr").string() + " " + (d / "a.exr").string());
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_NE(r.output.find("rmse 0 "), std::string::npos) << r.output;
}

TEST(Cli, InfoDescribesScene) {
    RunResult r = runRaylab("info smallvcm:1");
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_NE(r.output.find("spheres    1"), std::string::npos) << r.output;
}

// Every algorithm renders every shared scene (small, two iterations): finite and not black.
class CliAlgorithm : public ::testing::TestWithParam<std::string> {};

TEST_P(CliAlgorithm, RendersEverySharedScene) {
    const std::string algo = "--algo " + GetParam();
    for (int i = 0; i < 4; ++i) expectRenders("smallvcm:" + std::to_string(i), algo);
    expectRenders(shared("bitterli-cornell-box/scene.xml"), algo);
    for (const char* name :
         {"Original", "Sphere", "Glossy", "Mirror", "Water", "Empty-CO", "Empty-RG", "Empty-Squashed", "Empty-White"})
        expectRenders(shared(std::string("cornell-box-mcguire/CornellBox-") + name + ".obj"), algo);
    for (const char* sc : {"sibenik/sibenik.obj", "dabrovic-sponza/sponza.obj", "stanford-bunny/bunny.obj"})
        expectRenders(shared(sc), algo + " --sun 0.3 -1 -0.4 5 --env 0.4");
}

INSTANTIATE_TEST_SUITE_P(AllAlgorithms, CliAlgorithm,
                         ::testing::Values("pt", "lt", "bpt", "lvc-bpt", "ppm", "sppm", "pbpm", "vcm"),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                             std::string n = info.param;
                             for (char& c : n)
                                 if (c == '-') c = '_';
                             return n;
                         });

// Bad input: a clear message naming the problem, a non-zero exit, no crash.
void expectFails(const std::string& args, const std::string& mustMention) {
    RunResult r = runRaylab(args);
    EXPECT_NE(r.exitCode, 0) << args << "\n" << r.output;
    EXPECT_GT(r.exitCode, 0) << "crashed: " << args;
    EXPECT_NE(r.output.find(mustMention), std::string::npos) << args << "\n" << r.output;
}

TEST(Cli, BadInputFailsClearly) {
    fs::path d = tempDir();
    expectFails("render /nonexistent/scene.obj --spp 1", "/nonexistent/scene.obj");
    expectFails("render nosuchbuiltin:7 --spp 1", "nosuchbuiltin");
    {
        std::ofstream(d / "bad.xml") << "<scene version=\"3.0.0\">\n  <shape type=\"obj\">\n</scene>\n";
        expectFails("render " + (d / "bad.xml").string() + " --spp 1", "bad.xml");
    }
    {
        std::ofstream(d / "missing.xml")
            << "<scene version=\"3.0.0\">\n  <shape type=\"obj\">\n"
               "    <string name=\"filename\" value=\"gone.obj\"/>\n  </shape>\n</scene>\n";
        expectFails("render " + (d / "missing.xml").string() + " --spp 1", "gone.obj");
    }
    {
        std::ofstream(d / "nan.obj") << "v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n";
        expectFails("render " + (d / "nan.obj").string() + " --spp 1 --env 1", "nan.obj");
    }
    {
        std::ofstream(d / "range.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n";
        expectFails("render " + (d / "range.obj").string() + " --spp 1 --env 1", "range.obj");
    }
    expectFails("render smallvcm:1 --spp 1 --algo nosuch", "nosuch");
    expectFails("render smallvcm:1 --spp 1 --algo vcm --radius -1", "--radius");
    expectFails("render smallvcm:1 --spp 1 --algo ppm --alpha 1.5", "--alpha");
    expectFails("render smallvcm:1 --spp 1 --algo ppm --photon-grid nosuchgrid", "--photon-grid");
    expectFails("render smallvcm:1 --spp 1 --size 10by10", "10by10");
    expectFails("diff /nonexistent/a.exr /nonexistent/b.exr", "/nonexistent/a.exr");
    expectFails("render smallvcm:1 --spp 1 -o /nonexistent/dir/out.exr", "/nonexistent/dir/out.exr");
    expectFails("render smallvcm:1 --spp 1 --stats /nonexistent/dir/s.json", "--stats");
    expectFails("render smallvcm:1 --spp 1 --mapping nosuchmapping", "--mapping 'nosuchmapping'");
    expectFails("render smallvcm:1 --spp 1 --algo vcm --mapping naive-bpt", "maps --algo bpt, not --algo vcm");
    expectFails("render smallvcm:1 --spp 1 --mapping naive-mk --kernels 2", "--kernels does not apply");
    expectFails("render smallvcm:1 --spp 1 --mapping regeneration-mk --kernels 4", "--kernels 4");
    expectFails("render smallvcm:1 --spp 1 --device gpu", "--device 'gpu'");
    expectFails("render smallvcm:1 --spp 1 --algo vcm --device cuda", "does not run on --device cuda");
    expectFails("render smallvcm:1 --spp 1 --mis nosuch", "--mis 'nosuch'");
    expectFails("render smallvcm:1 --spp 1 --accel nosuch", "--accel 'nosuch'");
    // Memory estimated before it is allocated (docs/hardening.md, "Bounded resources").
    expectFails("render smallvcm:1 --spp 1 --size 64x64 --mapping regeneration-sk --paths-per-frame 2147483000",
                "24.0 GiB, more than the 4 GiB a frame may allocate");
    expectFails("render smallvcm:1 --spp 1 --size 8192x8192 --algo vcm", "more than the 8 GiB it may take");
    expectFails("render smallvcm:1 --spp 1 --algo gll --aa 9", "--aa: must be an integer in [1, 8]");
    // Options of other algorithms are refused, with the algorithms they belong to (from the catalog).
    expectFails("render smallvcm:1 --spp 1 --radius 0.01",
                "--radius applies to the photon-merging algorithms ppm, sppm, pbpm and vcm, not to --algo pt");
    expectFails("render smallvcm:1 --spp 1 --algo bpt --aa 2",
                "--aa applies to the many-light methods gll, mrcs, vsl, vpl and vpl-kk, not to --algo bpt");
}

// `raylab list` prints the catalog: every algorithm and mapping with its devices and kernel configurations.
TEST(Cli, ListPrintsTheCatalog) {
    RunResult r = runRaylab("list");
    ASSERT_EQ(r.exitCode, 0) << r.output;
    for (const char* name : {"pt",
                             "eye",
                             "lt",
                             "bpt",
                             "lvc-bpt",
                             "ppm",
                             "sppm",
                             "pbpm",
                             "vcm",
                             "naive-mk",
                             "regeneration-mk",
                             "streaming-mk",
                             "naive-bpt",
                             "streaming-bpt",
                             "multi-bpt",
                             "lvc-bpt-mk",
                             "vcm-sk",
                             "vcm-mk",
                             "stochastic-rectified",
                             "kdtree",
                             "embree",
                             "cuda"})
        EXPECT_NE(r.output.find(std::string(" ") + name + " "), std::string::npos) << name << "\n" << r.output;
    EXPECT_NE(r.output.find("--kernels 1|2|3|4"), std::string::npos) << r.output;
}

// A mapping implies its algorithm: no --algo needed, and the stats name both.
TEST(Cli, MappingImpliesItsAlgorithm) {
    fs::path stats = tempDir() / "implied.json";
    RunResult r = runRaylab("render smallvcm:3 --mapping naive-bpt --size 32x32 --spp 1 --quiet -o " +
                            (tempDir() / "implied.exr").string() + " --stats " + stats.string());
    ASSERT_EQ(r.exitCode, 0) << r.output;
    nlohmann::json j = nlohmann::json::parse(std::ifstream(stats));
    EXPECT_EQ(j["algo"], "bpt");
    EXPECT_EQ(j["mapping"], "naive-bpt");
    EXPECT_EQ(j["device"], "cpu");
}

// --device cuda: renders on a GPU, or says clearly that there is none (exit code 3), never crashes.
TEST(Cli, CudaDeviceRendersOrSaysWhyNot) {
    fs::path out = tempDir() / "cuda.exr";
    RunResult r = runRaylab("render smallvcm:1 --device cuda --size 32x32 --spp 2 --quiet -o " + out.string());
    if (r.exitCode == 3) {
        EXPECT_NE(r.output.find("--device cuda"), std::string::npos) << r.output;
        EXPECT_FALSE(fs::exists(out));
        return;
    }
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_TRUE(fs::exists(out));
}

}  // namespace

// The benches' references are cached under every setting that changes them: the same settings reuse the
// file, another duration or thread count renders a new one beside it (issue: a 0.1 s reference was reused
// for a 120 s request).
TEST(Cli, BenchReferencesAreKeyedByTheirSettings) {
    const fs::path refs = tempDir() / "refs";
    fs::remove_all(refs);
    const std::string base =
        "bench algorithms --scenes smallvcm:1 --algos pt --size 16 --seconds 0.05 --ref-dir " + refs.string();
    RunResult first = runRaylab(base + " --ref-seconds 0.1 --threads 1");
    ASSERT_EQ(first.exitCode, 0) << first.output;
    EXPECT_NE(first.output.find("rendering a 0.1 s vcm reference"), std::string::npos) << first.output;
    RunResult again = runRaylab(base + " --ref-seconds 0.1 --threads 1");
    ASSERT_EQ(again.exitCode, 0) << again.output;
    EXPECT_NE(again.output.find("cached vcm reference"), std::string::npos) << again.output;
    for (const char* other : {" --ref-seconds 0.2 --threads 1", " --ref-seconds 0.1 --threads 2"}) {
        RunResult r = runRaylab(base + other);
        ASSERT_EQ(r.exitCode, 0) << r.output;
        EXPECT_NE(r.output.find("rendering a"), std::string::npos) << other << "\n" << r.output;
    }
    size_t images = 0;
    for (const auto& e : fs::directory_iterator(refs)) images += e.path().extension() == ".exr";
    EXPECT_EQ(images, 3u);
}
