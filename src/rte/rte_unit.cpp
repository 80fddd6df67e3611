// The RTE cycle model (rte_unit.h). One tick is one clock cycle, in this order:
//   1. the traversal and geometry pipelines retire what entered them `latency` cycles ago
//      (the functional step happens here, on the node / triangle bytes the caches delivered);
//   2. threads whose memory request (rays, a spilled stack entry) completed fetch their next node;
//   3. the IO unit hands one packet of up to 4 rays to an idle thread;
//   4. each pipeline accepts one thread whose data has arrived (oldest first).
// Cache misses and memory requests return their completion cycle (rte_cache.h),
// so threads sleep in ready queues instead of being polled every cycle.
#include "rte/rte_unit.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <queue>
#include <string>
#include <tuple>

#include "accel/bvh.h"  // intersectTriangle: the same test as raylab's BVH and rteIntersect
#include "rte/rte_accel.h"
#include "rte/rte_cache.h"
#include "rte/rte_traverse.h"  // rteSlabTest, kRteWiden: the reference traversal's arithmetic

namespace rl {

uint64_t RteLatencyMemory::access(const RteMemoryRequest& request, uint64_t cycle) {
    if (bytesPerCycle_ <= 0.0) return cycle + latency_;
    double start = std::max(double(cycle), channelFree_);
    channelFree_ = start + double(request.bytes) / bytesPerCycle_;
    return uint64_t(std::ceil(start)) + latency_;
}

namespace {

namespace hd = rte_header;
namespace nd = rte_node;
constexpr float kWiden = kRteWiden;  // as rte_traverse.cpp: the same hits
constexpr uint64_t kNever = ~uint64_t(0);
using Source = RteMemoryRequest::Source;

Vec3 safeInverse(const Vec3& d) {
    Vec3 inv;
    for (int a = 0; a < 3; ++a) {
        float da = d[a];
        if (fabsf(da) < 1e-20f) da = da < 0.f ? -1e-20f : 1e-20f;
        inv[a] = 1.f / da;
    }
    return inv;
}

// One ray of a packet: its registers and its ray state buffer entry (closest t, id, barycentrics).
struct Lane {
    Vec3 o, d, inv;     // world space
    Vec3 ob, db, invb;  // the current instance's object space (two-level)
    float tmin = 0.f, tmax = 0.f;
    Hit hit;
    uint32_t tag = 0;
    uint64_t submit = 0;
    // Ray queues (RteTreeletQueues::Rays): the ray's own stack from earlier packets (index into
    // Impl::carried; kNoStack: none) and the instance its bottom-tree entries belong to.
    uint32_t carried = ~0u, instance = 0;
};
constexpr uint32_t kNoStack = ~0u;

// One ray's stack entry while it waits in a treelet queue: node and its interval.
struct RayEntry {
    uint32_t node = 0;
    uint8_t bottom = 0;
    float lo = 0.f, hi = 0.f;
};

// A stack entry: node and, per ray, the interval inside it (36 bytes in hardware).
struct Entry {
    uint32_t node = 0;
    uint8_t mask = 0;    // rays that visit the node
    uint8_t bottom = 0;  // inside a bottom tree
    float lo[kRteRaysPerThread] = {}, hi[kRteRaysPerThread] = {};
};

struct Packet {
    Lane lane[kRteRaysPerThread];
    // The B-KD step's operands across the 4 rays (level 0 world, 1 bottom tree), so the
    // slab clip of a node is a branch-free loop over the lanes.
    float org[2][3][kRteRaysPerThread] = {}, rinv[2][3][kRteRaysPerThread] = {};
    float tmax[kRteRaysPerThread] = {};
    uint32_t count = 0;
    Entry cur;
    std::vector<Entry> stack;  // bottom ... top; the top `onChip` entries are in stack memory
    uint32_t onChip = 0;
    uint32_t treelet = 0;
    uint32_t instance = 0;  // the instance whose bottom tree the rays are in
    // The leaf being processed by the geometry unit.
    uint32_t triFirst = 0, triCount = 0, triIssued = 0, triInFlight = 0;
    uint8_t geomMask = 0;
    bool instanceOp = false;
};

struct InputRay {
    Ray ray;
    uint32_t tag;
    uint64_t submit;
};

using Wait = std::tuple<uint64_t, uint64_t, uint32_t>;  // (cycle, sequence, thread): oldest first
using WaitQueue = std::priority_queue<Wait, std::vector<Wait>, std::greater<Wait>>;

// Fixed-capacity FIFO: no allocation while the clock runs.
template <class T>
struct Ring {
    std::vector<T> buf;
    size_t head = 0, count = 0, mask = 0;
    void init(size_t capacity) {
        size_t c = 1;
        while (c < capacity) c <<= 1;
        buf.assign(c, T{}), mask = c - 1;
    }
    bool empty() const { return count == 0; }
    size_t size() const { return count; }
    bool full() const { return count == buf.size(); }
    const T& front() const { return buf[head]; }
    void pop() { head = (head + 1) & mask, --count; }
    void push(const T& x) { buf[(head + count++) & mask] = x; }
};

// Threads waiting for a pipeline: those whose data is there, oldest first, and those
// whose data is on its way. mature() moves the arrived ones over at the start of a cycle,
// so the order is that of (arrival cycle, request order), as one priority queue would give.
struct ReadyQueue {
    WaitQueue future;
    Ring<uint32_t> now;
    void mature(uint64_t cycle) {
        while (!future.empty() && std::get<0>(future.top()) <= cycle) now.push(std::get<2>(future.top())), future.pop();
    }
    void push(uint64_t ready, uint64_t cycle, uint64_t seq, uint32_t th) {
        if (ready <= cycle)
            now.push(th);
        else
            future.emplace(ready, seq, th);
    }
    bool empty() const { return now.empty() && future.empty(); }
    uint64_t next(uint64_t cycle) const {
        return !now.empty() ? cycle : future.empty() ? ~0ull : std::get<0>(future.top());
    }
};

struct InFlight {
    uint64_t done;
    uint32_t thread, triangle;
};
struct Buffered {
    uint32_t packet;
    uint64_t ready;
};

}  // namespace

struct RteUnit::Impl {
    const RteAccel& accel;
    const uint8_t* img;
    RteConfig cfg;
    RteLatencyMemory ownMemory;
    RteMemory* memory;
    RteCache nodeL1, vertexL1, l2;
    RteStats st;
    uint64_t now = 0, seq = 0, lastProgress = 0;
    bool progressed = false;
    uint32_t stackCap;

