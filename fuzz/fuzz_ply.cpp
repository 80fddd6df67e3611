// readPly on ascii and binary PLY; the mesh is then placed in a scene and finalized, as loadScene does with a
// .ply file, so that an inconsistent mesh (indices past the vertices) shows up too.
#include <exception>
#include <utility>

#include "fuzz_common.h"
#include "scene/ply_reader.h"
#include "scene/scene.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    rl::fuzz::quiet();
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string path = rl::fuzz::writeFile("input.ply", data, size);
    try {
        rl::Mesh mesh = rl::readPly(path);
        rl::Scene scene;
        scene.meshes.push_back(std::move(mesh));
        scene.finalize();
    } catch (const std::exception& e) {  // SceneError
        rl::fuzz::rejected(e);
    }
    return 0;
}
