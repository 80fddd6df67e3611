// loadObj on OBJ + MTL: the input is written both as input.obj and as input.mtl, so one file can carry geometry
// and materials (each parser skips the other's keywords) and "mtllib input.mtl" reaches the MTL reader; map_Kd
// may name the context's tex.pfm / tex.hdr. The loaded scene is finalized, as loadScene does, and the same file
// goes through loadObjGeometry (the Mitsuba obj shape's path).
#include <exception>

#include "fuzz_common.h"
#include "scene/obj_loader.h"
#include "scene/scene.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    rl::fuzz::quiet();
    rl::fuzz::writeContext();
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string path = rl::fuzz::writeFile("input.obj", data, size);
    rl::fuzz::writeFile("input.mtl", data, size);
    try {
        rl::Scene scene;
        rl::loadObj(path, scene);
        scene.finalize();
        rl::Mesh mesh = rl::loadObjGeometry(path);
    } catch (const std::exception& e) {  // SceneError
        rl::fuzz::rejected(e);
    }
    return 0;
}