    std::deque<InputRay> input;
    std::deque<Packet> pool;  // a deque: queueing a ray may add a packet while others are referenced
    std::vector<uint32_t> freePackets;
    std::vector<int32_t> threadPacket;  // -1: idle
    std::vector<uint32_t> idleThreads;
    uint32_t activeThreads = 0;
    ReadyQueue travReady, geomReady;
    WaitQueue wake;  // threads waiting for a spilled stack entry
    Ring<InFlight> travPipe, geomPipe;
    Ring<Buffered> ioBuffer;  // packets read ahead by the IO unit
    std::vector<RteResult> results;

    // Treelet queues of parked packets; the root treelet's queue also includes the input queue.
    bool treelets;
    std::vector<std::deque<uint32_t>> parked;
    std::vector<uint64_t> parkedRays;
    uint64_t parkedPackets = 0, buffered = 0;
    uint32_t active = 0, rootTreelet = 0;
    // Ray queues: per node, the queued packet still taking rays that enter there (-1: none);
    // the rays' own stacks, pooled so that queueing allocates nothing once warm.
    bool rayQueues;
    std::vector<int32_t> openPacket;
    std::vector<std::vector<RayEntry>> carried;
    std::vector<uint32_t> freeCarried;

    Impl(const RteAccel& a, const RteConfig& c, RteMemory* m)
        : accel(a),
          img(a.bytes.data()),
          cfg(c),
          ownMemory(c.memoryLatency, c.memoryBytesPerCycle),
          memory(m ? m : &ownMemory),
          nodeL1(c.nodeCache),
          vertexL1(c.vertexCache),
          l2(c.l2 ? c.l2Cache : RteCacheConfig{64, 1, 64}) {
        validateRteConfig(cfg);
        if (a.bytes.size() < hd::kSize || rteLoadU32(img, hd::kMagicOff) != hd::kMagic || a.numNodes == 0)
            throw std::invalid_argument("RteUnit: not an RTE memory image (rte_accel.h)");
        if (uint32_t(std::max(a.depth, 1) - 1) > cfg.maxStackDepth)
            throw std::invalid_argument("RteUnit: the tree is " + std::to_string(a.depth) +
                                        " levels deep, deeper than the stack (maxStackDepth " +
                                        std::to_string(cfg.maxStackDepth) + "); build it with maxDepth " +
                                        std::to_string(cfg.maxStackDepth + 1));
        stackCap = cfg.onChipStackEntriesPerThread();
        threadPacket.assign(cfg.threads, -1);
        for (uint32_t t = cfg.threads; t-- > 0;) idleThreads.push_back(t);
        travReady.now.init(cfg.threads), geomReady.now.init(cfg.threads);
        travPipe.init(cfg.traversalLatency + 1), geomPipe.init(cfg.geometryLatency + 1);
        ioBuffer.init(cfg.ioBufferPackets);
        treelets = cfg.treelets && !a.treeletBytes.empty();
        size_t numTreelets = treelets ? a.treeletBytes.size() : 1;
        parked.resize(numTreelets);
        parkedRays.assign(numTreelets, 0);
        rootTreelet = treelets ? a.treeletOf[0] : 0;
        active = rootTreelet;
        rayQueues = treelets && cfg.treeletQueues == RteTreeletQueues::Rays;
        if (rayQueues) openPacket.assign(a.numNodes, -1);
    }

