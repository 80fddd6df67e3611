#include "scene/builtin_scenes.h"

#include <cerrno>
#include <cstdlib>
#include <map>
#include <utility>

namespace rl {
namespace {

// Triangle soup: three fresh vertices per triangle keep SCENE.md's vertex order.
struct SoupBuilder {
    Mesh mesh;
    void add(Vec3 a, Vec3 b, Vec3 c, uint32_t material, Vec3 emission = Vec3(0.f)) {
        for (const Vec3& p : {a, b, c}) {
            mesh.indices.push_back(uint32_t(mesh.positions.size()));
            mesh.positions.push_back(p);
        }
        mesh.triangleMaterial.push_back(material);
        mesh.triangleEmission.push_back(emission);
    }
};

Material diffuseMaterial(Vec3 albedo) {
    Material m;
    m.type = BsdfType::Diffuse;
    m.diffuse = albedo;
    return m;
}

// SmallVCM's materials, added on first use.
class SmallVcmMaterials {
 public:
    explicit SmallVcmMaterials(Scene& s) : scene_(s) {}
    uint32_t get(const std::string& name) {
        auto it = ids_.find(name);
        if (it != ids_.end()) return it->second;
        Material m;
        if (name == "glossy floor") {
            m.type = BsdfType::Phong;
            m.diffuse = Vec3(0.1f);
            m.specular = Vec3(0.7f);
            m.exponent = 90.f;
        } else if (name == "blue diffuse") {
            m = diffuseMaterial(Vec3(0.156863f, 0.172549f, 0.803922f));
        } else if (name == "green diffuse") {
            m = diffuseMaterial(Vec3(0.156863f, 0.803922f, 0.172549f));
        } else if (name == "red diffuse") {
            m = diffuseMaterial(Vec3(0.803922f, 0.152941f, 0.152941f));
        } else if (name == "white diffuse") {
            m = diffuseMaterial(Vec3(0.803922f));
        } else if (name == "light") {
            // SmallVCM's emitters absorb: its integrators end a path on a light.
            m = diffuseMaterial(Vec3(0.f));
        } else if (name == "mirror") {
            m.type = BsdfType::Mirror;
            m.specular = Vec3(1.f);
        } else {  // glass
            m.type = BsdfType::Dielectric;
            m.eta = 1.6f;
            m.specular = Vec3(1.f);
            m.transmittance = Vec3(1.f);
        }
        m.twoSided = 1;
        return ids_[name] = scene_.addMaterial(m, name);
    }

