// `raylab list`: the catalog (algorithms, mappings and their kernel configurations, photon searches, ray
// casters, devices), and whether this build has the CUDA back end.
#include <cstdio>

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
}

}  // namespace rl
