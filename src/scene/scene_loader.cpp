#include "scene/scene_loader.h"

#include <filesystem>

#include "scene/builtin_scenes.h"
#include "scene/gltf_loader.h"
#include "scene/mitsuba_loader.h"
#include "scene/obj_loader.h"
#include "scene/pbrt_loader.h"
#include "scene/ply_reader.h"

namespace rl {
namespace {

namespace fs = std::filesystem;

std::string lowerExtension(const std::string& path) {
    std::string e = fs::path(path).extension().string();
    for (char& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
    return e;
}

void loadPlyScene(const std::string& path, Scene& scene) {
    Mesh mesh = readPly(path);
    mesh.name = fs::path(path).stem().string();
    Material m;  // PLY carries no materials: white diffuse, as for OBJ faces without one
    m.diffuse = Vec3(0.8f);
    uint32_t id = scene.addMaterial(m, "default");
    mesh.triangleMaterial.assign(mesh.numTriangles(), id);
    MeshInstance inst;
    inst.mesh = uint32_t(scene.meshes.size());
    scene.meshes.push_back(std::move(mesh));
    scene.instances.push_back(inst);
}

}  // namespace

bool hasEmitters(const Scene& s) {
    if (!s.lights.empty()) return true;
    for (const MeshInstance& i : s.instances) {
        if (i.mesh >= s.meshes.size()) continue;
        if (!isBlack(i.emission)) return true;
        for (const Vec3& e : s.meshes[i.mesh].triangleEmission)
            if (!isBlack(e)) return true;
    }
    for (const SphereShape& sp : s.spheres)
        if (!isBlack(sp.emission)) return true;
    return false;
}

void setDefaultCamera(Scene& scene) {
    Vec3 lo(kInfinity), hi(-kInfinity);
    for (const MeshInstance& inst : scene.instances) {
        if (inst.mesh >= scene.meshes.size()) continue;  // finalize reports it
        for (const Vec3& p : scene.meshes[inst.mesh].positions) {
            Vec3 w = inst.toWorld.transformPoint(p);
            lo = vmin(lo, w), hi = vmax(hi, w);
        }
    }
    for (const SphereShape& s : scene.spheres) {
        lo = vmin(lo, s.center - Vec3(s.radius)), hi = vmax(hi, s.center + Vec3(s.radius));
    }
    Camera& cam = scene.camera;
    if (!(lo.x <= hi.x) || !isFiniteVec(lo) || !isFiniteVec(hi)) {
        cam.setLookDirection(Vec3(0.f), Vec3(0.f, 0.f, -1.f), Vec3(0.f, 1.f, 0.f), 45.f);
        return;
    }
    Vec3 c = (lo + hi) * 0.5f, half = (hi - lo) * 0.5f;
    float tanHalf = tanf(22.5f * kPi / 180.f);
    float aspect = float(cam.width) / float(cam.height);
    // Distance from the front face (z = hi.z) at which its extent fills the 45-degree view.
    float d = maxf(half.x / tanHalf, half.y * aspect / tanHalf);
    if (!(d > 0.f)) d = maxf(length(half), 1.f) / tanHalf;
    cam.setLookDirection(Vec3(c.x, c.y, hi.z + 1.05f * d), Vec3(0.f, 0.f, -1.f), Vec3(0.f, 1.f, 0.f), 45.f);
}

void addDefaultLights(Scene& scene, const std::optional<Vec3>& envRadiance,
                      const std::optional<std::pair<Vec3, Vec3>>& sun) {
    if (envRadiance) {
        Light l;
        l.type = LightType::Constant;
        l.radiance = *envRadiance;
        scene.lights.push_back(l);
    }
    if (sun) {
        if (!(lengthSquared(sun->first) > 0.f) || !isFiniteVec(sun->first))
            throw SceneError("sun direction must be a non-zero finite vector");
        Light l;
        l.type = LightType::Directional;
        l.direction = normalize(sun->first);
        l.radiance = sun->second;
        scene.lights.push_back(l);
    }
}

Scene loadScene(const std::string& spec, const LoadOptions& options) {
    Scene scene;
    if (isBuiltinSceneName(spec)) {
        loadBuiltinScene(spec, scene);
    } else {
        std::error_code ec;
        if (!fs::is_regular_file(spec, ec))
            throw SceneError(spec + ": no such scene file (and not a built-in scene name)");
        std::string ext = lowerExtension(spec);
        if (ext == ".obj")
            loadObj(spec, scene);
        else if (ext == ".ply")
            loadPlyScene(spec, scene);
        else if (ext == ".xml")
            loadMitsuba(spec, scene, options.defines);
        else if (ext == ".gltf" || ext == ".glb")
            loadGltf(spec, scene);
        else if (ext == ".pbrt")
            loadPbrt(spec, scene);
        else
            throw SceneError(spec + ": unknown scene format '" + ext +
                             "' (expected .obj, .ply, .xml, .gltf, .glb or .pbrt)");
        if (scene.name.empty()) scene.name = fs::path(spec).stem().string();
    }
    if (!scene.hasCamera) {
        if (options.requireCamera) throw SceneError(spec + ": the scene defines no camera");
        setDefaultCamera(scene);
    }
    addDefaultLights(scene, options.envRadiance, options.sun);
    if (options.beforeFinalize) options.beforeFinalize(scene);
    try {
        scene.finalize();
    } catch (const SceneError& e) {  // finalize's checks know the mesh or material, not the file
        const std::string what = e.what();
        if (what.rfind(spec, 0) == 0) throw;
        throw SceneError(spec + ": " + what);
    }
    return scene;
}

}  // namespace rl
