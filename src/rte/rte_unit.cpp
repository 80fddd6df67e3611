// The RTE cycle model (rte_unit.h), its timing half: what each packet's traversal
// does (which nodes, leaves, pushes and pops) is recorded once by the tracer of
// rte_packet.h when the packet's rays are fixed, and replayed here against the
// caches, pipelines, stack memory and queues. One tick is one clock cycle, in this order:
//   1. the traversal and geometry pipelines retire what entered them `latency` cycles ago,
//      and the thread goes on with its packet's next recorded operation;
//   2. threads whose memory request (rays, a spilled stack entry) completed fetch their next node;
//   3. the IO unit hands one packet of up to 4 rays to an idle thread;
//   4. each pipeline accepts one thread whose data has arrived (oldest first).
// Cache misses and memory requests return their completion cycle (rte_cache.h),
// so threads sleep in ready queues instead of being polled every cycle.
#include "rte/rte_unit.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <functional>
#include <mutex>
#include <queue>
#include <string>
#include <thread>
#include <tuple>
#include <utility>

#include "rte/rte_accel.h"
#include "rte/rte_cache.h"
#include "rte/rte_packet.h"    // the functional half: a packet's traversal, recorded
#include "rte/rte_traverse.h"  // kRteWiden: the reference traversal's arithmetic

namespace rl {

uint64_t RteLatencyMemory::access(const RteMemoryRequest& request, uint64_t cycle) {
    if (bytesPerCycle_ <= 0.0) return cycle + latency_;
    double start = std::max(double(cycle), channelFree_);
    channelFree_ = start + double(request.bytes) / bytesPerCycle_;
    return uint64_t(std::ceil(start)) + latency_;
}

namespace {

namespace hd = rte_header;
using rte_detail::Entry;
using rte_detail::kNoStack;
using rte_detail::Lane;
using rte_detail::Op;
using rte_detail::Packet;
using rte_detail::TraceOp;
constexpr float kWiden = kRteWiden;  // as rte_traverse.cpp: the same hits
constexpr uint64_t kNever = ~uint64_t(0);
using Source = RteMemoryRequest::Source;

// One ray's stack entry while it waits in a treelet queue: node and its interval.
struct RayEntry {
    uint32_t node = 0;
    uint8_t bottom = 0;
    float lo = 0.f, hi = 0.f;
};

// What the clock knows of a packet: where it is in its recorded traversal, its stack as the
// on-chip memory sees it, the leaf the geometry unit works on, the queue it waits in.
struct PacketTiming {
    uint32_t cursor = 0;  // next op of Packet::ops
    uint32_t stackSize = 0, onChip = 0;
    uint32_t treelet = 0;
    uint32_t leafFirst = 0, leafCount = 0, issued = 0, inFlight = 0;
    bool instanceOp = false;
};

struct InputRay {
    Ray ray;
    uint32_t tag;
    uint64_t submit;
};

using Wait = std::tuple<uint64_t, uint64_t, uint32_t>;  // (cycle, sequence, thread): oldest first
using WaitQueue = std::priority_queue<Wait, std::vector<Wait>, std::greater<Wait>>;

// FIFO on a power-of-two ring that grows; push_front for rays spawned by shading. Unlike
// std::deque it allocates nothing once grown.
template <class T>
struct Ring {
    std::vector<T> buf;
    size_t head = 0, count = 0, mask = 0;
    void init(size_t capacity) {
        size_t c = 1;
        while (c < capacity) c <<= 1;
        buf.assign(c, T{}), mask = c - 1, head = count = 0;
    }
    bool empty() const { return count == 0; }
    size_t size() const { return count; }
    bool full() const { return count == buf.size(); }
    const T& front() const { return buf[head]; }
    void pop() { head = (head + 1) & mask, --count; }
    void grow() {
        std::vector<T> next(std::max<size_t>(2 * buf.size(), 16));
        for (size_t i = 0; i < count; ++i) next[i] = buf[(head + i) & mask];
        buf.swap(next), head = 0, mask = buf.size() - 1;
    }
    void push(const T& x) {
        if (full()) grow();
        buf[(head + count++) & mask] = x;
    }
    void pushFront(const T& x) {
        if (full()) grow();
        head = (head + mask) & mask, buf[head] = x, ++count;
    }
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
    uint32_t thread;
};
struct Buffered {
    uint32_t packet;
    uint64_t ready;
};

}  // namespace

// Traces packets on a host thread of its own, ahead of the clock (rte_packet.h): the clock
// queues a packet when its rays are fixed (the IO unit reads it) and needs its trace a memory
// latency later, when a thread takes it. Whoever comes first traces it, so the clock never
// waits on a busy worker; results do not depend on who did.
class TraceWorker {
 public:
    using Trace = std::function<void(Packet&)>;
    explicit TraceWorker(Trace trace) : trace_(std::move(trace)), thread_([this] { loop(); }) {}
    ~TraceWorker() {
        stop_.store(true);
        pushed_.fetch_add(1);
        pushed_.notify_one();
        thread_.join();
    }
    void submit(Packet* p) {
        p->traceState.store(kQueued, std::memory_order_relaxed);
        std::lock_guard<std::mutex> lock(mutex_);
        jobs_.push(p);
        pushed_.fetch_add(1, std::memory_order_release);
        pushed_.notify_one();
    }
    // The trace of `p` is complete when this returns; rethrows what the tracer threw.
    void wait(Packet& p) {
        if (claim(p)) run(p);
        for (int spins = 0; p.traceState.load(std::memory_order_acquire) != kDone; ++spins)
            if (spins > 64) std::this_thread::yield();
        if (p.traceError) std::rethrow_exception(std::exchange(p.traceError, nullptr));
    }

