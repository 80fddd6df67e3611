#include "scene/scene.h"

#include <cmath>
#include <string>

#include "core/log.h"
#include "scene/distribution.h"

namespace rl {

namespace {

bool finiteVec(const Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

std::string vecString(const Vec3& v) {
    return "(" + std::to_string(v.x) + ", " + std::to_string(v.y) + ", " + std::to_string(v.z) + ")";
}

}  // namespace

uint32_t Scene::addMaterial(const Material& m, const std::string& materialName) {
    materials.push_back(m);
    materialNames.push_back(materialName);
    return uint32_t(materials.size() - 1);
}

uint32_t Scene::addTexture(Texture t) {
    textures.push_back(std::move(t));
    return uint32_t(textures.size() - 1);
}

void Scene::finalize() {
    if (finalized_) throw SceneError("scene '" + name + "': finalize() called twice");
    if (materials.empty()) addMaterial(Material{}, "default");
    for (size_t i = 0; i < materials.size(); ++i)
        if (const std::string problem = materialProblem(materials[i]); !problem.empty())
            throw SceneError("material '" + (i < materialNames.size() ? materialNames[i] : std::to_string(i)) +
                             "': " + problem);

    // A scene with no instances but meshes places each mesh once.
    if (instances.empty())
        for (uint32_t i = 0; i < meshes.size(); ++i) instances.push_back(MeshInstance{i, Mat4{}, -1, Vec3(0.f), false});

    // Flatten instances: world-space vertices, per-triangle material and light.
    bool anyNormals = false, anyUvs = false;
    for (const MeshInstance& inst : instances) {
        if (inst.mesh >= meshes.size())
            throw SceneError("scene '" + name + "': instance references missing mesh " + std::to_string(inst.mesh));
        anyNormals |= !meshes[inst.mesh].normals.empty();
        anyUvs |= !meshes[inst.mesh].uvs.empty();
    }
    for (const MeshInstance& inst : instances) {
        const Mesh& mesh = meshes[inst.mesh];
        if (!mesh.normals.empty() && mesh.normals.size() != mesh.positions.size())
            throw SceneError("mesh '" + mesh.name + "': " + std::to_string(mesh.normals.size()) + " normals for " +
                             std::to_string(mesh.positions.size()) + " vertices");
        if (!mesh.uvs.empty() && mesh.uvs.size() != mesh.positions.size())
            throw SceneError("mesh '" + mesh.name + "': uv count differs from vertex count");
        if (mesh.indices.size() % 3 != 0)
            throw SceneError("mesh '" + mesh.name + "': index count is not a multiple of 3");
        if (mesh.triangleMaterial.size() != mesh.numTriangles() && !mesh.triangleMaterial.empty())
            throw SceneError("mesh '" + mesh.name + "': per-triangle material count differs from triangle count");
        if (inst.materialOverride >= int32_t(materials.size()))
            throw SceneError("mesh '" + mesh.name + "': material override out of range");

        // Normals transform with the inverse transpose; for the affine matrices
        // loaders produce, the cofactor matrix is proportional to it.
        const auto& m = inst.toWorld.m;
        Mat4 cof;
        cof.m[0][0] = m[1][1] * m[2][2] - m[1][2] * m[2][1];
        cof.m[0][1] = m[1][2] * m[2][0] - m[1][0] * m[2][2];
        cof.m[0][2] = m[1][0] * m[2][1] - m[1][1] * m[2][0];
        cof.m[1][0] = m[0][2] * m[2][1] - m[0][1] * m[2][2];
        cof.m[1][1] = m[0][0] * m[2][2] - m[0][2] * m[2][0];
        cof.m[1][2] = m[0][1] * m[2][0] - m[0][0] * m[2][1];
        cof.m[2][0] = m[0][1] * m[1][2] - m[0][2] * m[1][1];
        cof.m[2][1] = m[0][2] * m[1][0] - m[0][0] * m[1][2];
        cof.m[2][2] = m[0][0] * m[1][1] - m[0][1] * m[1][0];
        float det = m[0][0] * cof.m[0][0] + m[0][1] * cof.m[0][1] + m[0][2] * cof.m[0][2];
        if (!(std::fabs(det) > 0.f) || !std::isfinite(det))
            throw SceneError("mesh '" + mesh.name + "': singular or non-finite instance transform");

        uint32_t base = uint32_t(flatPositions_.size());
        for (size_t v = 0; v < mesh.positions.size(); ++v) {
            if (!finiteVec(mesh.positions[v]))
                throw SceneError("mesh '" + mesh.name + "': vertex " + std::to_string(v) + " is not finite " +
                                 vecString(mesh.positions[v]));
            flatPositions_.push_back(inst.toWorld.transformPoint(mesh.positions[v]));
            if (anyNormals) {
                Vec3 n(0.f);
                if (!mesh.normals.empty()) {
                    if (!finiteVec(mesh.normals[v]))
                        throw SceneError("mesh '" + mesh.name + "': normal " + std::to_string(v) + " is not finite");
                    // (M^-1)^T n = C n / det, C the cofactor matrix.
                    Vec3 src = mesh.normals[v];
                    n = Vec3(cof.m[0][0] * src.x + cof.m[0][1] * src.y + cof.m[0][2] * src.z,
                             cof.m[1][0] * src.x + cof.m[1][1] * src.y + cof.m[1][2] * src.z,
                             cof.m[2][0] * src.x + cof.m[2][1] * src.y + cof.m[2][2] * src.z) /
                        det;
                    float len = length(n);
                    n = len > 0.f ? n * ((inst.flipNormals ? -1.f : 1.f) / len) : Vec3(0.f);
                }
                flatNormals_.push_back(n);
            }
            if (anyUvs) flatUvs_.push_back(mesh.uvs.empty() ? Vec2(0.f, 0.f) : mesh.uvs[v]);
        }
        for (uint32_t t = 0; t < mesh.numTriangles(); ++t) {
            uint32_t i0 = mesh.indices[3 * t], i1 = mesh.indices[3 * t + 1], i2 = mesh.indices[3 * t + 2];
            if (i0 >= mesh.positions.size() || i1 >= mesh.positions.size() || i2 >= mesh.positions.size())
                throw SceneError("mesh '" + mesh.name + "': triangle " + std::to_string(t) +
                                 " references a vertex out of range");
            Vec3 a = flatPositions_[base + i0], b = flatPositions_[base + i1], c = flatPositions_[base + i2];
            Vec3 area2 = cross(b - a, c - a);
            if (!(length(area2) > 0.f)) {
                ++droppedTriangles;  // degenerate: no area, no normal; cannot be hit or sampled
                continue;
            }
            if (inst.flipNormals) swapValues(i1, i2);
            flatIndices_.push_back(base + i0);
            flatIndices_.push_back(base + i1);
            flatIndices_.push_back(base + i2);
            uint32_t mat = inst.materialOverride >= 0 ? uint32_t(inst.materialOverride)
                                                      : (mesh.triangleMaterial.empty() ? 0u : mesh.triangleMaterial[t]);
            if (mat >= materials.size())
                throw SceneError("mesh '" + mesh.name + "': triangle " + std::to_string(t) + " uses material " +
                                 std::to_string(mat) + " of " + std::to_string(materials.size()));
            flatTriangleMaterial_.push_back(mat);
            Vec3 emission = !isBlack(inst.emission)
                                ? inst.emission
                                : (mesh.triangleEmission.empty() ? Vec3(0.f) : mesh.triangleEmission[t]);
            if (!finiteVec(emission) || minComponent(emission) < 0.f)
                throw SceneError("mesh '" + mesh.name + "': invalid emission " + vecString(emission));
            int32_t lightId = -1;
            if (!isBlack(emission)) {
                Light l;
                l.type = LightType::Triangle;
                l.radiance = emission;
                l.p0 = flatPositions_[base + i0];
                l.e1 = flatPositions_[base + i1] - l.p0;
                l.e2 = flatPositions_[base + i2] - l.p0;
                Vec3 c2 = cross(l.e1, l.e2);
                l.area = 0.5f * length(c2);
                l.normal = normalize(c2);
                l.shape = uint32_t(flatIndices_.size() / 3 - 1);
                lightId = int32_t(flatLights_.size());
                flatLights_.push_back(l);
            }
            flatTriangleLight_.push_back(lightId);
        }
    }
    if (droppedTriangles > 0)
        warn("scene '" + name + "': dropped " + std::to_string(droppedTriangles) + " degenerate triangle(s)");

    for (const SphereShape& s : spheres) {
        if (!finiteVec(s.center) || !(s.radius > 0.f) || !std::isfinite(s.radius))
            throw SceneError("scene '" + name + "': invalid sphere at " + vecString(s.center));
        if (s.material >= materials.size()) throw SceneError("scene '" + name + "': sphere material out of range");
        Sphere fs{s.center, s.radius, s.material, -1};
        if (!isBlack(s.emission)) {
            Light l;
            l.type = LightType::Sphere;
            l.radiance = s.emission;
            l.position = s.center;
            l.radius = s.radius;
            l.area = 4.f * kPi * s.radius * s.radius;
            l.shape = uint32_t(flatSpheres_.size());
            fs.light = int32_t(flatLights_.size());
            flatLights_.push_back(l);
        }
        flatSpheres_.push_back(fs);
    }

    // Bounds of all geometry (the camera is not included: it may be far outside).
    boundsMin_ = Vec3(kInfinity);
    boundsMax_ = Vec3(-kInfinity);
    for (uint32_t idx : flatIndices_) {
        boundsMin_ = vmin(boundsMin_, flatPositions_[idx]);
        boundsMax_ = vmax(boundsMax_, flatPositions_[idx]);
    }
    for (const Sphere& s : flatSpheres_) {
        boundsMin_ = vmin(boundsMin_, s.center - Vec3(s.radius));
        boundsMax_ = vmax(boundsMax_, s.center + Vec3(s.radius));
    }
    if (flatIndices_.empty() && flatSpheres_.empty()) boundsMin_ = boundsMax_ = Vec3(0.f);

    // Textures: one texel pool.
    for (const Texture& t : textures) {
        if (t.rgb.size() != size_t(t.width) * t.height * 3 || t.width == 0 || t.height == 0)
            throw SceneError("texture '" + t.name + "': size does not match its data");
        textureViews_.push_back(TextureView{t.width, t.height, uint32_t(texels_.size())});
        texels_.insert(texels_.end(), t.rgb.begin(), t.rgb.end());
    }
    for (const Material& m : materials)
        if (m.diffuseTexture >= int32_t(textures.size()))
            throw SceneError("scene '" + name + "': material references missing texture");

    // Non-area lights follow the area lights.
    for (Light l : lights) {
        if (!finiteVec(l.radiance) || minComponent(l.radiance) < 0.f)
            throw SceneError("scene '" + name + "': light with invalid radiance " + vecString(l.radiance));
        if (l.type == LightType::Triangle || l.type == LightType::Sphere)
            throw SceneError("scene '" + name + "': area lights must be given as emissive shapes");
        if (l.type == LightType::EnvMap) {
            if (l.envTexture < 0 || l.envTexture >= int32_t(textures.size()))
                throw SceneError("scene '" + name + "': environment map light without a texture");
            l.envDistOffset = appendEnvMapDistribution(textures[l.envTexture], distributionData_);
        }
        if (l.type == LightType::Directional || l.type == LightType::Spot) l.direction = normalize(l.direction);
        if (l.type == LightType::Constant || l.type == LightType::EnvMap)
            backgroundLights_.push_back(uint32_t(flatLights_.size()));
        flatLights_.push_back(l);
    }
    if (flatLights_.empty()) warn("scene '" + name + "' has no light: the image will be black");
    assignPowerSelection(flatLights_, textures,
                         maxf(0.5f * length(boundsMax_ - boundsMin_), 1e-6f));  // view()'s radius
    finalized_ = true;
}

SceneView Scene::view() const {
    SceneView v;
    v.positions = flatPositions_.data();
    v.normals = flatNormals_.empty() ? nullptr : flatNormals_.data();
    v.uvs = flatUvs_.empty() ? nullptr : flatUvs_.data();
    v.indices = flatIndices_.data();
    v.triangleMaterial = flatTriangleMaterial_.data();
    v.triangleLight = flatTriangleLight_.data();
    v.numTriangles = numTriangles();
    v.spheres = flatSpheres_.data();
    v.numSpheres = uint32_t(flatSpheres_.size());
    v.materials = materials.data();
    v.numMaterials = uint32_t(materials.size());
    v.lights = flatLights_.data();
    v.numLights = uint32_t(flatLights_.size());
    v.backgroundLights = backgroundLights_.data();
    v.numBackgroundLights = uint32_t(backgroundLights_.size());
    v.textures = textureViews_.data();
    v.texels = texels_.data();
    v.distributionData = distributionData_.data();
    v.camera = camera;
    v.boundsMin = boundsMin_;
    v.boundsMax = boundsMax_;
    v.sceneCenter = (boundsMin_ + boundsMax_) * 0.5f;
    v.sceneRadius = maxf(0.5f * length(boundsMax_ - boundsMin_), 1e-6f);
    return v;
}

}  // namespace rl
