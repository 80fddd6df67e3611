// Acceleration structures as the RTE sees them (thesis ch. 3, issue 5 item 1):
// a B-KD tree (Woop et al. 2006), a Node BVH and a Child BVH (thesis 3.3.3),
// each serialized into ONE little-endian byte array with the fixed layout of
// docs/rte.md, optionally partitioned into treelets (Aila and Karras 2010,
// thesis 3.2.2). The cache simulator issues addresses into that array, so the
// offsets below are the contract; the traversal in rte_traverse.h reads only it.
#pragma once

#include <bit>
#include <cstdint>
#include <cstring>
#include <vector>

#include "rte/rte_config.h"
#include "scene/scene_view.h"

namespace rl {

static_assert(std::endian::native == std::endian::little, "the RTE layout is little-endian and read with memcpy");

enum class RteAccelKind : uint32_t { BKd = 0, NodeBvh = 1, ChildBvh = 2 };

// Header, at byte 0 (64 bytes; all fields u32 unless noted).
namespace rte_header {
constexpr uint32_t kMagic = 0x31455452u;  // "RTE1"
constexpr uint32_t kMagicOff = 0, kKindOff = 4, kNodeSizeOff = 8, kNumNodesOff = 12, kNodeBaseOff = 16;
constexpr uint32_t kNumTrisOff = 20, kTriBaseOff = 24, kNumTreeletsOff = 28, kTreeletBaseOff = 32;
constexpr uint32_t kRootMinOff = 36, kRootMaxOff = 48;  // f32 x3 each: the root's box
constexpr uint32_t kInstBaseOff = 60;                   // byte offset of instance record 0
constexpr uint32_t kSize = 64;
}  // namespace rte_header

// Every node starts with two words; the payload (f32) follows at byte 8.
//   info: bits 0-1 split axis (inner) or 3 (leaf); bit 2 set: instance leaf (two-level
//         hierarchy, rte_two_level.h); bits 3-31 the leaf's triangle count (1 for an instance).
//   ref:  inner: index of the left child (the right one is ref + 1, siblings are adjacent);
//         leaf: index of the first triangle record; instance leaf: index of the instance record.
namespace rte_node {
constexpr uint32_t kInfoOff = 0, kRefOff = 4, kPayloadOff = 8;
constexpr uint32_t kLeafAxis = 3, kInstanceBit = 4, kCountShift = 3;
// B-KD: lmin, lmax, rmin, rmax of the two children along the split axis.
constexpr uint32_t kBkdSize = 24;
// Node BVH: own box minX minY minZ maxX maxY maxZ.
constexpr uint32_t kNodeBvhSize = 32;
// Child BVH: left box (6 f32) at 8, right box at 32, 8 bytes padding to a 64-byte line.
constexpr uint32_t kChildBvhSize = 64;
}  // namespace rte_node

// Triangle record (48 bytes, three 16-byte vertex fetches): v0 at 0, global id
// (u32) at 12, v1 at 16, v2 at 32; bytes 28 and 44 are padding.
constexpr uint32_t kRteTriSize = 48;

// Instance record (64 bytes; two-level hierarchy, thesis line 2452): the
// object-from-world 3x4 matrix as three 16-byte rows at 0, 16, 32 (the geometry
// unit's "matrix rows" fetch, line 2535), u32 bottom-tree root node index at 48,
// u32 id base at 52 (a hit's id = id base + the bottom record's id), 56-63 padding.
constexpr uint32_t kRteInstanceSize = 64;

constexpr uint32_t kRteDefaultTreeletBytes = 32 * 1024;  // the L1 node cache (thesis line 2773)
constexpr int kRteMaxDepth = 48;                         // build cap, so traversal stacks are bounded
constexpr int kRteStackSize = 64;

// Which tree a B-KD image is serialized from: its own SAH build over B-KD regions
// (rte_build.cpp, Woop et al. 2006) or the binned-SAH BVH the other two layouts use.
enum class RteBkdBuilder : uint32_t { Sah = 0, Bvh = 1 };

struct RteBuildOptions {
    int bins = 16;
    int maxLeafSize = 4;        // larger ranges are split when the SAH finds a plane
    int maxSahLeafSize = 16;    // ranges up to this size become leaves when splitting is not cheaper
    float traversalCost = 1.f;  // relative to one triangle test
    uint32_t treeletBytes = 0;  // 0: no treelets (depth-first order); else the byte budget per treelet
    bool packTreelets = true;   // pack subtrees smaller than the budget together (rte_layout.cpp)
    // Depth cap (<= kRteMaxDepth): deeper ranges become leaves, so a traversal stack of
    // maxDepth - 1 entries suffices (the unit's stack holds RteConfig::maxStackDepth).
    int maxDepth = kRteMaxDepth;
    // B-KD trees (RteAccelKind::BKd): the builder, and its termination tuned for the unit (docs/rte.md):
    // a step costs a node fetch, while a leaf's triangles stream through the pipelined geometry unit,
    // so a step is priced at two triangle tests (of 0.5-3, the best Sibenik and Sponza throughput).
    RteBkdBuilder bkdBuilder = RteBkdBuilder::Sah;
    int bkdMaxLeafSize = 1;        // larger ranges are split when the B-KD SAH finds a cheaper plane
    int bkdMaxSahLeafSize = 16;    // ranges up to this size become leaves when splitting is not cheaper
    float bkdTraversalCost = 2.f;  // one traversal step relative to one triangle test
};

// The build options a unit with `config` needs: its treelet budget (when treelets are on) and a
// depth its traversal stack can hold (RteUnit refuses deeper images).
inline RteBuildOptions rteBuildOptionsFor(const RteConfig& config) {
    RteBuildOptions o;
    o.treeletBytes = config.treelets ? config.treeletBytes : 0;
    o.maxDepth = int(config.maxStackDepth) + 1;  // maxStackDepth <= 47 (validateRteConfig): within kRteMaxDepth
    return o;
}

// Intermediate binary tree of the SAH builder: all three layouts derive from it.
struct RteBuildNode {
    Vec3 lo, hi;
    int axis = 0;  // split axis of an inner node
    uint32_t left = 0, right = 0;
    uint32_t first = 0, count = 0;  // leaf: range in RteTree::triOrder
    bool leaf = false;
};
struct RteTree {
    std::vector<RteBuildNode> nodes;  // root at 0
    std::vector<uint32_t> triOrder;   // global triangle ids in leaf order
    int depth = 0;
};

// A serialized structure. `bytes` is the whole memory image; the rest is host-side bookkeeping.
struct RteAccel {
    RteAccelKind kind = RteAccelKind::BKd;
    uint32_t nodeSize = 0, numNodes = 0, numTriangles = 0;
    uint32_t numInstances = 0;
    uint32_t nodeBase = 0, triBase = 0, instBase = 0;  // byte offsets of node 0 (the root), triangle 0, instance 0
    std::vector<uint8_t> bytes;
    std::vector<uint32_t> treeletOf;     // per node (by index in the array), its treelet
    std::vector<uint32_t> treeletBytes;  // node bytes per treelet (triangles are in the vertex cache)
    int depth = 0;

