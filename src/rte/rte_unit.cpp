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
#include <bit>
#include <cmath>
#include <exception>
#include <functional>
#include <queue>
#include <string>
#include <thread>
#include <tuple>
#include <utility>

#include "rte/rte_accel.h"
#include "rte/rte_cache.h"
#include "rte/rte_packet.h"    // the functional half: a packet's traversal, recorded
#include "rte/rte_traverse.h"  // rteSafeInverse: the reference traversal's arithmetic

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
    const TraceOp* op = nullptr;  // next op of Packet::ops (null: the first, once traced)
    uint32_t popsDone = 0;        // of the pops riding on it (a spilled entry interrupts them)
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
    void pushBounded(const T& x) { buf[(head + count++) & mask] = x; }  // the caller knows it is not full
    void pushFront(const T& x) {
        if (full()) grow();
        head = (head + mask) & mask, buf[head] = x, ++count;
    }
};

// Threads waiting for a cycle: for their data (to enter the traversal or geometry pipeline) or
// for a spilled stack entry. A wheel of kSlots cycles keeps each cycle's waiters in request
// order (pushes come in request order); waits beyond the wheel go to a heap, merged back by
// request order. mature() hands over what is due in (cycle, request) order, as one priority
// queue per kind would, without its log n per thread.
class WaitWheel {
 public:
    enum Kind : uint8_t { Traversal, Geometry, Stack };
    static constexpr uint32_t kSlots = 1024;

    void init(uint32_t threads) {
        link_.assign(threads, -1), kind_.assign(threads, Traversal), seq_.assign(threads, 0);
        std::fill(std::begin(head_), std::end(head_), -1), std::fill(std::begin(tail_), std::end(tail_), -1);
        std::fill(std::begin(bits_), std::end(bits_), 0ull);
    }
    bool empty() const { return queued_ == 0 && far_.empty(); }
    // `ready` > `now` (the cycle being ticked).
    void push(uint64_t ready, uint64_t now, uint64_t seq, uint32_t th, Kind k) {
        kind_[th] = k, seq_[th] = seq;
        if (ready - now >= kSlots) return far_.emplace(ready, seq, th);
        const uint32_t s = uint32_t(ready) & (kSlots - 1);
        link_[th] = -1;
        if (tail_[s] < 0)
            head_[s] = int32_t(th), bits_[s >> 6] |= 1ull << (s & 63);
        else
            link_[uint32_t(tail_[s])] = int32_t(th);
        tail_[s] = int32_t(th), ++queued_;
    }
    // The earliest cycle anyone waits for (kNever: none); no wait is before `now` (the next cycle to tick).
    uint64_t earliest(uint64_t now) const {
        uint64_t t = far_.empty() ? ~0ull : std::get<0>(far_.top());
        if (queued_ == 0) return t;
        const uint32_t start = uint32_t(now) & (kSlots - 1);
        for (uint32_t k = 0; k <= kSlots / 64; ++k) {  // word by word from `start`, once around
            const uint32_t w = ((start >> 6) + k) & (kSlots / 64 - 1);
            uint64_t m = bits_[w];
            if (k == 0) m &= ~0ull << (start & 63);
            if (k == kSlots / 64) m &= (start & 63) ? ~(~0ull << (start & 63)) : 0ull;
            if (!m) continue;
            const uint32_t s = (w << 6) | uint32_t(std::countr_zero(m));
            return std::min(t, now + ((s - start) & (kSlots - 1)));
        }
        return t;
    }
    // Calls due(thread, kind) for every wait for `cycle`, in request order (no wait is earlier).
    template <class Due>
    void mature(uint64_t cycle, Due&& due) {
        const uint32_t s = uint32_t(cycle) & (kSlots - 1);
        int32_t th = (bits_[s >> 6] >> (s & 63) & 1) ? head_[s] : -1;
        if (th >= 0) {
            head_[s] = tail_[s] = -1, bits_[s >> 6] &= ~(1ull << (s & 63));
        }
        while (!far_.empty() && std::get<0>(far_.top()) <= cycle) {  // merge the far ones in by request order
            const auto [ready, seq, f] = far_.top();
            far_.pop();
            while (th >= 0 && seq_[uint32_t(th)] < seq) th = dueNext(uint32_t(th), due);
            due(f, kind_[f]);
        }
        while (th >= 0) th = dueNext(uint32_t(th), due);
    }

