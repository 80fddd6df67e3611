// `raylab rte` as a user runs it: the JSON has the keys of issue 5, validation
// passes, the image is written, and bad input fails with a clear message.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "core/image.h"
#include "run_raylab.h"

namespace fs = std::filesystem;

namespace {

const std::string kCornell = std::string(RAYLAB_SHARED_SCENES) + "/cornell-box-mcguire/CornellBox-Original.obj";

fs::path tempDir() {
    fs::path d = fs::temp_directory_path() / ("raylab_rte_cli_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
}

TEST(RteCli, WritesJsonWithTheRequiredKeys) {
    fs::path json = tempDir() / "rte.json", exr = tempDir() / "ao.exr";
    RunResult r = runRaylab("rte " + kCornell + " --size 16x16 --treelets on --l2 on --shader continuation --json " +
                            json.string() + " -o " + exr.string());
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_NE(r.output.find("L1 hit rate"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("hits / line accesses"), std::string::npos) << r.output;
    std::ifstream f(json);
    nlohmann::json j = nlohmann::json::parse(f);
    for (const char* key : {"mismatches",
                            "rays",
                            "cycles",
                            "mrays_per_s",
                            "l1_node_hit_rate",
                            "l1_vertex_hit_rate",
                            "l2_node_hit_rate",
                            "l2_vertex_hit_rate",
                            "l1_bandwidth_gbps",
                            "l2_bandwidth_gbps",
                            "ray_bandwidth_gbps",
                            "mem_bandwidth_gbps",
                            "ray_latency_cycles",
                            "queue_switches",
                            "avg_queue_size",
                            "treelet_queues",
                            "rays_queued",
                            "packets_reformed",
                            "stack_spill_bytes",
                            "sim_rays_per_host_s",
                            "sim_cycles_per_host_s",
                            "ties",
                            "config",
                            "scene",
                            "options"})
        EXPECT_TRUE(j.contains(key)) << key;
    EXPECT_EQ(j["mismatches"].get<uint64_t>(), 0u);
    EXPECT_GT(j["rays"].get<uint64_t>(), 16u * 16u);
    EXPECT_TRUE(j["config"]["treelets"].get<bool>());  // the Cornell box is one treelet: no switches
    EXPECT_TRUE(j["config"]["l2"].get<bool>());
    EXPECT_EQ(j["config"]["treeletQueues"].get<std::string>(), "rays");  // the thesis's model by default
    EXPECT_EQ(j["treelet_queues"].get<std::string>(), "rays");
    rl::Image img = rl::loadImage(exr.string());
    EXPECT_EQ(img.width, 16);
    EXPECT_EQ(img.height, 16);
}

TEST(RteCli, PathTracerAndConfigFile) {
    fs::path cfg = tempDir() / "rte_config.json", json = tempDir() / "pt.json";
    std::ofstream(cfg) << R"({"threads": 16, "memoryLatency": 300})";
    RunResult r = runRaylab("rte " + kCornell + " --workload pt --size 12x12 --max-depth 4 --config " + cfg.string() +
                            " --l2-latency 50 --json " + json.string());
    ASSERT_EQ(r.exitCode, 0) << r.output;
    std::ifstream f(json);
    nlohmann::json j = nlohmann::json::parse(f);
    EXPECT_EQ(j["config"]["threads"].get<int>(), 16);
    EXPECT_EQ(j["config"]["memoryLatency"].get<int>(), 300);
    EXPECT_EQ(j["config"]["l2Latency"].get<int>(), 50);
    EXPECT_EQ(j["options"]["workload"].get<std::string>(), "pt");
}

void expectFails(const std::string& args, const std::string& message) {
    RunResult r = runRaylab(args);
    EXPECT_NE(r.exitCode, 0) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(message), std::string::npos) << args << "\n" << r.output;
}

TEST(RteCli, RejectsBadInput) {
    expectFails("rte " + kCornell + " --workload ao8", "--workload 'ao8'");
    expectFails("rte " + kCornell + " --shader recursive", "--shader 'recursive'");
    expectFails("rte " + kCornell + " --accel kd", "--accel 'kd'");
    expectFails("rte " + kCornell + " --treelets yes", "--treelets 'yes'");
    expectFails("rte " + kCornell + " --treelets on --treelet-queues warps", "--treelet-queues: \"warps\"");
    expectFails("rte smallvcm:1 --size 8x8", "triangles only");
    expectFails("rte " + kCornell + " --config /nonexistent/rte.json", "cannot open RTE config");
    fs::path bad = tempDir() / "bad.json", unknown = tempDir() / "unknown.json";
    std::ofstream(bad) << "{ threads: ";
    std::ofstream(unknown) << R"({"warpSize": 32})";
    expectFails("rte " + kCornell + " --config " + bad.string(), bad.string());
    expectFails("rte " + kCornell + " --config " + unknown.string(), "unknown key");
    expectFails("rte " + kCornell + " --threads-hw 0", "threads");
    expectFails("rte /nonexistent.obj", "nonexistent");
}

}  // namespace
