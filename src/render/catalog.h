// The one catalog of what raylab can run: algorithms, their wide-SIMD mappings
// (thesis chapter 4), kernel configurations, photon searches, ray casters and
// devices, each an enum with one name table. Which mapping belongs to which
// algorithm and which runs on which device is declared here and nowhere else;
// the CLI, the benchmarks, the tests and the public API parse names through it.
#pragma once

#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

namespace rl {

// Declared with their kernels (accel/ray_caster.h, integrators/path_tracer.h, photon/photon_search.h).
enum class Accel : uint32_t;
enum class MisHeuristic : uint32_t;
enum class SamplerKind : uint32_t;     // core/rng.h
enum class RouletteRule : uint32_t;    // integrators/path_tracer.h
enum class LightSelection : uint32_t;  // shading/lights.h
enum class PhotonGridType : uint32_t;
enum class PhotonQueryMode : uint32_t;
enum class FilterType : uint32_t;  // core/filter.h

enum class Algorithm : uint32_t { Pt, Eye, Lt, Bpt, LvcBpt, Ppm, Sppm, Pbpm, Vcm, Gll, Mrcs, Vsl, Vpl, VplKk };

enum class Mapping : uint32_t {
    None,  // the reference renderer of the algorithm
    NaiveMk,
    NaiveSk,
    RegenerationMk,
    RegenerationSk,
    StreamingMk,
    NaiveBpt,
    StreamingBpt,
    MultiBpt,
    LvcBptSk,
    LvcBptMk,
    Ppm,
    Sppm,
    Pbpm,
    VcmSk,
    VcmMk,
};

enum class Device : uint32_t { Cpu, Cuda };
enum class VplVisibility : uint32_t;

// How a mapping is hosted: the PT runner, the runner of the reference bidirectional estimators, or the
// runners of the thesis's own BPT estimators (streaming-bpt, multi-bpt).
enum class MappingFamily : uint32_t { None, Pt, Bidir, OwnBpt };

constexpr uint32_t deviceBit(Device d) { return 1u << uint32_t(d); }
constexpr uint32_t kCpuOnly = deviceBit(Device::Cpu);
constexpr uint32_t kCpuAndCuda = deviceBit(Device::Cpu) | deviceBit(Device::Cuda);

// One row of an enum's name table.
template <class E>
struct NamedValue {
    E value;
    const char* name;
    const char* help;
};

struct AlgorithmInfo {
    Algorithm id;
    const char* name;
    const char* help;
    uint32_t devices;  // where the reference renderer (no mapping) runs
    bool bidirectional;
    bool manyLight;  // a many-light method of thesis chapter 5 (src/vpl)
    bool merges;     // merges photons: --radius, --alpha, --photon-grid and --photon-query apply
};

struct MappingInfo {
    Mapping id;
    const char* name;
    Algorithm algorithm;  // the estimator it maps
    const char* thesis;   // the thesis's name of the mapping
    MappingFamily family;
    uint32_t kernelConfigs;  // bit k: --kernels k is accepted (0: --kernels does not apply)
    uint32_t devices;
};

std::span<const AlgorithmInfo> algorithmCatalog();
std::span<const MappingInfo> mappingCatalog();  // without Mapping::None
std::span<const NamedValue<PhotonGridType>> photonGridNames();
std::span<const NamedValue<PhotonQueryMode>> photonQueryNames();
std::span<const NamedValue<Accel>> accelNames();
std::span<const NamedValue<Device>> deviceNames();
std::span<const NamedValue<MisHeuristic>> misNames();
std::span<const NamedValue<SamplerKind>> samplerNames();
std::span<const NamedValue<RouletteRule>> rouletteNames();
std::span<const NamedValue<LightSelection>> lightSelectionNames();
std::span<const NamedValue<VplVisibility>> vplVisibilityNames();
std::span<const NamedValue<FilterType>> filterNames();

const AlgorithmInfo& info(Algorithm a);
const MappingInfo& info(Mapping m);  // throws std::invalid_argument for Mapping::None

const char* nameOf(Algorithm a);
const char* nameOf(Mapping m);  // "" for Mapping::None
const char* nameOf(PhotonGridType g);
const char* nameOf(PhotonQueryMode q);
const char* nameOf(Accel a);
const char* nameOf(Device d);
const char* nameOf(MisHeuristic h);
const char* nameOf(SamplerKind k);
const char* nameOf(RouletteRule r);
const char* nameOf(LightSelection l);
const char* nameOf(VplVisibility v);
const char* nameOf(FilterType f);

// Parse a name; `option` (e.g. "--algo") names where it came from in the error, which lists the valid names.
Algorithm parseAlgorithm(std::string_view name, std::string_view option = "--algo");
Mapping parseMapping(std::string_view name, std::string_view option = "--mapping");  // "" -> Mapping::None
PhotonGridType parsePhotonGrid(std::string_view name, std::string_view option = "--photon-grid");
PhotonQueryMode parsePhotonQuery(std::string_view name, std::string_view option = "--photon-query");
Accel parseAccel(std::string_view name, std::string_view option = "--accel");
Device parseDevice(std::string_view name, std::string_view option = "--device");
MisHeuristic parseMis(std::string_view name, std::string_view option = "--mis");
SamplerKind parseSampler(std::string_view name, std::string_view option = "--sampler");
RouletteRule parseRoulette(std::string_view name, std::string_view option = "--rr");
LightSelection parseLightSelection(std::string_view name, std::string_view option = "--light-select");
VplVisibility parseVplVisibility(std::string_view name, std::string_view option = "--visibility");
FilterType parseFilter(std::string_view name, std::string_view option = "--filter");

// Comma-separated names of the mappings of `a` (all mappings when a is empty).
std::string mappingNamesOf(const Algorithm* a = nullptr);

// Comma-separated names of a name table (help texts, error messages).
template <class Row>
std::string joinNames(std::span<const Row> rows) {
    std::string s;
    for (const Row& r : rows) s += (s.empty() ? "" : ", ") + std::string(r.name);
    return s;
}

// A mapping's --kernels configurations, "1|2|3" ("" where --kernels does not apply).
std::string kernelConfigsOf(const MappingInfo& m);
// "regeneration-mk 1|2|3, streaming-mk 1|2|3|4": every mapping that takes --kernels.
std::string kernelConfigsText();

// The catalog as a human-readable table (`raylab list`).
std::string formatCatalog();

}  // namespace rl