    Packet& packetOf(uint32_t th) { return pool[uint32_t(threadPacket[th])]; }

    // ---- memory hierarchy ----
    uint64_t memAccess(uint64_t addr, uint32_t bytes, bool write, Source src, uint64_t cycle) {
        st.memoryBytes += bytes;
        return memory->access(RteMemoryRequest{addr, bytes, write, src}, cycle);
    }
    // An L1 line fill: from the L2 when present, else straight from memory.
    uint64_t fillL1(uint64_t lineAddr, uint32_t lineBytes, bool vertex, uint64_t cycle) {
        Source src = vertex ? Source::VertexCache : Source::NodeCache;
        if (!cfg.l2) return memAccess(lineAddr, lineBytes, false, src, cycle);
        RteCacheStats& s = vertex ? st.vertexL2 : st.nodeL2;
        s.bytesServed += lineBytes;
        uint64_t ready = l2.access(lineAddr, cycle, s, [&](uint64_t l2Line, uint64_t c) {
            return memAccess(l2Line, l2.lineBytes(), false, Source::L2, c + cfg.l2Latency);
        });
        return std::max(ready, cycle + cfg.l2Latency);
    }
    // Reads [addr, addr + bytes) through an L1; returns the cycle all its lines are there.
    uint64_t readL1(RteCache& cache, RteCacheStats& s, bool vertex, uint32_t addr, uint32_t bytes) {
        s.bytesServed += bytes;
        uint64_t ready = now;
        const uint32_t lb = cache.lineBytes();
        for (uint32_t a = addr & ~(lb - 1); a < addr + bytes; a += lb)
            ready = std::max(
                ready, cache.access(a, now, s, [&](uint64_t line, uint64_t c) { return fillL1(line, lb, vertex, c); }));
        return ready;
    }

