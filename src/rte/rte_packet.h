// The functional half of the RTE cycle model (rte_unit.cpp): a packet of up to
// four rays, and the tracer that runs its whole traversal at once, on the bytes
// of the memory image with the arithmetic of rte_traverse.cpp, recording the
// operations the timing model replays (node fetches, leaves, stack pushes and
// pops, treelet crossings). A packet's traversal depends only on its rays, not
// on timing, so it can run ahead of the clock, even on another host thread
// (issue 12 item 5); what the unit reports is unchanged.
#pragma once

#include <atomic>
#include <cstdint>
#include <exception>
#include <vector>

#include "accel/ray.h"
#include "rte/rte_accel.h"
#include "rte/rte_unit.h"

namespace rl::rte_detail {

constexpr uint32_t kNoStack = ~0u;

// One ray of a packet: its registers and its ray state buffer entry (closest t, id, barycentrics).
struct Lane {
    Vec3 o, d, inv;     // world space
    Vec3 ob, db, invb;  // the current instance's object space (two-level)
    float tmin = 0.f, tmax = 0.f;
    Hit hit;
    uint32_t tag = 0;
    uint64_t submit = 0;
    // Ray queues (RteTreeletQueues::Rays): the ray's own stack from earlier packets (an index the
    // timing model owns; kNoStack: none) and the instance its bottom-tree entries belong to.
    uint32_t carried = kNoStack, instance = 0;
};

// A stack entry: node and, per ray, the interval inside it (36 bytes in hardware).
struct Entry {
    uint32_t node = 0;
    uint8_t mask = 0;    // rays that visit the node
    uint8_t bottom = 0;  // inside a bottom tree
    float lo[kRteRaysPerThread] = {}, hi[kRteRaysPerThread] = {};
};

// What the timing model replays, in order. Node: fetch node `a`, one traversal step.
// Leaf: `b` geometry operations on records a .. a + b - 1 (`instance`: one ray transformation).
// Park: packet queues only, wait in treelet `a`'s queue. Cross: ray queues, the traversal
// stopped at Packet::cross. End: the stack is empty. The traversal stack's pushes and pops
// ride on the operation they precede (`push`, or `b` pops for all but Leaf; never both), so
// the clock dispatches once per node: spills and their waits are the timing model's.
enum class Op : uint8_t { Node, Leaf, Park, Cross, End };
struct TraceOp {  // 8 bytes: the clock streams them, often from another core's cache
    Op op = Op::End;
    uint8_t flags = 0;  // kInstance (Leaf), kPush (the others)
    uint16_t b = 0;     // Leaf: its records (at most 65535; the tracer checks); the others: pops before
    uint32_t a = 0;
    static constexpr uint8_t kInstance = 1, kPush = 2;
    uint32_t pops() const { return op == Op::Leaf ? 0u : b; }
};
static_assert(sizeof(TraceOp) == 8);

struct Packet {
    Lane lane[kRteRaysPerThread];
    // The B-KD step's operands across the 4 rays (level 0 world, 1 bottom tree), so the
    // slab clip of a node is a branch-free loop over the lanes.
    float org[2][3][kRteRaysPerThread] = {}, rinv[2][3][kRteRaysPerThread] = {};
    float tmax[kRteRaysPerThread] = {};
    uint32_t count = 0;
    Entry cur;                 // where the traversal starts, then where it is
    bool fromInput = false;    // new rays: the tracer starts them at the root (cur is then its entry)
    Entry cross;               // Op::Cross: the entry in the other treelet
    std::vector<Entry> stack;  // bottom ... top
    uint32_t treelet = 0;      // the treelet the traversal is in
    uint32_t instance = 0;     // the instance whose bottom tree the rays are in
    std::vector<TraceOp> ops;  // the recorded traversal
    // Who traces it (rte_unit.cpp's TraceWorker): queued, being traced, done; what the tracer threw.
    std::atomic<uint32_t> traceState{2};
    std::exception_ptr traceError;

    // Per level and axis, the lanes whose direction is not negative (the near-child vote).
    uint8_t dirPos[2][3] = {};

    void setLane(uint32_t k, const Lane& l) {
        lane[k] = l;
        for (int a = 0; a < 3; ++a) {
            org[0][a][k] = l.o[a], rinv[0][a][k] = l.inv[a];
            org[1][a][k] = l.ob[a], rinv[1][a][k] = l.invb[a];
            setDir(0, a, k, l.d[a]), setDir(1, a, k, l.db[a]);
        }
        tmax[k] = l.tmax;
    }
    void setDir(int level, int axis, uint32_t k, float d) {
        dirPos[level][axis] = uint8_t((dirPos[level][axis] & ~(1u << k)) | uint32_t(d >= 0.f) << k);
    }
};

// Runs `p`'s traversal from p.cur until its stack is empty or (ray queues) it crosses into
// another treelet, filling p.ops. Treelets: null when off. Throws on a stack deeper than maxStackDepth.
void tracePacket(const RteAccel& accel, const uint32_t* treeletOf, bool rayQueues, uint32_t maxStackDepth, Packet& p);

}  // namespace rl::rte_detail