 private:
    int32_t head_[kSlots], tail_[kSlots];
    uint64_t bits_[kSlots / 64];  // slots with waiters
    std::vector<int32_t> link_;   // per thread: the next in its slot
    std::vector<Kind> kind_;
    std::vector<uint64_t> seq_;
    uint32_t queued_ = 0;
    WaitQueue far_;

    template <class Due>
    int32_t dueNext(uint32_t th, Due& due) {
        const int32_t next = link_[th];
        --queued_;
        due(th, kind_[th]);
        return next;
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
// waits on a busy worker; results do not depend on who did. The queue is a single-producer
// single-consumer ring and the worker spins while work comes in, so that handing over a packet
// costs no system call; it sleeps after kIdleSpins empty polls.
class TraceWorker {
 public:
    using Trace = std::function<void(Packet&)>;
    explicit TraceWorker(Trace trace) : trace_(std::move(trace)), ring_(kCapacity), thread_([this] { loop(); }) {}
    ~TraceWorker() {
        stop_.store(true);
        wakeups_.fetch_add(1);
        wakeups_.notify_one();
        thread_.join();
    }
    void submit(Packet* p) {
        // Release: a worker that claims the packet from an older, stale ring entry sees its new rays.
        p->traceState.store(kQueued, std::memory_order_release);
        const uint64_t t = tail_.load(std::memory_order_relaxed);
        if (t - head_.load(std::memory_order_acquire) == kCapacity) return;  // full: wait() traces it
        ring_[t & (kCapacity - 1)] = p;
        tail_.store(t + 1);  // seq_cst, as `sleeping_` below: the worker sees the packet or is woken
        if (sleeping_.load()) {
            wakeups_.fetch_add(1);
            wakeups_.notify_one();
        }
    }
    // The trace of `p` is complete when this returns; rethrows what the tracer threw.
    void wait(Packet& p) {
        if (claim(p)) run(p);
        while (p.traceState.load(std::memory_order_acquire) != kDone) pause();
        if (p.traceError) std::rethrow_exception(std::exchange(p.traceError, nullptr));
    }

 private:
    static constexpr uint32_t kQueued = 0, kTracing = 1, kDone = 2;
    static constexpr uint64_t kCapacity = 4096;
    static constexpr int kIdleSpins = 1 << 16;
    Trace trace_;
    std::vector<Packet*> ring_;
    std::atomic<uint64_t> head_{0}, tail_{0};
    std::atomic<bool> sleeping_{false}, stop_{false};
    std::atomic<uint32_t> wakeups_{0};
    std::thread thread_;

    static void pause() {
#if defined(__x86_64__)
        __builtin_ia32_pause();
#endif
    }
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
        int idle = 0;
        while (!stop_.load(std::memory_order_relaxed)) {
            const uint64_t h = head_.load(std::memory_order_relaxed);
            if (h != tail_.load(std::memory_order_acquire)) {
                Packet* p = ring_[h & (kCapacity - 1)];
                head_.store(h + 1, std::memory_order_release);
                if (claim(*p)) run(*p);
                idle = 0;
                continue;
            }
            if (++idle < kIdleSpins) {
                pause();
                continue;
            }
            const uint32_t seen = wakeups_.load();
            sleeping_.store(true);
            if (head_.load() == tail_.load() && !stop_.load()) wakeups_.wait(seen);
            sleeping_.store(false);
            idle = 0;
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
    std::vector<PacketTiming> timing;           // per packet, the clock's side while it waits in a queue
    std::vector<PacketTiming> thr;              // per hardware thread, its packet's while it runs
    std::vector<uint32_t> freePackets;
    std::vector<int32_t> threadPacket;  // -1: idle
    std::vector<uint32_t> idleThreads;
    uint32_t activeThreads = 0;
    // Threads whose data is there, oldest first (one enters each pipeline per cycle), threads whose
    // spilled stack entry is back, and threads waiting for either.
    Ring<uint32_t> travNow, geomNow, wakeNow;
    WaitWheel waits;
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
        thr.resize(cfg.threads);
        for (uint32_t t = cfg.threads; t-- > 0;) idleThreads.push_back(t);
        input.init(1024);
        travNow.init(cfg.threads), geomNow.init(cfg.threads), wakeNow.init(cfg.threads);
        waits.init(cfg.threads);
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
    template <bool kVertex>
    uint64_t readL1(RteCache& cache, RteCacheStats& s, uint32_t addr, uint32_t bytes) {
        s.bytesServed += bytes;
        uint64_t ready = now;
        const uint32_t lb = cache.lineBytes();
        auto fill = [this, lb](uint64_t line, uint64_t c) { return fillL1(line, lb, kVertex, c); };
        for (uint32_t a = addr & ~(lb - 1), end = addr + bytes; a < end; a += lb) {
            const uint64_t r = cache.access(a, now, s, fill);
            ready = r > ready ? r : ready;
        }
        return ready;
    }

    // ---- thread scheduling: replaying the packet's recorded traversal ----
    void fetchNode(uint32_t th, uint32_t node) {
        uint64_t ready = readL1<false>(nodeL1, st.nodeL1, accel.nodeAddress(node), accel.nodeSize);
        if (ready <= now)
            travNow.pushBounded(th);
        else
            waits.push(ready, now, seq++, th, WaitWheel::Traversal);
    }
    void fetchRecord(uint32_t th, uint64_t notBefore) {
        const PacketTiming& t = thr[th];
        uint32_t addr = t.instanceOp ? accel.instAddress(t.leafFirst) : accel.triAddress(t.leafFirst + t.issued);
        uint32_t bytes = t.instanceOp ? kRteInstanceSize : kRteTriSize;
        uint64_t ready = std::max(readL1<true>(vertexL1, st.vertexL1, addr, bytes), notBefore);
        if (ready <= now)
            geomNow.pushBounded(th);
        else
            waits.push(ready, now, seq++, th, WaitWheel::Geometry);
    }
    // Runs the packet's next op: first the stack pushes and pops riding on it, then the op.
    void step(uint32_t th) {
        PacketTiming& t = thr[th];
        const TraceOp& op = *t.op;
        __builtin_prefetch(&op + 8);  // host-side: the trace was written on the tracer's core
        if (op.flags & TraceOp::kPush && op.op != Op::Leaf) {
            if (t.onChip < stackCap) {
                ++t.onChip;
            } else {  // the bottom-most on-chip entry (or this one, without stack memory) goes to memory
                memAccess(0, cfg.stackEntryBytes, true, Source::Stack, now);
                st.stackSpillBytes += cfg.stackEntryBytes;
            }
            ++t.stackSize;
            st.maxStackDepth = std::max<uint64_t>(st.maxStackDepth, t.stackSize);
        }
        for (const uint32_t pops = op.pops(); t.popsDone < pops; ++t.popsDone) {
            if (t.onChip == 0) {  // the top entry was spilled: read it back (wakeUp), then pop
                uint64_t ready = memAccess(0, cfg.stackEntryBytes, false, Source::Stack, now);
                st.stackSpillBytes += cfg.stackEntryBytes;
                waits.push(ready, now, seq++, th, WaitWheel::Stack);
                return;
            }
            --t.onChip, --t.stackSize;
        }
        t.popsDone = 0, ++t.op;
        switch (op.op) {
            case Op::Node:
                return fetchNode(th, op.a);
            case Op::Leaf:
                t.instanceOp = op.flags & TraceOp::kInstance, t.leafFirst = op.a, t.leafCount = op.b;
                t.issued = t.inFlight = 0;
                return fetchRecord(th, now);
            case Op::Park:
                return park(th, op.a);
            case Op::Cross:
                return dissolve(th);
            case Op::End:
                return finish(th);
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
        t = thr[th];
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
                l.o = r.ray.origin, l.d = r.ray.dir, l.inv = rteSafeInverse(r.ray.dir);
                l.tmin = r.ray.tmin, l.tmax = r.ray.tmax, l.tag = r.tag, l.submit = r.submit;
                p.setLane(p.count++, l);
                input.pop();
            }
            p.fromInput = true;  // the tracer clips the rays to the root's box
            ++st.packets;
            bytes = p.count * cfg.rayBytes;
            traceNow = true;
        }
        if (traceNow) {
            Packet& p = *pool[id];
            timing[id].op = nullptr;
            if (worker)
                worker->submit(&p);
            else
                trace(p);
        }
        st.rayBytes += bytes;
        ++buffered;
        ioBuffer.pushBounded({id, memAccess(0, bytes, false, Source::Rays, now)});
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
        PacketTiming& t = thr[th];
        t = timing[id];
        if (!t.op) t.op = p.ops.data();
        t.onChip = std::min(t.stackSize, stackCap);
        step(th);
    }
    void wakeUp(uint32_t th) {  // a spilled stack entry is back on chip
        ++thr[th].onChip;
        step(th);
    }
    // The geometry unit's result: after a leaf's last triangle, or the ray transformation, the traversal goes on.
    void completeGeometry(uint32_t th) {
        PacketTiming& t = thr[th];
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
        waits.mature(now, [this](uint32_t th, WaitWheel::Kind k) {
            (k == WaitWheel::Traversal ? travNow : k == WaitWheel::Geometry ? geomNow : wakeNow).push(th);
        });
        // One thread enters each pipeline per cycle, so at most one leaves it.
        if (!travPipe.empty() && travPipe.front().done == now) {
            uint32_t th = travPipe.front().thread;
            travPipe.pop();
            step(th);
            progressed = true;
        }
        if (!geomPipe.empty() && geomPipe.front().done == now) {
            uint32_t th = geomPipe.front().thread;
            geomPipe.pop();
            completeGeometry(th);
            progressed = true;
        }
        while (!wakeNow.empty()) {
            uint32_t th = wakeNow.front();
            wakeNow.pop();
            wakeUp(th);
            progressed = true;
        }
        if (!idleThreads.empty() || !ioBuffer.full()) {  // the IO unit has a thread to feed or room to read ahead
            deliver();
            prefetch();
        }
        if (!travNow.empty()) {
            uint32_t th = travNow.front();
            travNow.pop();
            travPipe.pushBounded({now + cfg.traversalLatency, th});
            ++st.traversalSteps;
            progressed = true;
        }
        if (!geomNow.empty()) {
            uint32_t th = geomNow.front();
            geomNow.pop();
            PacketTiming& t = thr[th];
            geomPipe.pushBounded({now + cfg.geometryLatency, th});
            ++t.issued, ++t.inFlight, ++st.geometryOps;
            if (t.issued < t.leafCount) fetchRecord(th, now + 1);  // the leaf's next triangle
            progressed = true;
        }
        if (progressed) lastProgress = now;
        ++now;
        if (now - lastProgress > cfg.watchdogCycles && busy())
            throw RteDeadlock(describe("watchdog: no progress for " + std::to_string(cfg.watchdogCycles) + " cycles"));
    }
    bool busy() const { return !input.empty() || activeThreads > 0 || parkedPackets > 0 || buffered > 0; }
    uint64_t nextEvent() const {
        if (!travNow.empty() || !geomNow.empty()) return now;
        if ((!travPipe.empty() && travPipe.front().done == now) || (!geomPipe.empty() && geomPipe.front().done == now))
            return now;
        if (canPrefetch()) return now;
        uint64_t t = kNever;
        if (!idleThreads.empty() && !ioBuffer.empty()) t = std::min(t, ioBuffer.front().ready);
        if (!travPipe.empty()) t = std::min(t, travPipe.front().done);
        if (!geomPipe.empty()) t = std::min(t, geomPipe.front().done);
        if (t <= now) return now;
        t = std::min(t, waits.earliest(now));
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
const RteStats& RteUnit::stats() const {
    // Every cycle before `now` was ticked or skipped, and a pipeline takes at most one thread a
    // cycle: the idle cycles are the others (counted here, not in every tick).
    RteStats& st = impl_->st;
    st.traversalIdleCycles = impl_->now - st.traversalSteps, st.geometryIdleCycles = impl_->now - st.geometryOps;
    return st;
}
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
