// The C++17-clean interface between the SystemC testbench (rte_tb_main.cpp,
// -std=c++17) and the parts that need raylab's C++20 headers
// (rte_tb_case.cpp: scene loading, the RteAccel build, the workloads of
// rte_workload.h, images). Only standard headers and rte_config.h / rte_unit.h.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "rte/rte_config.h"
#include "rte/rte_unit.h"

namespace rl {

struct RteTbOptions {
    std::string scene;  // a scene spec (file or built-in name)
    int width = 16, height = 16;
    std::string accel = "bkd";      // bkd | node-bvh | child-bvh
    std::string shader = "tail";    // tail | continuation
    std::string workload = "ao16";  // ao16 | pt
    uint32_t seed = 0, spp = 1;
    std::vector<float> lookat;  // camera position (3), target (3), optionally up (3); empty: the scene's
    float fov = 0.f;            // horizontal field of view in degrees with lookat (0: 45)
};

// A workload whose output the testbench compares between runs.
class RteTbWorkload : public RteWorkload {
 public:
    virtual std::vector<float> image() const = 0;  // rgb, width * height * 3
    virtual uint64_t raysSubmitted() const = 0;
    virtual uint64_t raysReturned() const = 0;
    // Rays (by submission order) whose ray or result differs from `other`'s, bit for bit.
    virtual uint64_t rayDifferences(const RteTbWorkload& other) const = 0;
};

// A loaded scene, its RteAccel (built for `config`: treelets of config.treeletBytes
// when config.treelets, depth capped for config.maxStackDepth) and workloads over it.
class RteTbCase {
 public:
    RteTbCase(const RteTbOptions& options, const RteConfig& config);  // throws on errors
    ~RteTbCase();
    RteTbCase(const RteTbCase&) = delete;
    RteTbCase& operator=(const RteTbCase&) = delete;

    const RteAccel& accel() const;
    std::string description() const;  // scene, triangles, structure, nodes, treelets, image bytes
    int width() const;
    int height() const;
    std::unique_ptr<RteTbWorkload> makeWorkload() const;  // a fresh workload (same seed every time)
    // The software renderer's image (the same shading with rays cast immediately).
    std::vector<float> softwareImage() const;
    void saveImage(const std::vector<float>& rgb, const std::string& path) const;

 private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace rl