    // ---- thread scheduling ----
    void fetchNode(uint32_t th) {
        Packet& p = packetOf(th);
        const uint32_t addr = accel.nodeAddress(p.cur.node);
        __builtin_prefetch(img + addr);  // host-side: the functional step reads it when the pipeline retires
        uint64_t ready = readL1(nodeL1, st.nodeL1, false, addr, accel.nodeSize);
        travReady.push(ready, now, seq++, th);
    }
    void fetchTriangle(uint32_t th, uint64_t notBefore) {
        Packet& p = packetOf(th);
        uint32_t addr = p.instanceOp ? accel.instAddress(p.triFirst) : accel.triAddress(p.triFirst + p.triIssued);
        uint32_t bytes = p.instanceOp ? kRteInstanceSize : kRteTriSize;
        __builtin_prefetch(img + addr), __builtin_prefetch(img + addr + bytes - 1);
        uint64_t ready = readL1(vertexL1, st.vertexL1, true, addr, bytes);
        geomReady.push(std::max(ready, notBefore), now, seq++, th);
    }
    void release(uint32_t th) {
        freePackets.push_back(uint32_t(threadPacket[th]));
        threadPacket[th] = -1;
        idleThreads.push_back(th);
        --activeThreads;
    }
    // The packet's stack is empty: results go to the output queue in memory. With ray queues a
    // ray whose own stack (from an earlier packet) still holds live entries is queued again instead.
    void finish(uint32_t th) {
        Packet& p = packetOf(th);
        uint32_t done = 0;
        for (uint32_t i = 0; i < p.count; ++i) {
            Lane& l = p.lane[i];
            RayEntry next;
            if (l.carried != kNoStack && popRay(l, next)) {
                queueRay(l, next);
                continue;
            }
            finishRay(l);
            ++done;
        }
        retire(th, done);
    }
    // The thread is free; the `done` rays' results go to the output queue in memory.
    void retire(uint32_t th, uint32_t done) {
        if (done) {
            uint32_t bytes = done * cfg.resultBytes;
            memAccess(0, bytes, true, Source::Rays, now);
            st.rayBytes += bytes;
        }
        release(th);
    }
    void finishRay(Lane& l) {
        results.push_back(RteResult{l.tag, l.hit, l.submit, now});
        st.latencySum += now - l.submit;
        ++st.rays;
        st.cycles = now + 1;
        if (l.carried != kNoStack) freeCarried.push_back(l.carried), l.carried = kNoStack;
    }
    // ---- ray queues (thesis 3.2.2) ----
    // Pops the ray's next live entry from its own stack (entries beyond its closest hit are culled).
    bool popRay(Lane& l, RayEntry& next) {
        std::vector<RayEntry>& s = carried[l.carried];
        while (!s.empty()) {
            next = s.back();
            s.pop_back();
            if (next.lo <= l.tmax) return true;
        }
        return false;
    }
    uint32_t queuedRayBytes(const Lane& l) const {
        size_t entries = 1 + (l.carried == kNoStack ? 0 : carried[l.carried].size());
        return cfg.rayBytes + cfg.rayStateBytes + uint32_t(entries) * cfg.rayStackEntryBytes();
    }
    // The ray goes to the queue of the treelet holding `next`: into the open packet of rays
    // entering at the same node (and instance), else a new one. Its state goes to memory.
    void queueRay(const Lane& l, const RayEntry& next) {
        const uint32_t t = accel.treeletOf[next.node];
        int32_t& open = openPacket[next.node];
        if (open >= 0) {
            const Packet& q = pool[uint32_t(open)];
            if (q.cur.bottom != next.bottom || (next.bottom && q.instance != l.instance)) open = -1;
        }
        if (open < 0) {
            open = int32_t(newPacket());
            Packet& q = pool[uint32_t(open)];
            q.count = 0, q.stack.clear(), q.onChip = 0, q.treelet = t, q.instance = l.instance;
            q.cur = Entry{};
            q.cur.node = next.node, q.cur.bottom = next.bottom;
            parked[t].push_back(uint32_t(open));
            ++parkedPackets, ++st.packetsReformed;
        }
        Packet& q = pool[uint32_t(open)];
        const uint32_t k = q.count++;
        q.lane[k] = l;
        for (int a = 0; a < 3; ++a) {
            q.org[0][a][k] = l.o[a], q.rinv[0][a][k] = l.inv[a];
            q.org[1][a][k] = l.ob[a], q.rinv[1][a][k] = l.invb[a];
        }
        q.tmax[k] = l.tmax;
        q.cur.lo[k] = next.lo, q.cur.hi[k] = next.hi, q.cur.mask |= uint8_t(1u << k);
        if (q.count == kRteRaysPerThread) open = -1;
        ++parkedRays[t], ++st.raysQueued;
        const uint32_t bytes = queuedRayBytes(l);
        memAccess(0, bytes, true, Source::Rays, now);
        st.rayBytes += bytes;
    }
    // A treelet crossing with ray queues: the packet dissolves. Each ray takes its shared-stack
    // entries into its own stack and is queued at its next node: `e`'s for the rays that enter
    // it, the top of its own stack for the others (or it is done).
    void dissolve(uint32_t th, const Entry& e) {
        Packet& p = packetOf(th);
        ++st.treeletCrossings;
        uint32_t done = 0;
        for (uint32_t i = 0; i < p.count; ++i) {
            Lane& l = p.lane[i];
            if (l.carried == kNoStack) {
                if (freeCarried.empty()) {
                    carried.emplace_back().reserve(cfg.maxStackDepth);
                    l.carried = uint32_t(carried.size() - 1);
                } else {
                    l.carried = freeCarried.back(), freeCarried.pop_back();
                    carried[l.carried].clear();
                }
            }
            std::vector<RayEntry>& s = carried[l.carried];
            for (const Entry& se : p.stack)
                if (se.mask >> i & 1) s.push_back({se.node, se.bottom, se.lo[i], se.hi[i]});
            l.instance = p.instance;
            RayEntry next;
            if (e.mask >> i & 1) {
                queueRay(l, {e.node, e.bottom, e.lo[i], e.hi[i]});
            } else if (popRay(l, next)) {
                queueRay(l, next);
            } else {
                finishRay(l);
                ++done;
            }
        }
        retire(th, done);
    }
    uint32_t parkedBytes(const Packet& p) const {
        return p.count * (cfg.rayBytes + cfg.rayStateBytes) + uint32_t(p.stack.size() + 1) * cfg.stackEntryBytes;
    }
    // Treelet crossing (thesis 3.2.2): traversal stops and the packet joins the other treelet's queue.
    void park(uint32_t th, uint32_t treelet) {
        uint32_t id = uint32_t(threadPacket[th]);
        Packet& p = pool[id];
        uint32_t bytes = parkedBytes(p);
        memAccess(0, bytes, true, Source::Rays, now);
        st.rayBytes += bytes;
        ++st.treeletCrossings;
        p.treelet = treelet;
        parked[treelet].push_back(id);
        parkedRays[treelet] += p.count;
        ++parkedPackets;
        threadPacket[th] = -1;
        idleThreads.push_back(th);
        --activeThreads;
    }
    void continueWith(uint32_t th, const Entry& e) {
        Packet& p = packetOf(th);
        p.cur = e;
        if (treelets && accel.treeletOf[e.node] != p.treelet)
            return rayQueues ? dissolve(th, e) : park(th, accel.treeletOf[e.node]);
        fetchNode(th);
    }
    void push(Packet& p, const Entry& e) {
        if (p.stack.size() >= cfg.maxStackDepth)
            throw std::runtime_error("RTE traversal stack overflow (maxStackDepth " +
                                     std::to_string(cfg.maxStackDepth) +
                                     "): a two-level hierarchy deeper than the stack");
        if (p.onChip < stackCap) {
            ++p.onChip;
        } else {  // the bottom-most on-chip entry (or this one, without stack memory) goes to memory
            memAccess(0, cfg.stackEntryBytes, true, Source::Stack, now);
            st.stackSpillBytes += cfg.stackEntryBytes;
        }
        p.stack.push_back(e);
        st.maxStackDepth = std::max<uint64_t>(st.maxStackDepth, p.stack.size());
    }
    // Pops the next entry a ray still needs (entries beyond a ray's closest hit are culled).
    void popNext(uint32_t th) {
        Packet& p = packetOf(th);
        while (!p.stack.empty()) {
            if (p.onChip == 0) {  // the top entry was spilled: read it back
                uint64_t ready = memAccess(0, cfg.stackEntryBytes, false, Source::Stack, now);
                st.stackSpillBytes += cfg.stackEntryBytes;
                wake.emplace(ready, seq++, th);
                return;
            }
            Entry e = p.stack.back();
            p.stack.pop_back();
            --p.onChip;
            for (uint32_t i = 0; i < p.count; ++i)
                if ((e.mask >> i & 1) && e.lo[i] > p.lane[i].tmax) e.mask &= uint8_t(~(1u << i));
            if (e.mask) return continueWith(th, e);
        }
        finish(th);
    }