 private:
    static constexpr uint32_t kQueued = 0, kTracing = 1, kDone = 2;
    Trace trace_;
    std::mutex mutex_;
    Ring<Packet*> jobs_;
    std::atomic<uint64_t> pushed_{0};
    std::atomic<bool> stop_{false};
    std::thread thread_;

    static bool claim(Packet& p) {
        uint32_t expected = kQueued;
        return p.traceState.compare_exchange_strong(expected, kTracing, std::memory_order_acq_rel);
    }
    void run(Packet& p) {
        try {
            trace_(p);
        } catch (...) {
            p.traceError = std::current_exception();
        }
        p.traceState.store(kDone, std::memory_order_release);
    }
    void loop() {
        uint64_t seen = 0;
        while (!stop_.load()) {
            Packet* p = nullptr;
            {
                std::lock_guard<std::mutex> lock(mutex_);
                if (!jobs_.empty()) p = jobs_.front(), jobs_.pop();
            }
            if (p) {
                if (claim(*p)) run(*p);
                continue;
            }
            uint64_t now = pushed_.load(std::memory_order_acquire);
            if (now == seen) pushed_.wait(now);
            seen = pushed_.load();
        }
    }
};

struct RteUnit::Impl {
    const RteAccel& accel;
    RteConfig cfg;
    RteLatencyMemory ownMemory;
    RteMemory* memory;
    RteCache nodeL1, vertexL1, l2;
    RteStats st;
    uint64_t now = 0, seq = 0, lastProgress = 0;
    bool progressed = false;
    uint32_t stackCap;

    Ring<InputRay> input;
    std::vector<std::unique_ptr<Packet>> pool;  // stable addresses: the trace worker holds them
    std::vector<PacketTiming> timing;           // per packet, the clock's side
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
    std::vector<Ring<uint32_t>> parked;
    std::vector<uint64_t> parkedRays;
    uint64_t parkedPackets = 0, buffered = 0;
    uint32_t active = 0, rootTreelet = 0;
    // Ray queues: per node, the queued packet still taking rays that enter there (-1: none);
    // the rays' own stacks, pooled so that queueing allocates nothing once warm.
    bool rayQueues;
    std::vector<int32_t> openPacket;
    std::vector<std::vector<RayEntry>> carried;
    std::vector<uint32_t> freeCarried;
    std::unique_ptr<TraceWorker> worker;  // null: packets are traced on the clock's thread

