// The resolved PT mapping settings and the SIMT statistics table (render/mapping/mapping.h).
#include "render/mapping/mapping.h"

#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "core/log.h"
#include "render/mapping/path_state.h"

namespace rl {

MappingConfig resolvePtMapping(const MappingConfig& c, uint64_t pixels, uint32_t defaultPool) {
    if (info(c.id).family != MappingFamily::Pt)
        throw std::invalid_argument(std::string("not a PT mapping: '") + nameOf(c.id) + "'");
    MappingConfig r = c;
    if (!r.kernels) r.kernels = 3;
    if (!r.pathsPerFrame) r.pathsPerFrame = pixels;
    // Path indices within a frame are 32-bit, kNoPath excluded; slot arrays index with 32 bits too.
    if (r.pathsPerFrame >= (uint64_t(1) << 31)) throw std::invalid_argument("--paths-per-frame must be below 2^31");
    // Estimated before allocation: 3 floats of results per path, and naive-mk's slots per path.
    const double bytesPerPath =
        12.0 + (r.id == Mapping::NaiveMk ? 4.0 * (PathSlots::kWords + ShadowSlots::kWords) : 0.0);
    if (double(r.pathsPerFrame) * bytesPerPath > kFrameMemoryBudgetBytes) {
        char line[320];
        std::snprintf(line, sizeof line,
                      "%s: %llu paths per frame x %.0f B = %.1f GiB, more than the %.0f GiB a frame may allocate per "
                      "path: lower --paths-per-frame (default: one per pixel) or --size",
                      nameOf(r.id), (unsigned long long)r.pathsPerFrame, bytesPerPath,
                      double(r.pathsPerFrame) * bytesPerPath / double(1u << 30),
                      kFrameMemoryBudgetBytes / double(1u << 30));
        throw std::invalid_argument(line);
    }
    // Path state in two slot arrays (threadsIn / threadsOut), shadow rays and hits.
    const double bytesPerLane = 4.0 * (2 * PathSlots::kWords + ShadowSlots::kWords + HitSlots::kWords);
    r.poolSize = lanePool(r, r.pathsPerFrame, bytesPerLane, "path state", defaultPool);
    return r;
}

uint32_t lanePool(const MappingConfig& c, uint64_t paths, double bytesPerLane, const std::string& what,
                  uint32_t defaultPool) {
    auto warps = [](uint64_t lanes) { return (lanes + kWarpSize - 1) / kWarpSize * kWarpSize; };
    const uint64_t byDefault = std::min<uint64_t>(defaultPool, paths / kPathsPerDefaultLane);
    uint64_t pool =
        std::min<uint64_t>(c.poolSize ? c.poolSize : std::max<uint64_t>(byDefault, kWarpSize), warps(paths));
    pool = warps(pool);
    if (pool * bytesPerLane <= kLaneMemoryBudgetBytes) {
        const std::string w = degenerateMappingWarning(c.id, pool, paths);
        if (!w.empty()) warn(w);
        return uint32_t(pool);
    }
    char line[320];
    const double gib = double(1u << 30);
    if (c.poolSize || bytesPerLane * kWarpSize > kLaneMemoryBudgetBytes) {
        std::snprintf(line, sizeof line,
                      "%s: %llu lanes x %.0f B of %s = %.1f GiB, more than the %.0f GiB a mapping may allocate "
                      "per lane: lower --pool-size or --max-depth",
                      nameOf(c.id), (unsigned long long)pool, bytesPerLane, what.c_str(), pool * bytesPerLane / gib,
                      kLaneMemoryBudgetBytes / gib);
        throw std::invalid_argument(line);
    }
    return uint32_t(uint64_t(kLaneMemoryBudgetBytes / bytesPerLane) / kWarpSize * kWarpSize);
}

std::string degenerateMappingWarning(Mapping id, uint64_t pool, uint64_t paths) {
    if (pool < paths) return "";
    const char* into = nullptr;
    switch (id) {
        case Mapping::RegenerationMk:
            into = "naive-mk with other kernels";
            break;
        case Mapping::RegenerationSk:
            into = "naive-sk";
            break;
        case Mapping::StreamingMk:
            into = "naive-mk with compaction";
            break;
        case Mapping::LvcBptSk:
        case Mapping::VcmSk:
        case Mapping::Ppm:
        case Mapping::Sppm:
        case Mapping::Pbpm:
            into = "a lane per path (NaivePTsk's schedule)";
            break;
        case Mapping::LvcBptMk:
        case Mapping::VcmMk:
            into = "a slot per camera path (NaivePTmk's schedule)";
            break;
        case Mapping::StreamingBpt:
        case Mapping::MultiBpt:
            into = "a thread per path pair (no thread regenerated)";
            break;
        default:
            return "";  // naive-mk, naive-sk, naive-bpt: no pool to regenerate
    }
    char line[400];
    std::snprintf(line, sizeof line,
                  "--pool-size: %llu lanes for %llu paths per frame, so no lane takes a second path and %s "
                  "degenerates into %s; lower --pool-size%s",
                  (unsigned long long)pool, (unsigned long long)paths, nameOf(id), into,
                  info(id).family == MappingFamily::Pt ? " or raise --paths-per-frame" : " or enlarge the image");
    return line;
}

static std::string bytes(double b) {
    char buf[32];
    if (b >= 1 << 30)
        std::snprintf(buf, sizeof buf, "%.2f GiB", b / (1 << 30));
    else if (b >= 1 << 20)
        std::snprintf(buf, sizeof buf, "%.2f MiB", b / (1 << 20));
    else
        std::snprintf(buf, sizeof buf, "%.1f KiB", b / 1024);
    return buf;
}

std::string formatMappingStats(const MappingStats& s) {
    std::string o;
    char line[256];
    std::snprintf(line, sizeof line, "mapping %s (%u kernel%s), %llu paths/frame, %llu lanes, %llu frames\n",
                  s.mapping.c_str(), s.kernelCount, s.kernelCount == 1 ? "" : "s", (unsigned long long)s.pathsPerFrame,
                  (unsigned long long)s.poolSize, (unsigned long long)s.frames);
    o += line;
    std::snprintf(line, sizeof line, "  %-26s %9s %10s %10s %14s %14s\n", "kernel", "launches", "lane util",
                  "occupancy", "loaded/frame", "stored/frame");
    o += line;
    const double frames = s.frames ? double(s.frames) : 1.0;
    for (const KernelStats& k : s.kernels) {
        std::snprintf(line, sizeof line, "  %-26s %9llu %9.1f%% %9.1f%% %14s %14s\n", k.name.c_str(),
                      (unsigned long long)k.launches, 100 * KernelStats::utilization(k.total),
                      100 * KernelStats::occupancy(k.total), bytes(k.total.bytesLoaded / frames).c_str(),
                      bytes(k.total.bytesStored / frames).c_str());
        o += line;
        std::string steps = "    utilization by step:";
        for (size_t i = 0; i < k.perStep.size() && i < 12; ++i) {
            std::snprintf(line, sizeof line, " %.0f%%", 100 * KernelStats::utilization(k.perStep[i]));
            steps += line;
        }
        if (k.perStep.size() > 12) steps += " ...";
        o += steps + "\n";
    }
    if (!s.liveAfterStep.empty()) {
        std::string q = "  paths in flight after each step (per frame):";
        for (size_t i = 0; i < s.liveAfterStep.size() && i < 12; ++i) {
            std::snprintf(line, sizeof line, " %.0f", s.liveAfterStep[i] / frames);
            q += line;
        }
        if (s.liveAfterStep.size() > 12) q += " ...";
        o += q + "\n";
    }
    if (!s.connectionStages.empty()) {  // streaming-bpt's 60 % rule
        double lo = 1.0;
        size_t drains = 0;
        for (const auto& c : s.connectionStages) {
            if (c.second)
                ++drains;
            else if (c.first < lo)
                lo = c.first;
        }
        std::snprintf(line, sizeof line, "  connection stages: %zu (%zu draining), min terminated fraction %.1f%%\n",
                      s.connectionStages.size(), drains, 100 * lo);
        o += line;
    }
    o += "  memory:";
    for (const auto& m : s.memory) o += " " + m.first + " " + bytes(double(m.second)) + ";";
    o += " total " + bytes(double(s.memoryBytes)) + "\n";
    return o;
}

}  // namespace rl
