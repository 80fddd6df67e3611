// Name tables of the catalog (render/catalog.h).
#include "render/catalog.h"

#include <cstdio>

#include "accel/accel_kind.h"
#include "core/filter.h"
#include "render/integrators/path_tracer.h"
#include "render/photon/photon_search.h"
#include "render/shading/lights.h"
#include "vpl/vpl_params.h"

namespace rl {

namespace {

constexpr uint32_t kernelBits(std::initializer_list<uint32_t> ks) {
    uint32_t b = 0;
    for (uint32_t k : ks) b |= 1u << k;
    return b;
}

constexpr AlgorithmInfo kAlgorithms[] = {
    {Algorithm::Pt, "pt", "path tracing with next-event estimation and MIS", kCpuAndCuda, false, false, false},
    {Algorithm::Eye, "eye", "eye-light preview", kCpuOnly, false, false, false},
    {Algorithm::Lt, "lt", "light tracing", kCpuOnly, true, false, false},
    {Algorithm::Bpt, "bpt", "bidirectional path tracing", kCpuOnly, true, false, false},
    {Algorithm::LvcBpt, "lvc-bpt", "light vertex cache BPT (thesis 4.4.3)", kCpuOnly, true, false, false},
    {Algorithm::Ppm, "ppm", "progressive photon mapping", kCpuOnly, true, false, true},
    {Algorithm::Sppm, "sppm", "stochastic progressive photon mapping", kCpuOnly, true, false, true},
    {Algorithm::Pbpm, "pbpm", "progressive bidirectional photon mapping", kCpuOnly, true, false, true},
    {Algorithm::Vcm, "vcm", "vertex connection and merging", kCpuOnly, true, false, true},
    {Algorithm::Gll, "gll", "global and local VPLs with visibility clustering (thesis chapter 5)", kCpuAndCuda, false,
     true, false},
    {Algorithm::Mrcs, "mrcs", "matrix row-column sampling of clamped VPLs (Hasan et al. 2007)", kCpuAndCuda, false,
     true, false},
    {Algorithm::Vsl, "vsl", "virtual spherical lights (Hasan et al. 2009)", kCpuOnly, false, true, false},
    {Algorithm::Vpl, "vpl", "clamped virtual point lights (instant radiosity)", kCpuAndCuda, false, true, false},
    {Algorithm::VplKk, "vpl-kk", "clamped VPLs with Kollig-Keller compensation by path tracing", kCpuAndCuda, false,
     true, false},
};

// StreamingPTmk's fourth configuration splits the ray cast off (thesis line 3781).
constexpr MappingInfo kMappings[] = {
    {Mapping::NaiveMk, "naive-mk", Algorithm::Pt, "NaivePTmk", MappingFamily::Pt, 0, kCpuAndCuda},
    {Mapping::NaiveSk, "naive-sk", Algorithm::Pt, "NaivePTsk", MappingFamily::Pt, 0, kCpuAndCuda},
    {Mapping::RegenerationMk, "regeneration-mk", Algorithm::Pt, "RegenerationPTmk", MappingFamily::Pt,
     kernelBits({1, 2, 3}), kCpuAndCuda},
    {Mapping::RegenerationSk, "regeneration-sk", Algorithm::Pt, "RegenerationPTsk", MappingFamily::Pt, 0, kCpuAndCuda},
    {Mapping::StreamingMk, "streaming-mk", Algorithm::Pt, "StreamingPTmk", MappingFamily::Pt, kernelBits({1, 2, 3, 4}),
     kCpuAndCuda},
    {Mapping::NaiveBpt, "naive-bpt", Algorithm::Bpt, "NaiveBPT", MappingFamily::Bidir, 0, kCpuAndCuda},
    {Mapping::StreamingBpt, "streaming-bpt", Algorithm::Bpt, "StreamingBPT", MappingFamily::OwnBpt, 0, kCpuAndCuda},
    {Mapping::MultiBpt, "multi-bpt", Algorithm::Bpt, "MultiBPT", MappingFamily::OwnBpt, 0, kCpuAndCuda},
    {Mapping::LvcBptSk, "lvc-bpt-sk", Algorithm::LvcBpt, "LVC-BPTsk", MappingFamily::Bidir, 0, kCpuAndCuda},
    {Mapping::LvcBptMk, "lvc-bpt-mk", Algorithm::LvcBpt, "LVC-BPTmk", MappingFamily::Bidir, 0, kCpuAndCuda},
    {Mapping::Ppm, "ppm", Algorithm::Ppm, "PPM (single kernel)", MappingFamily::Bidir, 0, kCpuAndCuda},
    {Mapping::Sppm, "sppm", Algorithm::Sppm, "SPPM (single kernel)", MappingFamily::Bidir, 0, kCpuAndCuda},
    {Mapping::Pbpm, "pbpm", Algorithm::Pbpm, "PBPM (single kernel)", MappingFamily::Bidir, 0, kCpuAndCuda},
    {Mapping::VcmSk, "vcm-sk", Algorithm::Vcm, "VCMsk", MappingFamily::Bidir, 0, kCpuAndCuda},
    {Mapping::VcmMk, "vcm-mk", Algorithm::Vcm, "VCMmk", MappingFamily::Bidir, 0, kCpuAndCuda},
};

constexpr NamedValue<PhotonGridType> kGrids[] = {
    {PhotonGridType::Full, "full", "Full Hash Grid (thesis Algorithm 1)"},
    {PhotonGridType::StochasticRectified, "stochastic-rectified", "rectified stochastic hash grid (thesis 4.5.3)"},
    {PhotonGridType::StochasticOriginal, "stochastic-original", "original stochastic hash grid (biased)"},
    {PhotonGridType::KdTree, "kdtree", "point kd-tree"},
};
constexpr NamedValue<PhotonQueryMode> kQueries[] = {
    {PhotonQueryMode::Naive, "naive", "visit every cell of the query box"},
    {PhotonQueryMode::While, "while", "one loop over cells and photons (thesis 4.5.2)"},
};
constexpr NamedValue<Accel> kAccels[] = {
    {Accel::Embree, "embree", "Embree 3"},
    {Accel::Bvh, "bvh", "raylab's own 8-wide BVH (the CUDA back end's)"},
};
constexpr NamedValue<Device> kDevices[] = {
    {Device::Cpu, "cpu", "TBB threads; a SIMT warp is 32 lanes in lock step"},
    {Device::Cuda, "cuda", "an NVIDIA GPU (raylab built with nvcc)"},
};
constexpr NamedValue<VplVisibility> kVplVisibility[] = {
    {VplVisibility::ShadowMap, "shadow-map", "cube shadow maps of the representatives (thesis 5.3)"},
    {VplVisibility::Ray, "ray", "exact shadow rays"},
};
constexpr NamedValue<MisHeuristic> kMis[] = {
    {MisHeuristic::Power, "power", "power heuristic (beta 2)"},
    {MisHeuristic::Balance, "balance", "balance heuristic"},
};
constexpr NamedValue<FilterType> kFilters[] = {
    {FilterType::Box, "box", "box, radius 0.5: one pixel (the thesis's and SmallVCM's)"},
    {FilterType::Tent, "tent", "tent, radius 1"},
    {FilterType::Gaussian, "gaussian", "Gaussian, sigma 0.5, radius 1.5 (3 sigma)"},
    {FilterType::Mitchell, "mitchell", "Mitchell-Netravali B = C = 1/3, radius 2"},
};
constexpr NamedValue<SamplerKind> kSamplers[] = {
    {SamplerKind::Tea, "tea", "TEA random numbers (the thesis's, the default)"},
    {SamplerKind::Sobol, "sobol", "Owen-scrambled Sobol points, shuffled per pixel (pt and the bidirectional family)"},
};
constexpr NamedValue<RouletteRule> kRoulette[] = {
    {RouletteRule::Albedo, "albedo", "continue with the BSDF's albedo (the thesis's; default for built-in scenes)"},
    {RouletteRule::Throughput, "throughput", "continue with the path throughput, cap 0.95 (default for scene files)"},
};
constexpr NamedValue<LightSelection> kLightSelections[] = {
    {LightSelection::Uniform, "uniform", "every light equally likely (SmallVCM's, the default)"},
    {LightSelection::Power, "power", "in proportion to the light's emitted power"},
};

template <class Row>
const Row* findName(std::span<const Row> rows, std::string_view name) {
    for (const Row& r : rows)
        if (name == r.name) return &r;
    return nullptr;
}

template <class Row>
[[noreturn]] void unknownName(std::span<const Row> rows, std::string_view name, std::string_view option) {
    throw std::invalid_argument(std::string(option) + " '" + std::string(name) + "': expected one of " +
                                joinNames(rows));
}

template <class E>
E parseValue(std::span<const NamedValue<E>> rows, std::string_view name, std::string_view option) {
    if (const NamedValue<E>* r = findName(rows, name)) return r->value;
    unknownName(rows, name, option);
}

template <class E>
const char* valueName(std::span<const NamedValue<E>> rows, E v) {
    for (const NamedValue<E>& r : rows)
        if (r.value == v) return r.name;
    return "?";
}

std::string devicesText(uint32_t devices) {
    std::string s;
    for (const NamedValue<Device>& d : kDevices)
        if (devices & deviceBit(d.value)) s += (s.empty() ? "" : " ") + std::string(d.name);
    return s;
}

}  // namespace

std::span<const AlgorithmInfo> algorithmCatalog() { return kAlgorithms; }
std::span<const MappingInfo> mappingCatalog() { return kMappings; }
std::span<const NamedValue<PhotonGridType>> photonGridNames() { return kGrids; }
std::span<const NamedValue<PhotonQueryMode>> photonQueryNames() { return kQueries; }
std::span<const NamedValue<Accel>> accelNames() { return kAccels; }
std::span<const NamedValue<Device>> deviceNames() { return kDevices; }
std::span<const NamedValue<MisHeuristic>> misNames() { return kMis; }
std::span<const NamedValue<SamplerKind>> samplerNames() { return kSamplers; }
std::span<const NamedValue<RouletteRule>> rouletteNames() { return kRoulette; }
std::span<const NamedValue<LightSelection>> lightSelectionNames() { return kLightSelections; }
std::span<const NamedValue<VplVisibility>> vplVisibilityNames() { return kVplVisibility; }
std::span<const NamedValue<FilterType>> filterNames() { return kFilters; }

const AlgorithmInfo& info(Algorithm a) {
    for (const AlgorithmInfo& r : kAlgorithms)
        if (r.id == a) return r;
    throw std::invalid_argument("unknown algorithm " + std::to_string(uint32_t(a)));
}

const MappingInfo& info(Mapping m) {
    for (const MappingInfo& r : kMappings)
        if (r.id == m) return r;
    throw std::invalid_argument("no mapping " + std::to_string(uint32_t(m)) + " in the catalog");
}

const char* nameOf(Algorithm a) { return info(a).name; }
const char* nameOf(Mapping m) { return m == Mapping::None ? "" : info(m).name; }
const char* nameOf(PhotonGridType g) { return valueName<PhotonGridType>(kGrids, g); }
const char* nameOf(PhotonQueryMode q) { return valueName<PhotonQueryMode>(kQueries, q); }
const char* nameOf(Accel a) { return valueName<Accel>(kAccels, a); }
const char* nameOf(Device d) { return valueName<Device>(kDevices, d); }
const char* nameOf(MisHeuristic h) { return valueName<MisHeuristic>(kMis, h); }
const char* nameOf(SamplerKind k) { return valueName<SamplerKind>(kSamplers, k); }
const char* nameOf(RouletteRule r) { return valueName<RouletteRule>(kRoulette, r); }
const char* nameOf(LightSelection l) { return valueName<LightSelection>(kLightSelections, l); }
const char* nameOf(VplVisibility v) { return valueName<VplVisibility>(kVplVisibility, v); }
const char* nameOf(FilterType f) { return valueName<FilterType>(kFilters, f); }

Algorithm parseAlgorithm(std::string_view name, std::string_view option) {
    if (const AlgorithmInfo* r = findName<AlgorithmInfo>(kAlgorithms, name)) return r->id;
    unknownName<AlgorithmInfo>(kAlgorithms, name, option);
}

Mapping parseMapping(std::string_view name, std::string_view option) {
    if (name.empty()) return Mapping::None;
    if (const MappingInfo* r = findName<MappingInfo>(kMappings, name)) return r->id;
    unknownName<MappingInfo>(kMappings, name, option);
}

PhotonGridType parsePhotonGrid(std::string_view n, std::string_view o) {
    return parseValue<PhotonGridType>(kGrids, n, o);
}
PhotonQueryMode parsePhotonQuery(std::string_view n, std::string_view o) {
    return parseValue<PhotonQueryMode>(kQueries, n, o);
}
Accel parseAccel(std::string_view n, std::string_view o) { return parseValue<Accel>(kAccels, n, o); }
Device parseDevice(std::string_view n, std::string_view o) { return parseValue<Device>(kDevices, n, o); }
MisHeuristic parseMis(std::string_view n, std::string_view o) { return parseValue<MisHeuristic>(kMis, n, o); }
SamplerKind parseSampler(std::string_view n, std::string_view o) { return parseValue<SamplerKind>(kSamplers, n, o); }
RouletteRule parseRoulette(std::string_view n, std::string_view o) { return parseValue<RouletteRule>(kRoulette, n, o); }
LightSelection parseLightSelection(std::string_view n, std::string_view o) {
    return parseValue<LightSelection>(kLightSelections, n, o);
}
VplVisibility parseVplVisibility(std::string_view n, std::string_view o) {
    return parseValue<VplVisibility>(kVplVisibility, n, o);
}
FilterType parseFilter(std::string_view n, std::string_view o) { return parseValue<FilterType>(kFilters, n, o); }

std::string mappingNamesOf(const Algorithm* a) {
    std::string s;
    for (const MappingInfo& m : kMappings)
        if (!a || m.algorithm == *a) s += (s.empty() ? "" : ", ") + std::string(m.name);
    return s.empty() ? "none" : s;
}

std::string kernelConfigsOf(const MappingInfo& m) {
    std::string k;
    for (uint32_t n = 1; n < 32; ++n)
        if (m.kernelConfigs & (1u << n)) k += (k.empty() ? "" : "|") + std::to_string(n);
    return k;
}

std::string kernelConfigsText() {
    std::string s;
    for (const MappingInfo& m : kMappings)
        if (m.kernelConfigs) s += (s.empty() ? "" : ", ") + std::string(m.name) + " " + kernelConfigsOf(m);
    return s;
}

std::string formatCatalog() {
    std::string o;
    char line[256];
    o += "algorithms (--algo; devices of the reference renderer):\n";
    for (const AlgorithmInfo& a : kAlgorithms) {
        std::snprintf(line, sizeof line, "  %-9s %-48s %s\n", a.name, a.help, devicesText(a.devices).c_str());
        o += line;
    }
    o += "mappings (--mapping; a mapping implies its --algo):\n";
    for (const MappingInfo& m : kMappings) {
        const std::string kernels = m.kernelConfigs ? "--kernels " + kernelConfigsOf(m) : "";
        std::snprintf(line, sizeof line, "  %-16s %-8s %-21s %-18s %s\n", m.name, nameOf(m.algorithm), m.thesis,
                      kernels.c_str(), devicesText(m.devices).c_str());
        o += line;
    }
    auto table = [&](const char* title, auto rows) {
        o += title;
        for (const auto& r : rows) {
            std::snprintf(line, sizeof line, "  %-21s %s\n", r.name, r.help);
            o += line;
        }
    };
    table("photon searches (--photon-grid):\n", photonGridNames());
    table("photon queries (--photon-query):\n", photonQueryNames());
    table("ray casters (--accel):\n", accelNames());
    table("devices (--device):\n", deviceNames());
    table("MIS heuristics (--mis):\n", misNames());
    table("samplers (--sampler):\n", samplerNames());
    table("Russian roulette (--rr):\n", rouletteNames());
    table("light selection (--light-select):\n", lightSelectionNames());
    table("many-light visibility (--visibility):\n", vplVisibilityNames());
    table("pixel filters (--filter, --filter-radius):\n", filterNames());
    return o;
}

}  // namespace rl