    Impl(const RteAccel& a, const RteConfig& c, RteMemory* m, bool traceThread)
        : accel(a),
          cfg(c),
          ownMemory(c.memoryLatency, c.memoryBytesPerCycle),
          memory(m ? m : &ownMemory),
          nodeL1(c.nodeCache),
          vertexL1(c.vertexCache),
          l2(c.l2 ? c.l2Cache : RteCacheConfig{64, 1, 64}) {
        validateRteConfig(cfg);
        if (a.bytes.size() < hd::kSize || rteLoadU32(a.bytes.data(), hd::kMagicOff) != hd::kMagic || a.numNodes == 0)
            throw std::invalid_argument("RteUnit: not an RTE memory image (rte_accel.h)");
        if (uint32_t(std::max(a.depth, 1) - 1) > cfg.maxStackDepth)
            throw std::invalid_argument("RteUnit: the tree is " + std::to_string(a.depth) +
                                        " levels deep, deeper than the stack (maxStackDepth " +
                                        std::to_string(cfg.maxStackDepth) + "); build it with maxDepth " +
                                        std::to_string(cfg.maxStackDepth + 1));
        stackCap = cfg.onChipStackEntriesPerThread();
        threadPacket.assign(cfg.threads, -1);
        for (uint32_t t = cfg.threads; t-- > 0;) idleThreads.push_back(t);
        input.init(1024);
        travReady.now.init(cfg.threads), geomReady.now.init(cfg.threads);
        travPipe.init(cfg.traversalLatency + 1), geomPipe.init(cfg.geometryLatency + 1);
        ioBuffer.init(cfg.ioBufferPackets);
        treelets = cfg.treelets && !a.treeletBytes.empty();
        size_t numTreelets = treelets ? a.treeletBytes.size() : 1;
        parked.resize(numTreelets);
        for (Ring<uint32_t>& q : parked) q.init(4);
        parkedRays.assign(numTreelets, 0);
        rootTreelet = treelets ? a.treeletOf[0] : 0;
        active = rootTreelet;
        rayQueues = treelets && cfg.treeletQueues == RteTreeletQueues::Rays;
        if (rayQueues) openPacket.assign(a.numNodes, -1);
        if (traceThread && std::thread::hardware_concurrency() > 1)
            worker = std::make_unique<TraceWorker>([this](Packet& p) { trace(p); });
    }

    void trace(Packet& p) const {
        rte_detail::tracePacket(accel, treelets ? accel.treeletOf.data() : nullptr, rayQueues, cfg.maxStackDepth, p);
    }
    Packet& packetOf(uint32_t th) { return *pool[uint32_t(threadPacket[th])]; }
    PacketTiming& timingOf(uint32_t th) { return timing[uint32_t(threadPacket[th])]; }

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

