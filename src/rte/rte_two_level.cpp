// Builds the two levels: bottom trees over object-space meshes, then the top
// tree over world triangles and instance boxes (the bottom root box's corners
// transformed), with each instance a leaf of its own; and the same from a
// Scene's placements, with the flattened view's triangle ids.
#include "rte/rte_two_level.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>

namespace rl {
namespace {

// Inverse of the affine part of m as 3 rows of 4 (rotation/scale and translation).
void invertAffine(const Mat4& m, float out[3][4]) {
    const float(*a)[4] = m.m;
    float det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
                a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
    if (det == 0.f || !isFiniteF(det)) throw std::invalid_argument("RTE instance transform is singular");
    float inv = 1.f / det;
    float r[3][3] = {{a[1][1] * a[2][2] - a[1][2] * a[2][1], a[0][2] * a[2][1] - a[0][1] * a[2][2],
                      a[0][1] * a[1][2] - a[0][2] * a[1][1]},
                     {a[1][2] * a[2][0] - a[1][0] * a[2][2], a[0][0] * a[2][2] - a[0][2] * a[2][0],
                      a[0][2] * a[1][0] - a[0][0] * a[1][2]},
                     {a[1][0] * a[2][1] - a[1][1] * a[2][0], a[0][1] * a[2][0] - a[0][0] * a[2][1],
                      a[0][0] * a[1][1] - a[0][1] * a[1][0]}};
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) out[i][j] = r[i][j] * inv;
        out[i][3] = -(out[i][0] * a[0][3] + out[i][1] * a[1][3] + out[i][2] * a[2][3]);
    }
}

// Both levels come from the builder of a one-level image of `kind` (options.bkdBuilder for B-KD).
RteTree buildBottom(const RteMesh& mesh, RteAccelKind kind, const RteBuildOptions& options) {
    SceneView v;
    v.positions = mesh.positions, v.indices = mesh.indices, v.numTriangles = mesh.numTriangles;
    return buildRteTreeFor(v, kind, options);
}

// One placement of Scene::instances as finalize() flattened it: it appends the placement's vertices, then its
// kept (non-degenerate) triangles, so these are a contiguous id range indexing the placement's vertex range.
struct Placement {
    uint32_t vertexBase = 0, firstId = 0, count = 0;
};
std::vector<Placement> placementsOf(const Scene& scene) {
    if (!scene.finalized()) throw std::invalid_argument("RTE two-level: the scene is not finalized");
    const std::vector<uint32_t>& fi = scene.flatIndices_;
    const uint32_t n = scene.numTriangles();
    std::vector<Placement> out;
    uint32_t base = 0, id = 0;
    for (const MeshInstance& inst : scene.instances) {
        const uint32_t nv = uint32_t(scene.meshes.at(inst.mesh).positions.size());
        Placement p{base, id, 0};
        while (id < n && fi[3 * size_t(id)] >= base && fi[3 * size_t(id)] < base + nv) ++id;
        p.count = id - p.firstId, base += nv;
        out.push_back(p);
    }
    if (id != n || base != scene.flatPositions_.size())
        throw std::logic_error("RTE two-level: the scene's flattened arrays do not follow its instances");
    return out;
}

// Placements with triangles, per mesh.
std::vector<uint32_t> timesPlaced(const Scene& scene, const std::vector<Placement>& ps) {
    std::vector<uint32_t> placed(scene.meshes.size(), 0);
    for (size_t j = 0; j < ps.size(); ++j) placed[scene.instances[j].mesh] += ps[j].count > 0;
    return placed;
}

}  // namespace

