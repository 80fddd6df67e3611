// loadMitsuba on Mitsuba 3 XML; shapes and textures may name the context's mesh.obj, mesh.ply, tex.pfm and
// tex.hdr (fuzz_common.h), so that the loader's references to files are followed. The scene is then finalized.
#include <exception>

#include "fuzz_common.h"
#include "scene/mitsuba_loader.h"
#include "scene/scene.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    rl::fuzz::quiet();
    rl::fuzz::writeContext();
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string path = rl::fuzz::writeFile("input.xml", data, size);
    try {
        rl::Scene scene;
        rl::loadMitsuba(path, scene);
        scene.finalize();
    } catch (const std::exception& e) {  // SceneError
        rl::fuzz::rejected(e);
    }
    return 0;
}