    uint32_t nodeAddress(uint32_t index) const { return nodeBase + index * nodeSize; }
    uint32_t triAddress(uint32_t index) const { return triBase + index * kRteTriSize; }
    uint32_t instAddress(uint32_t index) const { return instBase + index * kRteInstanceSize; }
};

// Binned SAH over the scene's triangles (spheres are not supported by the unit: throws).
RteTree buildRteTree(const SceneView& scene, const RteBuildOptions& options = {});
// The same over arbitrary item boxes; items flagged in `alone` become single-item leaves.
RteTree buildRteTreeFromBoxes(const std::vector<Vec3>& lo, const std::vector<Vec3>& hi,
                              const std::vector<uint8_t>& alone, const RteBuildOptions& options = {});
// B-KD SAH (Woop et al. 2006): a child's cost is the area of the parent's region clipped to the
// child's interval along the split axis, the region B-KD traversal clips the ray to. Node boxes are
// tight, so the tree also serializes as a valid Node / Child BVH.
RteTree buildRteBkdTree(const SceneView& scene, const RteBuildOptions& options = {});
RteTree buildRteBkdTreeFromBoxes(const std::vector<Vec3>& lo, const std::vector<Vec3>& hi,
                                 const std::vector<uint8_t>& alone, const RteBuildOptions& options = {});
// The tree `kind` is serialized from: buildRteBkdTree for B-KD with RteBkdBuilder::Sah, else buildRteTree.
RteTree buildRteTreeFor(const SceneView& scene, RteAccelKind kind, const RteBuildOptions& options = {});
// Expected cost of `tree` traversed as a B-KD tree: sum over inner nodes of traversalCost x area of
// the node's B-KD region, plus over leaves of triangles x area, over the root box's area.
double rteBkdSahCost(const RteTree& tree, float traversalCost = 1.f);
// Lays `tree` out as `kind`, with treelets when options.treeletBytes > 0.
RteAccel serializeRte(const RteTree& tree, const SceneView& scene, RteAccelKind kind,
                      const RteBuildOptions& options = {});
// One tree of a multi-tree image: items < numTriangleItems are triangles (positions,
// indices; the record keeps the item id), the others instances (item - numTriangleItems).
struct RteLayoutPart {
    const RteTree* tree = nullptr;
    const Vec3* positions = nullptr;
    const uint32_t* indices = nullptr;
    uint32_t numTriangleItems = 0;
};
struct RteInstanceRecord {
    float objectFromWorld[3][4];
    uint32_t part = 0;  // the bottom tree: index into the parts (> 0; part 0 is the top tree)
    uint32_t firstId = 0;
};
// Part 0 is the root tree; each part gets its own treelets and a contiguous node range.
RteAccel serializeRteParts(const std::vector<RteLayoutPart>& parts, const std::vector<RteInstanceRecord>& instances,
                           RteAccelKind kind, const RteBuildOptions& options = {});
inline RteAccel buildRteAccel(const SceneView& scene, RteAccelKind kind, const RteBuildOptions& options = {}) {
    return serializeRte(buildRteTreeFor(scene, kind, options), scene, kind, options);
}
const char* rteAccelName(RteAccelKind kind);
const char* rteBkdBuilderName(RteBkdBuilder builder);  // "sah", "bvh"

// Little-endian field access into an image.
inline uint32_t rteLoadU32(const uint8_t* bytes, uint32_t addr) {
    uint32_t x;
    std::memcpy(&x, bytes + addr, 4);
    return x;
}
inline float rteLoadF32(const uint8_t* bytes, uint32_t addr) {
    float x;
    std::memcpy(&x, bytes + addr, 4);
    return x;
}

}  // namespace rl