RteAccel buildRteTwoLevel(const SceneView& world, const std::vector<RteMesh>& meshes,
                          const std::vector<RteInstance>& instances, RteAccelKind kind, const RteBuildOptions& options,
                          const uint32_t* worldIds) {
    if (world.numSpheres != 0) throw std::invalid_argument("RTE structures hold triangles only");
    std::vector<RteTree> bottom(meshes.size());
    for (size_t k = 0; k < meshes.size(); ++k) bottom[k] = buildBottom(meshes[k], kind, options);
    uint32_t nw = world.numTriangles;
    size_t items = nw + instances.size();
    std::vector<Vec3> lo(items), hi(items);
    std::vector<uint8_t> alone(items, 0);
    for (uint32_t i = 0; i < nw; ++i) {
        Vec3 p0 = world.positions[world.indices[3 * i]], p1 = world.positions[world.indices[3 * i + 1]];
        Vec3 p2 = world.positions[world.indices[3 * i + 2]];
        lo[i] = vmin(p0, vmin(p1, p2)), hi[i] = vmax(p0, vmax(p1, p2));
    }
    std::vector<RteInstanceRecord> records(instances.size());
    for (size_t i = 0; i < instances.size(); ++i) {
        const RteInstance& inst = instances[i];
        if (inst.mesh >= meshes.size()) throw std::invalid_argument("RTE instance of a missing mesh");
        const RteBuildNode& root = bottom[inst.mesh].nodes[0];
        Vec3 l(kInfinity), h(-kInfinity);
        for (int c = 0; c < 8; ++c) {
            Vec3 p((c & 1) ? root.hi.x : root.lo.x, (c & 2) ? root.hi.y : root.lo.y, (c & 4) ? root.hi.z : root.lo.z);
            Vec3 q = inst.toWorld.transformPoint(p);
            l = vmin(l, q), h = vmax(h, q);
        }
        // Widened by a few ulps: the box must hold the transformed triangles whatever the rounding.
        Vec3 pad = vmax(vabs(l), vabs(h)) * 1e-6f;
        lo[nw + i] = l - pad, hi[nw + i] = h + pad, alone[nw + i] = 1;
        invertAffine(inst.toWorld, records[i].objectFromWorld);
        records[i].part = 1 + inst.mesh, records[i].firstId = inst.firstId;
    }
    RteTree top = kind == RteAccelKind::BKd && options.bkdBuilder == RteBkdBuilder::Sah
                      ? buildRteBkdTreeFromBoxes(lo, hi, alone, options)
                      : buildRteTreeFromBoxes(lo, hi, alone, options);
    // The unit's one stack holds a top path and a bottom path (up to depth - 1 entries each): cap the bottom
    // trees so that both fit the maxDepth - 1 entries a single tree of the cap would need. Deeper ranges become
    // leaves; the root box, and so the instance boxes above, stay the same.
    const int bottomCap = std::min(options.maxDepth, kRteMaxDepth) + 1 - top.depth;
    for (size_t k = 0; k < meshes.size(); ++k) {
        if (instances.empty() || bottom[k].depth <= bottomCap) continue;
        RteBuildOptions capped = options;
        capped.maxDepth = std::max(bottomCap, 1);
        bottom[k] = buildBottom(meshes[k], kind, capped);
    }
    std::vector<RteLayoutPart> parts{{&top, world.positions, world.indices, nw}};
    for (size_t k = 0; k < meshes.size(); ++k)
        parts.push_back({&bottom[k], meshes[k].positions, meshes[k].indices, meshes[k].numTriangles});
    RteAccel a = serializeRteParts(parts, records, kind, options);
    // The top tree's records come first and hold their item index: map it to the caller's ids.
    if (worldIds)
        for (uint32_t r = 0; r < nw; ++r) {
            uint32_t addr = a.triAddress(r) + 12;
            uint32_t id = worldIds[rteLoadU32(a.bytes.data(), addr)];
            std::memcpy(a.bytes.data() + addr, &id, 4);
        }
    return a;
}

bool rteSceneHasInstancing(const Scene& scene) {
    const std::vector<uint32_t> placed = timesPlaced(scene, placementsOf(scene));
    return std::any_of(placed.begin(), placed.end(), [](uint32_t n) { return n > 1; });
}

RteSceneTwoLevel buildRteSceneTwoLevel(const Scene& scene, RteAccelKind kind, const RteBuildOptions& options) {
    const std::vector<Placement> ps = placementsOf(scene);
    const std::vector<uint32_t> placed = timesPlaced(scene, ps);
    if (!scene.flatSpheres_.empty()) throw std::invalid_argument("RTE structures hold triangles only");
    const uint32_t* fi = scene.flatIndices_.data();
    std::vector<uint32_t> worldIdx, worldIds, bottomMesh;
    std::vector<std::vector<uint32_t>> bottomIdx;  // per bottom tree, object-space (mesh-local) vertex indices
    std::vector<RteInstance> instances;
    for (size_t j = 0; j < ps.size(); ++j) {
        const Placement& p = ps[j];
        const uint32_t mesh = scene.instances[j].mesh, *tri = fi + 3 * size_t(p.firstId);
        if (placed[mesh] < 2) {  // placed once: world triangles, bit for bit the flattened ones
            worldIdx.insert(worldIdx.end(), tri, tri + 3 * size_t(p.count));
            for (uint32_t k = 0; k < p.count; ++k) worldIds.push_back(p.firstId + k);
            continue;
        }
        if (p.count == 0) continue;
        // The kept triangles with finalize's vertex order (flip_normals swaps two): placements of one mesh
        // share a bottom tree unless these differ (a flipped placement, a triangle degenerate in one only).
        std::vector<uint32_t> local(tri, tri + 3 * size_t(p.count));
        for (uint32_t& v : local) v -= p.vertexBase;
        uint32_t b = 0;
        while (b < bottomIdx.size() && !(bottomMesh[b] == mesh && bottomIdx[b] == local)) ++b;
        if (b == bottomIdx.size()) bottomMesh.push_back(mesh), bottomIdx.push_back(std::move(local));
        instances.push_back({b, scene.instances[j].toWorld, p.firstId});
    }
    std::vector<RteMesh> meshes;
    for (size_t b = 0; b < bottomIdx.size(); ++b)
        meshes.push_back(
            {scene.meshes[bottomMesh[b]].positions.data(), bottomIdx[b].data(), uint32_t(bottomIdx[b].size() / 3)});
    SceneView world;
    world.positions = scene.flatPositions_.data(), world.indices = worldIdx.data();
    world.numTriangles = uint32_t(worldIds.size());
    RteSceneTwoLevel r;
    r.accel = buildRteTwoLevel(world, meshes, instances, kind, options, worldIds.data());
    r.bottomTrees = uint32_t(meshes.size()), r.worldTriangles = world.numTriangles;
    return r;
}

}  // namespace rl