    // ---- functional steps (the same arithmetic as rte_traverse.cpp) ----
    Vec3 vec(uint32_t addr) const {
        return {rteLoadF32(img, addr), rteLoadF32(img, addr + 4), rteLoadF32(img, addr + 8)};
    }
    bool box(uint32_t addr, const Vec3& o, const Vec3& inv, float lo, float hi, float& tEntry) const {
        return rteSlabTest(vec(addr), vec(addr + 12), o, inv, lo, hi, tEntry);
    }
    // Near child first by the packet's majority direction along the split axis.
    static bool leftFirst(const Packet& p, uint8_t mask, uint32_t axis, bool bottom) {
        uint32_t pos = 0, n = 0;
        for (uint32_t i = 0; i < p.count; ++i)
            if (mask >> i & 1) ++n, pos += (bottom ? p.lane[i].db : p.lane[i].d)[axis] >= 0.f;
        return 2 * pos >= n;
    }

    void completeTraversal(uint32_t th) {
        Packet& p = packetOf(th);
        const Entry cur = p.cur;
        const bool bottom = cur.bottom;
        uint32_t addr = accel.nodeAddress(cur.node);
        uint32_t info = rteLoadU32(img, addr + nd::kInfoOff), ref = rteLoadU32(img, addr + nd::kRefOff);
        uint32_t axis = info & 3u;
        const uint32_t pay = addr + nd::kPayloadOff;
        uint8_t mask = cur.mask;
        float entryT[kRteRaysPerThread] = {};
        if (accel.kind == RteAccelKind::NodeBvh) {  // the node's own box decides, after the fetch
            for (uint32_t i = 0; i < p.count; ++i) {
                if (!(mask >> i & 1)) continue;
                const Lane& l = p.lane[i];
                if (!box(pay, bottom ? l.ob : l.o, bottom ? l.invb : l.inv, l.tmin, l.tmax, entryT[i]))
                    mask &= uint8_t(~(1u << i));
            }
            if (!mask) return popNext(th);
        }
        if (axis == nd::kLeafAxis) {
            bool isInstance = info & nd::kInstanceBit;
            uint32_t count = isInstance ? (bottom ? 0u : 1u) : info >> nd::kCountShift;
            if (count == 0) return popNext(th);
            p.instanceOp = isInstance, p.triFirst = ref, p.triCount = count, p.triIssued = 0, p.triInFlight = 0;
            p.geomMask = mask;
            return fetchTriangle(th, now);
        }
        Entry child[2];
        uint8_t hitMask[2] = {0, 0};
        if (accel.kind == RteAccelKind::BKd) {  // clip the inherited intervals by each child's slab
            const float* o = p.org[bottom][axis];
            const float* inv = p.rinv[bottom][axis];
            for (int c = 0; c < 2; ++c) {
                child[c].node = ref + uint32_t(c), child[c].bottom = cur.bottom;
                const float smin = rteLoadF32(img, pay + 8 * uint32_t(c)),
                            smax = rteLoadF32(img, pay + 8 * uint32_t(c) + 4);
                uint32_t bits = 0;
                for (uint32_t i = 0; i < kRteRaysPerThread; ++i) {
                    float t0 = (smin - o[i]) * inv[i], t1 = (smax - o[i]) * inv[i];
                    float lo = maxf(cur.lo[i], minf(t0, t1));
                    float hi = minf(minf(cur.hi[i], p.tmax[i]), maxf(t0, t1) * kWiden);
                    child[c].lo[i] = lo, child[c].hi[i] = hi;
                    bits |= uint32_t(lo <= hi) << i;
                }
                hitMask[c] = uint8_t(bits & mask);
            }
        } else {  // the BVHs, ray by ray
            for (int c = 0; c < 2; ++c) child[c].node = ref + uint32_t(c), child[c].bottom = cur.bottom;
            for (uint32_t i = 0; i < p.count; ++i) {
                if (!(mask >> i & 1)) continue;
                const Lane& l = p.lane[i];
                const Vec3& o = bottom ? l.ob : l.o;
                const Vec3& inv = bottom ? l.invb : l.inv;
                for (int c = 0; c < 2; ++c) {
                    bool hit = true;
                    if (accel.kind == RteAccelKind::NodeBvh) {  // both children, their boxes tested when fetched
                        child[c].lo[i] = entryT[i];
                    } else {  // Child BVH: both children's boxes
                        hit = box(pay + 24 * uint32_t(c), o, inv, l.tmin, l.tmax, child[c].lo[i]);
                    }
                    child[c].hi[i] = l.tmax;
                    if (hit) hitMask[c] |= uint8_t(1u << i);
                }
            }
        }
        child[0].mask = hitMask[0], child[1].mask = hitMask[1];
        int nearC = leftFirst(p, mask, axis, bottom) ? 0 : 1, farC = 1 - nearC;
        if (hitMask[nearC] && hitMask[farC]) {
            push(p, child[farC]);
            return continueWith(th, child[nearC]);
        }
        if (hitMask[nearC] | hitMask[farC]) return continueWith(th, child[hitMask[nearC] ? nearC : farC]);
        popNext(th);
    }

