// Checkpoint files (render/driver/checkpoint.h).
#include "render/driver/checkpoint.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "core/atomic_file.h"

namespace rl {

namespace {

constexpr char kMagic[8] = {'R', 'L', 'C', 'K', 'P', 'T', '\r', '\n'};  // \r\n: a text-mode copy breaks it
constexpr uint32_t kVersion = 1;
constexpr size_t kHeaderBytes = sizeof kMagic + 4 + 8, kTrailerBytes = 8;
constexpr uint32_t kMaxFields = 1024, kMaxFieldBytes = 1 << 16;

// FNV-1a over 64-bit words (the tail zero-padded): the scene hash and the file checksum.
struct Hash64 {
    uint64_t h = 0xcbf29ce484222325ull;
    void add(const void* data, size_t n) {
        const auto* p = static_cast<const unsigned char*>(data);
        for (; n >= 8; p += 8, n -= 8) {
            uint64_t w;
            std::memcpy(&w, p, 8);
            h = (h ^ w) * 0x100000001b3ull;
        }
        if (n) {
            uint64_t w = 0;
            std::memcpy(&w, p, n);
            h = (h ^ w ^ (uint64_t(n) << 56)) * 0x100000001b3ull;
        }
    }
    template <class T>
    void addVector(const std::vector<T>& v) {
        const uint64_t n = v.size();
        add(&n, 8);
        add(v.data(), v.size() * sizeof(T));
    }
};

uint64_t checksum(const char* data, size_t n) {
    Hash64 h;
    h.add(data, n);
    return h.h;
}

std::string hex(uint64_t v) {
    char s[17];
    std::snprintf(s, sizeof s, "%016llx", (unsigned long long)v);
    return s;
}
std::string exactFloat(double v) {
    char s[40];
    std::snprintf(s, sizeof s, "%.17g", v);
    return s;
}

struct Writer {
    std::string out;
    template <class T>
    void put(const T& v) {
        out.append(reinterpret_cast<const char*>(&v), sizeof v);
    }
    void putString(const std::string& s) {
        put(uint32_t(s.size()));
        out += s;
    }
};

// Every read is checked against the bytes that remain, so a count read from the file never sizes an
// allocation beyond the file itself.
class Reader {
 public:
    Reader(const std::string& path, const char* data, size_t n) : path_(path), p_(data), end_(data + n) {}
    template <class T>
    T get(const char* what) {
        need(sizeof(T), what);
        T v;
        std::memcpy(&v, p_, sizeof v);
        p_ += sizeof v;
        return v;
    }
    uint32_t count(const char* what, uint32_t max, size_t bytesEach) {
        const uint32_t n = get<uint32_t>(what);
        if (n > max) fail(std::string(what) + " " + std::to_string(n) + " is more than " + std::to_string(max));
        need(size_t(n) * bytesEach, what);
        return n;
    }
    std::string getString(const char* what) {
        const uint32_t n = count(what, kMaxFieldBytes, 1);
        std::string s(p_, n);
        p_ += n;
        return s;
    }
    void need(size_t n, const char* what) const {
        if (size_t(end_ - p_) < n) fail(std::string("truncated at the ") + what);
    }
    size_t left() const { return size_t(end_ - p_); }
    [[noreturn]] void fail(const std::string& why) const { throw CheckpointError("checkpoint " + path_ + ": " + why); }

