#include "tools/reference_batches.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "core/atomic_file.h"
#include "render/driver/checkpoint.h"
#include "render/driver/driver.h"

namespace rl {

namespace fs = std::filesystem;

namespace {

nlohmann::json readJson(const std::string& path) {
    std::ifstream f(path);
    if (!f) throw std::runtime_error(path + ": cannot be read");
    try {
        return nlohmann::json::parse(f);
    } catch (const nlohmann::json::exception& e) {
        throw std::runtime_error(path + ": not valid JSON (" + e.what() + ")");
    }
}

std::string batchPath(const ReferenceJob& job, int b, const char* ext) {
    return job.stem + ".batches/batch-" + std::to_string(b) + ext;
}

// One batch: read back when finished, else rendered (from its checkpoint when one is there).
ReferenceBatch runBatch(const Scene& scene, const RenderSettings& base, const ReferenceJob& job, int b,
                        bool& interrupted) {
    const std::string exr = batchPath(job, b, ".exr"), meta = batchPath(job, b, ".json"),
                      ckpt = batchPath(job, b, ".ckpt");
    if (fs::exists(exr) && fs::exists(meta)) {
        const nlohmann::json m = readJson(meta);
        return {loadImage(exr), m.at("iterations").get<uint32_t>(), m.at("seconds").get<double>()};
    }
    RenderSettings st = base;
    st.seed = batchSeed(base.seed, b);
    st.timeLimit = job.secondsPerBatch;
    st.iterations = job.iterationsPerBatch;
    st.reference = nullptr;
    st.stop = job.stop;
    const CheckpointIdentity identity = checkpointIdentity(scene, st);
    Checkpoint resumed;
    LoopOptions loop;
    if (fs::exists(ckpt)) {
        resumed = readCheckpoint(ckpt);
        checkSameRender(ckpt, resumed.identity, identity);
        loop.start = &resumed.start;
    }
    const RenderResult r =
        renderProgressive(scene, st, {}, {checkpointHook(ckpt, job.checkpointEvery, identity)}, loop);
    if (r.stats.interrupted) {
        interrupted = true;
        return {};
    }
    saveImage(r.image, exr);
    writeFileAtomically(
        meta,
        nlohmann::json{{"seed", st.seed}, {"iterations", r.stats.iterations}, {"seconds", r.stats.seconds}}.dump(2) +
            "\n");
    fs::remove(ckpt);
    return {r.image, r.stats.iterations, r.stats.seconds};
}

}  // namespace

uint32_t batchSeed(uint32_t seed, int b) { return seed + 1000u * uint32_t(b + 1); }

void combineBatches(const std::vector<ReferenceBatch>& batches, Image& mean, Image& variance) {
    if (batches.size() < 2) throw std::invalid_argument("a reference needs at least 2 batches for its variance");
    const Image& first = batches.front().image;
    mean = Image(first.width, first.height);
    variance = Image(first.width, first.height);
    double total = 0;
    for (const ReferenceBatch& b : batches) {
        if (b.image.width != first.width || b.image.height != first.height)
            throw ImageError("reference batches differ in size");
        total += b.iterations;
    }
    if (!(total > 0)) throw std::invalid_argument("reference batches have no iterations");
    const double K = double(batches.size());
    for (size_t i = 0; i < mean.rgb.size(); ++i) {
        double m = 0;
        for (const ReferenceBatch& b : batches) m += b.iterations * double(b.image.rgb[i]);
        m /= total;
        double ss = 0;  // sum n_k (m_k - m)^2
        for (const ReferenceBatch& b : batches) ss += b.iterations * (b.image.rgb[i] - m) * (b.image.rgb[i] - m);
        mean.rgb[i] = float(m);
        variance.rgb[i] = float(ss / (K - 1) / total);
    }
}

void noiseFloor(const Image& mean, const Image& variance, double& relativeRmse, double& absoluteRmse) {
    double rel = 0, abs = 0;
    size_t n = 0;
    for (size_t i = 0; i < mean.rgb.size(); ++i) {
        const double m = mean.rgb[i], v = variance.rgb[i];
        if (!std::isfinite(m) || !std::isfinite(v)) continue;
        rel += v / (m * m + 1e-2);
        abs += v;
        ++n;
    }
    relativeRmse = n ? std::sqrt(rel / double(n)) : 0.0;
    absoluteRmse = n ? std::sqrt(abs / double(n)) : 0.0;
}

BatchedReference renderBatchedReference(const Scene& scene, const RenderSettings& base, const ReferenceJob& job) {
    if (job.batches < 2) throw std::invalid_argument("--batches must be at least 2 (the variance needs two)");
    if (!(job.secondsPerBatch > 0) && job.iterationsPerBatch == 0)
        throw std::invalid_argument("a reference needs a time (--time / --seconds) or --spp");
    const std::string dir = job.stem + ".batches", keyFile = dir + "/key.json";
    fs::create_directories(dir);
    nlohmann::json key = job.description;
    key["seed"] = base.seed;
    key["batches"] = job.batches;
    key["seconds_per_batch"] = job.secondsPerBatch;
    key["iterations_per_batch"] = job.iterationsPerBatch;
    if (fs::exists(keyFile)) {
        if (readJson(keyFile) != key)
            throw std::invalid_argument(keyFile + " holds batches of other settings (" + readJson(keyFile).dump() +
                                        "); remove " + dir + " or choose another output");
    } else {
        writeFileAtomically(keyFile, key.dump(2) + "\n");
    }
    BatchedReference out;
    std::vector<ReferenceBatch> done;
    double seconds = 0;
    for (int b = 0; b < job.batches; ++b) {
        const bool finished = fs::exists(batchPath(job, b, ".exr"));
        ReferenceBatch batch = runBatch(scene, base, job, b, out.interrupted);
        if (out.interrupted) {
            if (job.verbose)
                std::printf("reference: interrupted in batch %d of %d; %d done (run again to resume)\n", b + 1,
                            job.batches, b);
            return out;
        }
        if (job.verbose)
            std::printf("reference: batch %d/%d %s, %u iterations, %.1f s\n", b + 1, job.batches,
                        finished ? "read back" : "rendered", batch.iterations, batch.seconds);
        std::fflush(stdout);
        seconds += batch.seconds;
        done.push_back(std::move(batch));
    }
    combineBatches(done, out.mean, out.variance);
    ReferenceInfo& info = out.info;
    info.exr = job.stem + ".exr";
    info.varianceExr = job.stem + ".variance.exr";
    info.algorithm = nameOf(algorithmOf(base));
    info.seconds = seconds;
    info.batches = job.batches;
    noiseFloor(out.mean, out.variance, info.noiseFloorRmse, info.noiseFloorAbsoluteRmse);
    saveImage(out.mean, info.exr);
    saveImage(out.variance, info.varianceExr);
    nlohmann::json j = key;
    uint64_t iterations = 0;
    for (const ReferenceBatch& b : done) iterations += b.iterations;
    j["exr"] = fs::path(info.exr).filename().string();
    j["variance_exr"] = fs::path(info.varianceExr).filename().string();
    j["algorithm"] = info.algorithm;
    j["seconds"] = seconds;
    j["iterations"] = iterations;
    j["noise_floor_rmse"] = info.noiseFloorRmse;
    j["noise_floor_absolute_rmse"] = info.noiseFloorAbsoluteRmse;
    writeFileAtomically(job.stem + ".json", j.dump(2) + "\n");
    return out;
}

BatchedReference loadBatchedReference(const std::string& stem) {
    const nlohmann::json j = readJson(stem + ".json");
    BatchedReference out;
    out.mean = loadImage(stem + ".exr");
    out.variance = loadImage(stem + ".variance.exr");
    ReferenceInfo& info = out.info;
    info.exr = stem + ".exr";
    info.varianceExr = stem + ".variance.exr";
    try {
        info.algorithm = j.at("algorithm").get<std::string>();
        info.seconds = j.at("seconds").get<double>();
        info.batches = j.at("batches").get<int>();
        info.noiseFloorRmse = j.at("noise_floor_rmse").get<double>();
        info.noiseFloorAbsoluteRmse = j.at("noise_floor_absolute_rmse").get<double>();
    } catch (const nlohmann::json::exception& e) {
        throw std::runtime_error(stem + ".json: " + e.what());
    }
    return out;
}

}  // namespace rl