    void intersectTriangles(Packet& p, uint32_t tri) {
        uint32_t addr = accel.triAddress(tri);
        Vec3 v0 = vec(addr), e1 = vec(addr + 16) - v0, e2 = vec(addr + 32) - v0;
        const bool bottom = p.cur.bottom;
        for (uint32_t i = 0; i < p.count; ++i) {
            if (!(p.geomMask >> i & 1)) continue;
            Lane& l = p.lane[i];
            float t, u, v;
            if (!intersectTriangle(bottom ? l.ob : l.o, bottom ? l.db : l.d, v0, e1, e2, l.tmin, l.tmax, t, u, v))
                continue;
            l.tmax = p.tmax[i] = t;
            l.hit.t = t, l.hit.u = u, l.hit.v = v, l.hit.ng = cross(e1, e2);
            l.hit.prim = rteLoadU32(img, addr + 12);
            if (bottom) bottomHitToWorld(p.instance, l.hit);
        }
    }
    // World id and normal of a bottom-tree hit (as rte_traverse.cpp's instance()).
    void bottomHitToWorld(uint32_t instance, Hit& h) const {
        uint32_t addr = accel.instAddress(instance);
        float m[3][4];
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 4; ++c) m[r][c] = rteLoadF32(img, addr + 16 * r + 4 * c);
        h.prim += rteLoadU32(img, addr + 52);
        Vec3 n = h.ng;
        float det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                    m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                    m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
        h.ng = Vec3(m[0][0] * n.x + m[1][0] * n.y + m[2][0] * n.z, m[0][1] * n.x + m[1][1] * n.y + m[2][1] * n.z,
                    m[0][2] * n.x + m[1][2] * n.y + m[2][2] * n.z) *
               (1.f / det);
    }
    // The geometry unit's other operation: rays into the instance's object space (thesis line 2535).
    void enterInstance(uint32_t th) {
        Packet& p = packetOf(th);
        uint32_t addr = accel.instAddress(p.triFirst);
        float m[3][4];
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 4; ++c) m[r][c] = rteLoadF32(img, addr + 16 * r + 4 * c);
        auto apply = [&](const Vec3& v, float w) {
            return Vec3(m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z + m[0][3] * w,
                        m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z + m[1][3] * w,
                        m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z + m[2][3] * w);
        };
        Entry e;
        e.node = rteLoadU32(img, addr + 48), e.mask = p.geomMask, e.bottom = 1;
        for (uint32_t i = 0; i < p.count; ++i) {
            Lane& l = p.lane[i];
            if (!(e.mask >> i & 1)) continue;
            l.ob = apply(l.o, 1.f), l.db = apply(l.d, 0.f), l.invb = safeInverse(l.db);
            for (int a = 0; a < 3; ++a) p.org[1][a][i] = l.ob[a], p.rinv[1][a][i] = l.invb[a];
            e.lo[i] = l.tmin, e.hi[i] = l.tmax;
        }
        p.instance = p.triFirst;
        ++st.instanceTransforms;
        continueWith(th, e);
    }
    void completeGeometry(uint32_t th, uint32_t tri) {
        Packet& p = packetOf(th);
        --p.triInFlight;
        if (p.instanceOp) return enterInstance(th);
        intersectTriangles(p, tri);
        if (p.triInFlight == 0 && p.triIssued == p.triCount) popNext(th);
    }

    // ---- IO unit and the lazy treelet scheduler ----
    uint64_t queueRays(uint32_t t) const { return parkedRays[t] + (t == rootTreelet ? input.size() : 0); }

    Entry rootEntry(Packet& p) const {
        Entry e;
        e.node = 0;
        Vec3 bmin = vec(hd::kRootMinOff), bmax = vec(hd::kRootMaxOff);
        for (uint32_t i = 0; i < p.count; ++i) {
            const Lane& l = p.lane[i];
            float lo = l.tmin, hi = l.tmax;
            if (accel.kind != RteAccelKind::NodeBvh) {  // B-KD and Child BVH nodes carry no box of their own
                for (int a = 0; a < 3; ++a) {
                    float t0 = (bmin[a] - l.o[a]) * l.inv[a], t1 = (bmax[a] - l.o[a]) * l.inv[a];
                    if (t0 > t1) swapValues(t0, t1);
                    lo = maxf(lo, t0), hi = minf(hi, t1 * kWiden);
                }
            }
            e.lo[i] = lo, e.hi[i] = hi;
            if (lo <= hi) e.mask |= uint8_t(1u << i);
        }
        return e;
    }
    uint32_t newPacket() {
        if (freePackets.empty()) {
            pool.emplace_back();
            pool.back().stack.reserve(cfg.maxStackDepth);
            return uint32_t(pool.size() - 1);
        }
        uint32_t id = freePackets.back();
        freePackets.pop_back();
        return id;
    }
    // A new packet is formed when 4 rays wait, or with fewer when a thread would otherwise idle.
    bool canFormPacket() const {
        return input.size() >= kRteRaysPerThread || (!input.empty() && ioBuffer.empty() && !idleThreads.empty());
    }
    bool canPrefetch() const { return !ioBuffer.full() && (parkedPackets > 0 || canFormPacket()); }
    // Reads the next packet of the active queue into the IO buffer (one per cycle).
    void prefetch() {
        if (!canPrefetch()) return;
        if (treelets && queueRays(active) == 0) {  // lazy scheduler: switch to the largest queue
            uint32_t best = active;
            uint64_t bestRays = 0;
            for (uint32_t t = 0; t < parked.size(); ++t)
                if (queueRays(t) > bestRays) best = t, bestRays = queueRays(t);
            ++st.queueSwitches;
            st.queueSizeAtSwitchSum += bestRays;
            active = best;
        }
        std::deque<uint32_t>& q = parked[treelets ? active : 0];
        if (q.empty() && !canFormPacket()) return;  // the root's rays are too few to form a packet yet
        progressed = true;
        uint32_t id, bytes;
        if (!q.empty()) {  // a parked packet: its rays, ray states and stack come back from memory
            id = q.front();
            q.pop_front();
            Packet& p = pool[id];
            parkedRays[p.treelet] -= p.count;
            --parkedPackets;
            bytes = 0;
            if (rayQueues) {  // the packet re-forms from its rays' states; it takes no more rays
                if (openPacket[p.cur.node] == int32_t(id)) openPacket[p.cur.node] = -1;
                for (uint32_t i = 0; i < p.count; ++i) bytes += queuedRayBytes(p.lane[i]);
            } else {
                bytes = parkedBytes(p);
            }
        } else {  // up to 4 new rays from the input queue
            id = newPacket();
            Packet& p = pool[id];
            p.count = 0, p.stack.clear(), p.onChip = 0, p.treelet = rootTreelet, p.instance = 0;
            while (p.count < kRteRaysPerThread && !input.empty()) {
                const InputRay& r = input.front();
                Lane& l = p.lane[p.count++];
                l.o = r.ray.origin, l.d = r.ray.dir, l.inv = safeInverse(r.ray.dir);
                l.tmin = r.ray.tmin, l.tmax = r.ray.tmax, l.hit = Hit{}, l.tag = r.tag, l.submit = r.submit;
                l.carried = kNoStack, l.instance = 0;
                for (int a = 0; a < 3; ++a) p.org[0][a][p.count - 1] = l.o[a], p.rinv[0][a][p.count - 1] = l.inv[a];
                p.tmax[p.count - 1] = l.tmax;
                input.pop_front();
            }
            p.cur = rootEntry(p);
            ++st.packets;
            bytes = p.count * cfg.rayBytes;
        }
        st.rayBytes += bytes;
        ++buffered;
        ioBuffer.push({id, memAccess(0, bytes, false, Source::Rays, now)});
    }
    // Hands the oldest buffered packet whose data has arrived to an idle thread (one per cycle).
    void deliver() {
        if (idleThreads.empty() || ioBuffer.empty() || ioBuffer.front().ready > now) return;
        uint32_t id = ioBuffer.front().packet;
        ioBuffer.pop();
        --buffered;
        uint32_t th = idleThreads.back();
        idleThreads.pop_back();
        ++activeThreads;
        progressed = true;
        threadPacket[th] = int32_t(id);
        Packet& p = pool[id];
        p.onChip = std::min<uint32_t>(uint32_t(p.stack.size()), stackCap);
        if (!p.cur.mask) return finish(th);  // every ray missed the scene box
        fetchNode(th);
    }
    void wakeUp(uint32_t th) {  // a spilled stack entry is back on chip
        ++packetOf(th).onChip;
        popNext(th);
    }

    // ---- the clock ----
    void tick() {
        ++st.cyclesTicked;
        progressed = false;
        travReady.mature(now), geomReady.mature(now);
        while (!travPipe.empty() && travPipe.front().done == now) {
            uint32_t th = travPipe.front().thread;
            travPipe.pop();
            completeTraversal(th);
            progressed = true;
        }
        while (!geomPipe.empty() && geomPipe.front().done == now) {
            InFlight f = geomPipe.front();
            geomPipe.pop();
            completeGeometry(f.thread, f.triangle);
            progressed = true;
        }
        while (!wake.empty() && std::get<0>(wake.top()) <= now) {
            uint32_t th = std::get<2>(wake.top());
            wake.pop();
            wakeUp(th);
            progressed = true;
        }
        deliver();
        prefetch();
        if (!travReady.now.empty()) {
            uint32_t th = travReady.now.front();
            travReady.now.pop();
            travPipe.push({now + cfg.traversalLatency, th, 0});
            ++st.traversalSteps;
            progressed = true;
        } else {
            ++st.traversalIdleCycles;
        }
        if (!geomReady.now.empty()) {
            uint32_t th = geomReady.now.front();
            geomReady.now.pop();
            Packet& p = packetOf(th);
            geomPipe.push({now + cfg.geometryLatency, th, p.triFirst + p.triIssued});
            ++p.triIssued, ++p.triInFlight, ++st.geometryOps;
            if (p.triIssued < p.triCount) fetchTriangle(th, now + 1);  // the leaf's next triangle
            progressed = true;
        } else {
            ++st.geometryIdleCycles;
        }
        if (progressed) lastProgress = now;
        ++now;
        if (busy() && now - lastProgress > cfg.watchdogCycles)
            throw RteDeadlock(describe("watchdog: no progress for " + std::to_string(cfg.watchdogCycles) + " cycles"));
    }
    bool busy() const { return !input.empty() || activeThreads > 0 || parkedPackets > 0 || buffered > 0; }
    uint64_t nextEvent() const {
        if (canPrefetch()) return now;
        uint64_t t = kNever;
        if (!idleThreads.empty() && !ioBuffer.empty()) t = std::min(t, ioBuffer.front().ready);
        if (!travPipe.empty()) t = std::min(t, travPipe.front().done);
        if (!geomPipe.empty()) t = std::min(t, geomPipe.front().done);
        if (!wake.empty()) t = std::min(t, std::get<0>(wake.top()));
        t = std::min(t, travReady.next(now));
        t = std::min(t, geomReady.next(now));
        return t == kNever ? t : std::max(t, now);
    }
    std::string describe(const std::string& why) const {
        return "RTE deadlock at cycle " + std::to_string(now) + ": " + why + " (input rays " +
               std::to_string(input.size()) + ", active threads " + std::to_string(activeThreads) +
               ", parked packets " + std::to_string(parkedPackets) + ", buffered packets " + std::to_string(buffered) +
               ", in pipelines " + std::to_string(travPipe.size() + geomPipe.size()) + ")";
    }
    uint64_t advance() {
        uint64_t start = now;
        while (busy()) {
            uint64_t t = nextEvent();
            if (t == kNever) throw RteDeadlock(describe("rays are pending but no component can act"));
            if (t - now > cfg.watchdogCycles) throw RteDeadlock(describe("the next event is beyond the watchdog"));
            if (t > now) {  // nothing can happen before t: skip, as ticking would
                st.traversalIdleCycles += t - now, st.geometryIdleCycles += t - now;
                lastProgress = t - 1;
                now = t;
            }
            tick();
            if (!results.empty()) break;
        }
        return now - start;
    }
};

