// `raylab rte --bkd-builder sah|bvh` (issue 12 item 3): the JSON names the builder, the two builders give
// different B-KD trees (so the option reaches the build), and a bad value fails naming the option.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "run_raylab.h"

namespace fs = std::filesystem;

namespace {

const std::string kCornell = std::string(RAYLAB_SHARED_SCENES) + "/cornell-box-mcguire/CornellBox-Original.obj";

nlohmann::json runJson(const std::string& args, const std::string& name) {
    fs::path d = fs::temp_directory_path() / ("raylab_rte_bkd_cli_" + std::to_string(::getpid()));
    fs::create_directories(d);
    fs::path json = d / name;
    RunResult r = runRaylab("rte " + kCornell + " --size 12x12 --treelets on " + args + " --json " + json.string());
    EXPECT_EQ(r.exitCode, 0) << r.output;
    std::ifstream f(json);
    return f ? nlohmann::json::parse(f) : nlohmann::json::object();
}

TEST(RteBkdCli, JsonNamesTheBuilder) {
    nlohmann::json sah = runJson("", "sah.json"), bvh = runJson("--bkd-builder bvh", "bvh.json");
    nlohmann::json child = runJson("--accel child-bvh", "child.json");
    ASSERT_TRUE(sah.contains("builder") && bvh.contains("builder") && child.contains("builder"));
    EXPECT_EQ(sah["builder"], "bkd-sah");  // the default for B-KD
    EXPECT_EQ(sah["options"]["bkd_builder"], "sah");
    EXPECT_EQ(bvh["builder"], "bvh-sah");
    EXPECT_EQ(bvh["options"]["bkd_builder"], "bvh");
    EXPECT_EQ(child["builder"], "bvh-sah");  // the BVH layouts always come from the BVH build
    // The option reaches the build: the Cornell box's own B-KD tree has 15 nodes, the BVH's 21.
    EXPECT_NE(sah["accel_nodes"], bvh["accel_nodes"]);
    EXPECT_EQ(bvh["accel_nodes"], child["accel_nodes"]);
    EXPECT_EQ(sah["mismatches"], 0);
    EXPECT_EQ(bvh["mismatches"], 0);
}

TEST(RteBkdCli, RejectsAnUnknownBuilder) {
    RunResult r = runRaylab("rte " + kCornell + " --size 8x8 --bkd-builder kd");
    EXPECT_NE(r.exitCode, 0);
    EXPECT_NE(r.output.find("--bkd-builder 'kd'"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("expected sah or bvh"), std::string::npos) << r.output;
}

}  // namespace
