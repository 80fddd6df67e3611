// loadRteConfig (the RTE's --config JSON) followed by validateRteConfig and the round trip through
// rteConfigJson, as `raylab rte --config` does.
#include <exception>

#include "fuzz_common.h"
#include "rte/rte_config.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string path = rl::fuzz::writeFile("input.json", data, size);
    try {
        rl::RteConfig config;
        rl::loadRteConfig(path, config);
        rl::validateRteConfig(config);
        (void)config.onChipStackEntriesPerThread();
        rl::fuzz::writeFile("roundtrip.json", rl::rteConfigJson(config));
        rl::RteConfig again;
        rl::loadRteConfig((rl::fuzz::tempDir() / "roundtrip.json").string(), again);
    } catch (const std::exception& e) {  // std::invalid_argument
        rl::fuzz::rejected(e);
    }
    return 0;
}