RteUnit::RteUnit(const RteAccel& accel, const RteConfig& config, RteMemory* memory)
    : impl_(std::make_unique<Impl>(accel, config, memory)) {}
RteUnit::~RteUnit() = default;

void RteUnit::submit(const Ray& ray, uint32_t tag, RteQueueEnd end) {
    InputRay r{ray, tag, impl_->now};
    if (end == RteQueueEnd::Front)
        impl_->input.push_front(r);
    else
        impl_->input.push_back(r);
}
bool RteUnit::busy() const { return impl_->busy(); }
void RteUnit::tick() { impl_->tick(); }
uint64_t RteUnit::advance() { return impl_->advance(); }
const std::vector<RteResult>& RteUnit::results() const { return impl_->results; }
void RteUnit::clearResults() { impl_->results.clear(); }
uint64_t RteUnit::cycle() const { return impl_->now; }
const RteStats& RteUnit::stats() const { return impl_->st; }
const RteConfig& RteUnit::config() const { return impl_->cfg; }

void runRteWorkload(RteUnit& unit, RteWorkload& workload) {
    workload.start(unit);
    std::vector<RteResult> batch;
    while (unit.busy()) {
        unit.advance();
        batch.assign(unit.results().begin(), unit.results().end());
        unit.clearResults();
        for (const RteResult& r : batch) workload.consume(r, unit);
    }
}

}  // namespace rl