    // ---- thread scheduling: replaying the packet's recorded traversal ----
    void fetchNode(uint32_t th, uint32_t node) {
        uint64_t ready = readL1(nodeL1, st.nodeL1, false, accel.nodeAddress(node), accel.nodeSize);
        travReady.push(ready, now, seq++, th);
    }
    void fetchRecord(uint32_t th, uint64_t notBefore) {
        const PacketTiming& t = timingOf(th);
        uint32_t addr = t.instanceOp ? accel.instAddress(t.leafFirst) : accel.triAddress(t.leafFirst + t.issued);
        uint32_t bytes = t.instanceOp ? kRteInstanceSize : kRteTriSize;
        uint64_t ready = readL1(vertexL1, st.vertexL1, true, addr, bytes);
        geomReady.push(std::max(ready, notBefore), now, seq++, th);
    }
    // Runs the packet's ops up to the next one that takes a unit, memory or a queue.
    void step(uint32_t th) {
        const Packet& p = packetOf(th);
        PacketTiming& t = timingOf(th);
        for (;;) {
            const TraceOp& op = p.ops[t.cursor];
            switch (op.op) {
                case Op::Push:  // the bottom-most on-chip entry (or this one, without stack memory) goes to memory
                    if (t.onChip < stackCap) {
                        ++t.onChip;
                    } else {
                        memAccess(0, cfg.stackEntryBytes, true, Source::Stack, now);
                        st.stackSpillBytes += cfg.stackEntryBytes;
                    }
                    ++t.stackSize, ++t.cursor;
                    st.maxStackDepth = std::max<uint64_t>(st.maxStackDepth, t.stackSize);
                    continue;
                case Op::Pop:
                    if (t.onChip == 0) {  // the top entry was spilled: read it back, then pop
                        uint64_t ready = memAccess(0, cfg.stackEntryBytes, false, Source::Stack, now);
                        st.stackSpillBytes += cfg.stackEntryBytes;
                        wake.emplace(ready, seq++, th);
                        return;
                    }
                    --t.onChip, --t.stackSize, ++t.cursor;
                    continue;
                case Op::Node:
                    ++t.cursor;
                    return fetchNode(th, op.a);
                case Op::Leaf:
                    ++t.cursor;
                    t.instanceOp = op.instance, t.leafFirst = op.a, t.leafCount = op.b, t.issued = t.inFlight = 0;
                    return fetchRecord(th, now);
                case Op::Park:
                    ++t.cursor;
                    return park(th, op.a);
                case Op::Cross:
                    return dissolve(th);
                case Op::End:
                    return finish(th);
            }
        }
    }
    void release(uint32_t th) {
        freePackets.push_back(uint32_t(threadPacket[th]));
        threadPacket[th] = -1;
        idleThreads.push_back(th);
        --activeThreads;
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
    uint32_t parkedBytes(const Packet& p, const PacketTiming& t) const {
        return p.count * (cfg.rayBytes + cfg.rayStateBytes) + (t.stackSize + 1) * cfg.stackEntryBytes;
    }
    // Treelet crossing with packet queues: the packet joins the other treelet's queue whole.
    void park(uint32_t th, uint32_t treelet) {
        uint32_t id = uint32_t(threadPacket[th]);
        const Packet& p = *pool[id];
        PacketTiming& t = timing[id];
        uint32_t bytes = parkedBytes(p, t);
        memAccess(0, bytes, true, Source::Rays, now);
        st.rayBytes += bytes;
        ++st.treeletCrossings;
        t.treelet = treelet;
        parked[treelet].push(id);
        parkedRays[treelet] += p.count;
        ++parkedPackets;
        threadPacket[th] = -1;
        idleThreads.push_back(th);
        --activeThreads;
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
            const Packet& q = *pool[uint32_t(open)];
            if (q.cur.bottom != next.bottom || (next.bottom && q.instance != l.instance)) open = -1;
        }
        if (open < 0) {
            open = int32_t(newPacket());
            Packet& q = *pool[uint32_t(open)];
            q.count = 0, q.stack.clear(), q.treelet = t, q.instance = l.instance;
            q.cur = Entry{};
            q.cur.node = next.node, q.cur.bottom = next.bottom;
            timing[uint32_t(open)] = PacketTiming{};
            timing[uint32_t(open)].treelet = t;
            parked[t].push(uint32_t(open));
            ++parkedPackets, ++st.packetsReformed;
        }
        Packet& q = *pool[uint32_t(open)];
        const uint32_t k = q.count++;
        q.setLane(k, l);
        q.cur.lo[k] = next.lo, q.cur.hi[k] = next.hi, q.cur.mask |= uint8_t(1u << k);
        if (q.count == kRteRaysPerThread) open = -1;
        ++parkedRays[t], ++st.raysQueued;
        const uint32_t bytes = queuedRayBytes(l);
        memAccess(0, bytes, true, Source::Rays, now);
        st.rayBytes += bytes;
    }
    // A treelet crossing with ray queues: the packet dissolves. Each ray takes its shared-stack
    // entries into its own stack and is queued at its next node: the crossing entry's for the
    // rays that enter it, the top of its own stack for the others (or it is done).
    void dissolve(uint32_t th) {
        Packet& p = packetOf(th);
        const Entry& e = p.cross;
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

    // ---- IO unit and the lazy treelet scheduler ----
    uint64_t queueRays(uint32_t t) const { return parkedRays[t] + (t == rootTreelet ? input.size() : 0); }

    Entry rootEntry(const Packet& p) const {
        Entry e;
        e.node = 0;
        const uint8_t* img = accel.bytes.data();
        auto vec = [&](uint32_t o) { return Vec3(rteLoadF32(img, o), rteLoadF32(img, o + 4), rteLoadF32(img, o + 8)); };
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
            pool.push_back(std::make_unique<Packet>());
            pool.back()->stack.reserve(cfg.maxStackDepth);
            timing.emplace_back();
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
    // Reads the next packet of the active queue into the IO buffer (one per cycle). A packet whose
    // rays are now fixed is traced (rte_packet.h) while its rays come in.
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
        Ring<uint32_t>& q = parked[treelets ? active : 0];
        if (q.empty() && !canFormPacket()) return;  // the root's rays are too few to form a packet yet
        progressed = true;
        uint32_t id, bytes = 0;
        bool traceNow = false;
        if (!q.empty()) {  // a queued packet: its rays, ray states and stack come back from memory
            id = q.front();
            q.pop();
            Packet& p = *pool[id];
            const PacketTiming& t = timing[id];
            parkedRays[t.treelet] -= p.count;
            --parkedPackets;
            if (rayQueues) {  // the packet re-forms from its rays' states; it takes no more rays
                if (openPacket[p.cur.node] == int32_t(id)) openPacket[p.cur.node] = -1;
                for (uint32_t i = 0; i < p.count; ++i) bytes += queuedRayBytes(p.lane[i]);
                traceNow = true;
            } else {
                bytes = parkedBytes(p, t);
            }
        } else {  // up to 4 new rays from the input queue
            id = newPacket();
            Packet& p = *pool[id];
            p.count = 0, p.stack.clear(), p.treelet = rootTreelet, p.instance = 0;
            timing[id] = PacketTiming{};
            timing[id].treelet = rootTreelet;
            while (p.count < kRteRaysPerThread && !input.empty()) {
                const InputRay& r = input.front();
                Lane l;
                l.o = r.ray.origin, l.d = r.ray.dir, l.inv = rte_detail::rteSafeInverse(r.ray.dir);
                l.tmin = r.ray.tmin, l.tmax = r.ray.tmax, l.tag = r.tag, l.submit = r.submit;
                p.setLane(p.count++, l);
                input.pop();
            }
            p.cur = rootEntry(p);
            ++st.packets;
            bytes = p.count * cfg.rayBytes;
            traceNow = true;
        }
        if (traceNow) {
            Packet& p = *pool[id];
            timing[id].cursor = 0;
            if (worker)
                worker->submit(&p);
            else
                trace(p);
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
        Packet& p = *pool[id];
        if (worker) worker->wait(p);
        PacketTiming& t = timing[id];
        t.onChip = std::min(t.stackSize, stackCap);
        step(th);
    }
    void wakeUp(uint32_t th) {  // a spilled stack entry is back on chip
        ++timingOf(th).onChip;
        step(th);
    }
    // The geometry unit's result: after a leaf's last triangle, or the ray transformation, the traversal goes on.
    void completeGeometry(uint32_t th) {
        PacketTiming& t = timingOf(th);
        --t.inFlight;
        if (t.instanceOp) {
            ++st.instanceTransforms;
            return step(th);
        }
        if (t.inFlight == 0 && t.issued == t.leafCount) step(th);
    }

    // ---- the clock ----
    void tick() {
        ++st.cyclesTicked;
        progressed = false;
        travReady.mature(now), geomReady.mature(now);
        while (!travPipe.empty() && travPipe.front().done == now) {
            uint32_t th = travPipe.front().thread;
            travPipe.pop();
            step(th);
            progressed = true;
        }
        while (!geomPipe.empty() && geomPipe.front().done == now) {
            uint32_t th = geomPipe.front().thread;
            geomPipe.pop();
            completeGeometry(th);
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
            travPipe.push({now + cfg.traversalLatency, th});
            ++st.traversalSteps;
            progressed = true;
        } else {
            ++st.traversalIdleCycles;
        }
        if (!geomReady.now.empty()) {
            uint32_t th = geomReady.now.front();
            geomReady.now.pop();
            PacketTiming& t = timingOf(th);
            geomPipe.push({now + cfg.geometryLatency, th});
            ++t.issued, ++t.inFlight, ++st.geometryOps;
            if (t.issued < t.leafCount) fetchRecord(th, now + 1);  // the leaf's next triangle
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

RteUnit::RteUnit(const RteAccel& accel, const RteConfig& config, RteMemory* memory, bool traceThread)
    : impl_(std::make_unique<Impl>(accel, config, memory, traceThread)) {}
RteUnit::~RteUnit() = default;

void RteUnit::submit(const Ray& ray, uint32_t tag, RteQueueEnd end) {
    InputRay r{ray, tag, impl_->now};
    if (end == RteQueueEnd::Front)
        impl_->input.pushFront(r);
    else
        impl_->input.push(r);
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