 private:
    std::string path_;
    const char* p_;
    const char* end_;
};

}  // namespace

CheckpointIdentity checkpointIdentity(const Scene& scene, const RenderSettings& st) {
    Hash64 h;  // the flattened scene: what the integrators see
    h.addVector(scene.flatPositions_);
    h.addVector(scene.flatNormals_);
    h.addVector(scene.flatUvs_);
    h.addVector(scene.flatIndices_);
    h.addVector(scene.flatTriangleMaterial_);
    h.addVector(scene.flatTriangleLight_);
    h.addVector(scene.flatSpheres_);
    h.addVector(scene.flatLights_);
    h.addVector(scene.backgroundLights_);
    h.addVector(scene.textureViews_);
    h.addVector(scene.texels_);
    h.addVector(scene.distributionData_);
    h.addVector(scene.materials);
    h.add(&scene.camera, sizeof scene.camera);
    h.add(&scene.maxDepth, sizeof scene.maxDepth);
    Hash64 vpl;
    vpl.add(&st.vpl, sizeof st.vpl);  // all 4-byte fields, no padding
    const bool cuda = st.device == Device::Cuda;
    return {
        {"raylab version", RAYLAB_VERSION},
        {"scene content", hex(h.h)},
        {"size", std::to_string(scene.camera.width) + "x" + std::to_string(scene.camera.height)},
        {"--algo", nameOf(algorithmOf(st))},
        {"--mapping", st.mapping.id == Mapping::None ? "none" : nameOf(st.mapping.id)},
        {"--kernels", std::to_string(st.mapping.kernels)},
        {"--paths-per-frame", std::to_string(st.mapping.pathsPerFrame)},
        {"--pool-size", std::to_string(st.mapping.poolSize)},
        {"--device", nameOf(st.device)},
        {"--accel", cuda ? "bvh" : nameOf(st.accel)},  // the CUDA back end traces raylab's BVH only
        {"--max-depth", std::to_string(st.maxDepth)},
        {"--mis", nameOf(st.heuristic)},
        {"--sampler", nameOf(st.sampler)},
        {"--rr", st.rr ? nameOf(*st.rr) : "default"},
        {"--rr-depth", std::to_string(st.rrDepth)},
        {"--light-select", nameOf(st.lightSelect)},
        {"--seed", std::to_string(st.seed)},
        {"--radius", exactFloat(st.radius)},
        {"--alpha", exactFloat(st.alpha)},
        {"--photon-grid", nameOf(st.photonGrid)},
        {"--photon-query", nameOf(st.photonQuery)},
        {"vcm merging", st.vcmMerging ? "on" : "off"},
        {"many-light options", hex(vpl.h)},
    };
}

RenderStart renderStartOf(const Film& film, const RenderStats& stats) {
    RenderStart s;
    s.film = film;
    s.iterations = stats.iterations;
    s.seconds = stats.seconds;
    s.rays = stats.rays;
    s.shadowRays = stats.shadowRays;
    s.droppedSamples = stats.droppedSamples;
    s.curve = stats.curve;
    return s;
}

void writeCheckpoint(const std::string& path, const CheckpointIdentity& identity, const RenderStart& s) {
    Writer w;
    w.put(uint32_t(identity.size()));
    for (const auto& [name, value] : identity) w.putString(name), w.putString(value);
    w.put(uint32_t(s.film.width));
    w.put(uint32_t(s.film.height));
    w.put(s.film.paths);
    w.put(s.iterations);
    w.put(s.seconds);
    w.put(s.rays);
    w.put(s.shadowRays);
    w.put(s.droppedSamples);
    w.put(uint32_t(s.film.state.size()));
    for (uint64_t v : s.film.state) w.put(v);
    w.put(uint32_t(s.curve.size()));
    for (const ConvergencePoint& c : s.curve) w.put(c.seconds), w.put(c.iterations), w.put(c.rmse);
    w.out.append(reinterpret_cast<const char*>(s.film.sum.data()), s.film.sum.size() * sizeof(double));
    Writer file;
    file.out.append(kMagic, sizeof kMagic);
    file.put(kVersion);
    file.put(uint64_t(w.out.size()));
    file.out += w.out;
    file.put(checksum(w.out.data(), w.out.size()));
    writeFileAtomically(path, file.out);
}

Checkpoint readCheckpoint(const std::string& path) {
    std::error_code ec;
    const uintmax_t size = std::filesystem::file_size(path, ec);
    if (ec) throw CheckpointError("checkpoint " + path + ": cannot read it: " + ec.message());
    if (size < kHeaderBytes + kTrailerBytes)
        throw CheckpointError("checkpoint " + path + ": " + std::to_string(size) +
                              " bytes, too short for a raylab checkpoint");
    // The largest film (kMaxImagePixels) and room for the identity, the state and a long RMSE curve.
    constexpr uintmax_t kMaxBytes = uintmax_t(kMaxImagePixels) * 24 + (uintmax_t(64) << 20);
    if (size > kMaxBytes)
        throw CheckpointError("checkpoint " + path + ": " + std::to_string(size) +
                              " bytes, more than any raylab checkpoint holds");
    std::string bytes(size_t(size), '\0');
    std::ifstream f(path, std::ios::binary);
    if (!f.read(bytes.data(), std::streamsize(size)))
        throw CheckpointError("checkpoint " + path + ": cannot read its " + std::to_string(size) + " bytes");
    Reader head(path, bytes.data(), bytes.size());
    if (std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) head.fail("not a raylab checkpoint (no magic)");
    const char* p = bytes.data() + sizeof kMagic;
    uint32_t version;
    uint64_t payload;
    std::memcpy(&version, p, 4);
    std::memcpy(&payload, p + 4, 8);
    if (version != kVersion)
        head.fail("format version " + std::to_string(version) + ", this raylab reads " + std::to_string(kVersion));
    if (payload != size - kHeaderBytes - kTrailerBytes)
        head.fail("the header gives " + std::to_string(payload) + " payload bytes, the file holds " +
                  std::to_string(size - kHeaderBytes - kTrailerBytes) + " (truncated or padded)");
    const char* body = bytes.data() + kHeaderBytes;
    uint64_t sum;
    std::memcpy(&sum, body + payload, 8);
    if (sum != checksum(body, payload)) head.fail("checksum mismatch (the file is damaged)");

    Reader r(path, body, payload);
    Checkpoint c;
    const uint32_t fields = r.count("identity field count", kMaxFields, 8);
    for (uint32_t i = 0; i < fields; ++i) {
        std::string name = r.getString("identity field name");
        c.identity.emplace_back(std::move(name), r.getString("identity field value"));
    }
    RenderStart& s = c.start;
    const uint32_t w = r.get<uint32_t>("width"), h = r.get<uint32_t>("height");
    if (w == 0 || h == 0 || uint64_t(w) * h > kMaxImagePixels)
        r.fail("image size " + std::to_string(w) + "x" + std::to_string(h) + " is out of range");
    const uint64_t paths = r.get<uint64_t>("path count");
    s.iterations = r.get<uint32_t>("iteration count");
    s.seconds = r.get<double>("rendering seconds");
    s.rays = r.get<uint64_t>("ray count");
    s.shadowRays = r.get<uint64_t>("shadow ray count");
    s.droppedSamples = r.get<uint64_t>("dropped sample count");
    if (s.iterations == 0 || paths < s.iterations)
        r.fail(std::to_string(s.iterations) + " iterations of " + std::to_string(paths) + " paths");
    if (!(s.seconds >= 0) || !std::isfinite(s.seconds)) r.fail("rendering seconds " + exactFloat(s.seconds));
    std::vector<uint64_t> state(r.count("carried state size", 64, 8));
    for (uint64_t& v : state) v = r.get<uint64_t>("carried state");
    const uint32_t points = r.count("RMSE curve length", std::numeric_limits<uint32_t>::max(), 20);
    for (uint32_t i = 0; i < points; ++i) {
        ConvergencePoint pt;
        pt.seconds = r.get<double>("RMSE curve");
        pt.iterations = r.get<uint32_t>("RMSE curve");
        pt.rmse = r.get<double>("RMSE curve");
        if (pt.iterations > s.iterations || !std::isfinite(pt.seconds)) r.fail("RMSE curve point beyond the run");
        s.curve.push_back(pt);
    }
    const uint64_t values = uint64_t(w) * h * 3;
    if (r.left() != values * sizeof(double))
        r.fail("the film of " + std::to_string(w) + "x" + std::to_string(h) + " needs " +
               std::to_string(values * sizeof(double)) + " bytes, " + std::to_string(r.left()) + " remain");
    s.film = Film(int(w), int(h));
    s.film.paths = paths;
    s.film.state = std::move(state);
    for (double& v : s.film.sum) {
        v = r.get<double>("film");
        if (!std::isfinite(v)) r.fail("a film sum is not finite");
    }
    return c;
}

void checkSameRender(const std::string& path, const CheckpointIdentity& saved, const CheckpointIdentity& now) {
    std::string diff;
    for (const auto& [name, value] : now) {
        std::string was = "(absent)";
        for (const auto& [n, v] : saved)
            if (n == name) was = v;
        if (was != value) diff += "\n  " + name + ": the checkpoint's " + was + ", this render's " + value;
    }
    if (!diff.empty())
        throw CheckpointError("--resume " + path + " is a checkpoint of another render; it differs in" + diff);
}

LoopHook checkpointHook(const std::string& path, double periodSeconds, CheckpointIdentity identity) {
    LoopHook h;
    h.periodSeconds = periodSeconds;
    h.onFilm = [path, identity = std::move(identity)](const Film& film, const RenderStats& stats, bool) {
        if (stats.iterations == 0) return;  // nothing rendered yet (a resume with nothing left to do keeps its file)
        writeCheckpoint(path, identity, renderStartOf(film, stats));
    };
    return h;
}

}  // namespace rl