 private:
    Scene& scene_;
    std::map<std::string, uint32_t> ids_;
};

void buildSmallVcm(int id, Scene& scene) {
    static const char* names[4] = {
        "glossy floor, small spheres, sun", "glossy floor, large mirror sphere, ceiling light",
        "glossy floor, small spheres, point light", "glossy floor, small spheres, background"};
    scene.name = "smallvcm:" + std::to_string(id) + " (" + names[id] + ")";
    SmallVcmMaterials mat(scene);
    const Vec3 cb[8] = {{-1.27029f, 1.30455f, -1.28002f},  {1.28975f, 1.30455f, -1.28002f},
                        {1.28975f, 1.30455f, 1.28002f},    {-1.27029f, 1.30455f, 1.28002f},
                        {-1.27029f, -1.25549f, -1.28002f}, {1.28975f, -1.25549f, -1.28002f},
                        {1.28975f, -1.25549f, 1.28002f},   {-1.27029f, -1.25549f, 1.28002f}};
    SoupBuilder soup;
    soup.mesh.name = "cornell box";
    uint32_t floor = mat.get("glossy floor"), back = mat.get("blue diffuse"), white = mat.get("white diffuse");
    uint32_t left = mat.get("green diffuse"), right = mat.get("red diffuse");
    soup.add(cb[0], cb[4], cb[5], floor), soup.add(cb[5], cb[1], cb[0], floor);
    soup.add(cb[0], cb[1], cb[2], back), soup.add(cb[2], cb[3], cb[0], back);
    soup.add(cb[2], cb[6], cb[7], white), soup.add(cb[7], cb[3], cb[2], white);
    soup.add(cb[3], cb[7], cb[4], left), soup.add(cb[4], cb[0], cb[3], left);
    soup.add(cb[1], cb[5], cb[6], right), soup.add(cb[6], cb[2], cb[1], right);

    if (id != 2) {  // the light box hanging under the ceiling
        const Vec3 lb[8] = {{-0.25f, 0.25f, 1.26002f}, {0.25f, 0.25f, 1.26002f},   {0.25f, 0.25f, 1.28002f},
                            {-0.25f, 0.25f, 1.28002f}, {-0.25f, -0.25f, 1.26002f}, {0.25f, -0.25f, 1.26002f},
                            {0.25f, -0.25f, 1.28002f}, {-0.25f, -0.25f, 1.28002f}};
        soup.add(lb[0], lb[2], lb[1], white), soup.add(lb[2], lb[0], lb[3], white);
        soup.add(lb[3], lb[4], lb[7], white), soup.add(lb[4], lb[3], lb[0], white);
        soup.add(lb[1], lb[6], lb[5], white), soup.add(lb[6], lb[1], lb[2], white);
        soup.add(lb[4], lb[5], lb[6], white), soup.add(lb[6], lb[7], lb[4], white);
        // Bottom face: this vertex order gives cross(p1 - p0, p2 - p0) along -z, i.e. emission downward.
        Vec3 e = id == 1 ? Vec3(25.03329895614464f) : Vec3(0.f);
        uint32_t bottom = id == 1 ? mat.get("light") : white;
        soup.add(lb[0], lb[5], lb[4], bottom, e), soup.add(lb[5], lb[0], lb[1], bottom, e);
    }
    if (id != 1) soup.mesh.triangleEmission.clear();
    MeshInstance box;
    box.mesh = uint32_t(scene.meshes.size());
    scene.meshes.push_back(std::move(soup.mesh));
    scene.instances.push_back(box);

    if (id == 1) {
        Vec3 c = (cb[0] + cb[1] + cb[4] + cb[5]) * 0.25f + Vec3(0.f, 0.f, 0.8f);
        scene.spheres.push_back(SphereShape{c, 0.8f, mat.get("mirror"), Vec3(0.f)});
    } else {
        Vec3 wl = (cb[0] + cb[4]) * 0.5f + Vec3(0.f, 0.f, 0.5f), wr = (cb[1] + cb[5]) * 0.5f + Vec3(0.f, 0.f, 0.5f);
        float l = wr.x - wl.x;
        scene.spheres.push_back(SphereShape{wl + Vec3(2.f * l / 7.f, 0.f, 0.f), 0.5f, mat.get("mirror"), Vec3(0.f)});
        scene.spheres.push_back(SphereShape{wr - Vec3(2.f * l / 7.f, 0.f, 0.f), 0.5f, mat.get("glass"), Vec3(0.f)});
    }

    Light light;
    if (id == 0) {
        light.type = LightType::Directional;
        light.direction = normalize(Vec3(-1.f, 1.5f, -1.f));
        light.radiance = Vec3(10.f, 4.f, 0.f);
    } else if (id == 2) {
        light.type = LightType::Point;
        light.position = Vec3(0.f, -0.5f, 1.f);
        light.radiance = Vec3(70.f * kInvFourPi);
    } else if (id == 3) {
        light.type = LightType::Constant;
        light.radiance = Vec3(135.f, 206.f, 250.f) / 255.f;
    }
    if (id != 1) scene.lights.push_back(light);

    scene.camera.width = scene.camera.height = 512;
    scene.camera.setLookDirection(Vec3(-0.0439815f, -4.12529f, 0.222539f), Vec3(0.00688625f, 0.998505f, -0.0542161f),
                                  Vec3(3.73896e-4f, 0.0542148f, 0.998529f), 45.f);
    scene.hasCamera = true;
    scene.maxDepth = 10;
}

// Thesis Figure 4.8 (lines 4476-4479): "the Cornell Box with walls that have an albedo of 0.99". SmallVCM's
// box with the ceiling light (smallvcm:1), every diffuse and glossy surface made grey diffuse of `albedo`;
// the mirror sphere stays. Light paths are long, which is what biases the original stochastic hash grid.
void buildAlbedoBox(float albedo, const std::string& spec, Scene& scene) {
    buildSmallVcm(1, scene);
    scene.name = spec;
    for (Material& m : scene.materials)
        if ((m.type == BsdfType::Diffuse && maxComponent(m.diffuse) > 0.f) || m.type == BsdfType::Phong) {
            Material grey = diffuseMaterial(Vec3(albedo));
            grey.twoSided = m.twoSided;
            m = grey;
        }
}

// The number after "name:" in [0, 1] (`open`: 1 excluded), or a SceneError naming the scene.
float albedoOf(const std::string& spec, size_t prefix, bool open) {
    const char* s = spec.c_str() + prefix;
    char* end = nullptr;
    errno = 0;
    float a = std::strtof(s, &end);
    if (end == s || *end != '\0' || errno != 0 || !(a >= 0.f && (open ? a < 1.f : a <= 1.f)))
        throw SceneError("bad built-in scene '" + spec + "': the albedo must be a number in [0, 1" +
                         (open ? ")" : "]"));
    return a;
}

void buildFurnace(float albedo, const std::string& spec, Scene& scene) {
    scene.name = spec;
    Material m = diffuseMaterial(Vec3(albedo));
    m.twoSided = 1;
    uint32_t id = scene.addMaterial(m, "furnace wall");
    Mesh cube = makeCubeMesh();
    cube.name = "furnace";
    for (size_t t = 0; t < cube.indices.size(); t += 3) std::swap(cube.indices[t + 1], cube.indices[t + 2]);
    cube.triangleMaterial.assign(cube.numTriangles(), id);
    scene.meshes.push_back(std::move(cube));
    MeshInstance inst;
    inst.mesh = uint32_t(scene.meshes.size() - 1);
    inst.emission = Vec3(1.f);  // front sides (reversed winding) face the inside
    scene.instances.push_back(inst);
    scene.camera.width = scene.camera.height = 256;
    scene.camera.setLookDirection(Vec3(0.f), Vec3(0.f, 0.f, -1.f), Vec3(0.f, 1.f, 0.f), 90.f);
    scene.hasCamera = true;
}

}  // namespace

const std::vector<BuiltinSceneInfo>& builtinScenes() {
    static const std::vector<BuiltinSceneInfo> list = {
        {"smallvcm:0", "SmallVCM Cornell box: glossy floor, mirror + glass spheres, sun"},
        {"smallvcm:1", "SmallVCM Cornell box: glossy floor, large mirror sphere, ceiling area light"},
        {"smallvcm:2", "SmallVCM Cornell box: glossy floor, mirror + glass spheres, point light"},
        {"smallvcm:3", "SmallVCM Cornell box: glossy floor, mirror + glass spheres, constant sky"},
        {"furnace[:albedo]",
         "white furnace: closed diffuse cube (albedo, default 0.5) emitting 1 inside; "
         "exact radiance 1 / (1 - albedo)"},
        {"albedo-box[:albedo]",
         "smallvcm:1 with every wall grey diffuse of albedo (default 0.99): thesis Figure 4.8's Cornell box"},
    };
    return list;
}

bool isBuiltinSceneName(const std::string& spec) {
    return spec.rfind("smallvcm:", 0) == 0 || spec == "smallvcm" || spec == "furnace" ||
           spec.rfind("furnace:", 0) == 0 || spec == "albedo-box" || spec.rfind("albedo-box:", 0) == 0;
}

void loadBuiltinScene(const std::string& spec, Scene& scene) {
    if (spec.rfind("smallvcm", 0) == 0) {
        std::string v = spec.size() > 9 ? spec.substr(9) : "";
        if (v.size() != 1 || v[0] < '0' || v[0] > '3')
            throw SceneError("unknown built-in scene '" + spec + "' (use smallvcm:0 .. smallvcm:3)");
        buildSmallVcm(v[0] - '0', scene);
        return;
    }
    if (spec == "furnace") return buildFurnace(0.5f, "furnace:0.5", scene);
    if (spec.rfind("furnace:", 0) == 0) return buildFurnace(albedoOf(spec, 8, false), spec, scene);
    if (spec == "albedo-box") return buildAlbedoBox(0.99f, "albedo-box:0.99", scene);
    if (spec.rfind("albedo-box:", 0) == 0) return buildAlbedoBox(albedoOf(spec, 11, true), spec, scene);
    throw SceneError("unknown built-in scene '" + spec + "'");
}

Mesh makeRectangleMesh() {
    Mesh m;
    m.name = "rectangle";
    m.positions = {{-1.f, -1.f, 0.f}, {1.f, -1.f, 0.f}, {1.f, 1.f, 0.f}, {-1.f, 1.f, 0.f}};
    // Mitsuba's uv = ((x + 1) / 2, (y + 1) / 2) with v pointing down the image; raylab's v points up.
    m.uvs = {{0.f, 1.f}, {1.f, 1.f}, {1.f, 0.f}, {0.f, 0.f}};
    m.indices = {0, 1, 2, 2, 3, 0};
    m.triangleMaterial = {0, 0};
    return m;
}

Mesh makeCubeMesh() {
    Mesh m;
    m.name = "cube";
    for (int axis = 0; axis < 3; ++axis)
        for (float s : {1.f, -1.f}) {
            // Tangents u, v with cross(u, v) = outward normal s * e_axis.
            Vec3 n(0.f), u(0.f), v(0.f);
            n[axis] = s;
            u[(axis + (s > 0 ? 1 : 2)) % 3] = 1.f;
            v[(axis + (s > 0 ? 2 : 1)) % 3] = 1.f;
            uint32_t base = uint32_t(m.positions.size());
            m.positions.push_back(n - u - v), m.uvs.push_back({0.f, 0.f});
            m.positions.push_back(n + u - v), m.uvs.push_back({1.f, 0.f});
            m.positions.push_back(n + u + v), m.uvs.push_back({1.f, 1.f});
            m.positions.push_back(n - u + v), m.uvs.push_back({0.f, 1.f});
            for (uint32_t k : {0u, 1u, 2u, 2u, 3u, 0u}) m.indices.push_back(base + k);
        }
    m.triangleMaterial.assign(m.numTriangles(), 0);
    return m;
}

Mesh makeDiskMesh(int segments) {
    Mesh m;
    m.name = "disk";
    m.positions.push_back(Vec3(0.f));
    for (int i = 0; i < segments; ++i) {
        float phi = kTwoPi * float(i) / float(segments);
        m.positions.push_back(Vec3(cosf(phi), sinf(phi), 0.f));
    }
    for (int i = 0; i < segments; ++i) {
        m.indices.push_back(0);
        m.indices.push_back(uint32_t(1 + i));
        m.indices.push_back(uint32_t(1 + (i + 1) % segments));
    }
    m.triangleMaterial.assign(m.numTriangles(), 0);
    return m;
}

}  // namespace rl
