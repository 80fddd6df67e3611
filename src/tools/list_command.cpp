// `raylab list`: the catalog (algorithms, mappings and their kernel configurations, photon searches, ray
// casters, devices), and whether this build has the CUDA back end.
#include <cstdio>
#include <stdexcept>

#include "gpu/cuda_integrators.h"
#include "render/catalog.h"
#include "tools/commands.h"

namespace rl {

void addListCommand(CLI::App& app) {
    CLI::App* cmd =
        app.add_subcommand("list", "The catalog: algorithms, mappings, photon searches, ray casters, devices");
    cmd->callback([]() {
        std::printf("%s", formatCatalog().c_str());
        try {
            std::printf("this machine's CUDA device: %s\n", cudaDeviceDescription().c_str());
        } catch (const DeviceUnavailable& e) {
            std::printf("this machine's CUDA device: none (%s)\n", e.what());
        }
    });
    CLI::App* check = app.add_subcommand(
        "device-check",
        "The CUDA device, driver and runtime, a tiny kernel's result, the mapping kernels' occupancy "
        "(exit 0: ok, 1: the kernel computed a wrong result, 3: no usable CUDA device)");
    check->callback([]() {
        const CudaSelfCheck r = cudaSelfCheck();
        std::printf("%s", r.report.c_str());
        std::fflush(stdout);
        if (!r.ok) throw std::runtime_error("device-check: the tiny kernel's result is wrong");
    });
}

}  // namespace rl
