// Long reference renders in K independent batches (`raylab reference`, the experiments' cached references,
// docs/experiments.md "References"): the mean of the batches is the reference, the spread of the batch means
// estimates each pixel's variance of that mean, and from it the reference's own error, its noise floor: an
// RMSE against the reference cannot show an error below it (thesis section 4.7 compares renders by their
// RMSE against a reference).
//
// Files of a reference <stem>: <stem>.exr (the mean), <stem>.variance.exr (variance of the mean, per pixel
// and channel), <stem>.json (settings, seconds, batches, noise floor) and the folder <stem>.batches/ with
// each finished batch (batch-<b>.exr, .json) and the checkpoint of the one in progress (batch-<b>.ckpt).
// Rendering again with the same settings resumes: finished batches are read back, the interrupted one
// continues from its checkpoint (render/driver/checkpoint.h).
#pragma once

#include <atomic>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/image.h"
#include "render/settings.h"
#include "scene/scene.h"

namespace rl {

// What an RMSE measurement records about the reference it measured against (experiment.json "references").
struct ReferenceInfo {
    std::string exr, varianceExr, algorithm;
    double seconds = 0.0;         // rendering time of all batches together
    double noiseFloorRmse = 0.0;  // the reference's own relative RMSE (as ImageDiff::relativeMse, square-rooted)
    double noiseFloorAbsoluteRmse = 0.0;  // the same as an absolute RMSE (as ImageDiff::rmse)
    int batches = 0;
};

struct BatchedReference {
    Image mean, variance;  // variance: of the mean, per pixel and channel
    ReferenceInfo info;
    bool interrupted = false;  // stopped before every batch was done: mean and variance are empty
};

// The batches' image, iteration count and seconds.
struct ReferenceBatch {
    Image image;
    uint32_t iterations = 0;
    double seconds = 0.0;
};

// The mean of the batches weighted by their iterations (batches of a time budget run different counts) and
// the variance of that mean: with per-iteration variance s^2 a batch of n_k iterations has variance
// s^2 / n_k, so s^2 is estimated by sum n_k (m_k - m)^2 / (K - 1) and the mean of N = sum n_k iterations
// has variance s^2 / N. Needs K >= 2.
void combineBatches(const std::vector<ReferenceBatch>& batches, Image& mean, Image& variance);

// sqrt(mean of variance / (mean^2 + 1e-2)) and sqrt(mean of variance): the expected relative and absolute
// RMSE of `mean` against the exact image, in ImageDiff's definitions (core/image.h).
void noiseFloor(const Image& mean, const Image& variance, double& relativeRmse, double& absoluteRmse);

// The seed of batch b of a reference with seed s: s + 1000 (b + 1), apart from an experiment's repeats
// (seed + r).
uint32_t batchSeed(uint32_t seed, int b);

struct ReferenceJob {
    std::string stem;            // output files <stem>.exr, ...
    int batches = 8;             // K >= 2
    double secondsPerBatch = 0;  // time budget of each batch (or iterationsPerBatch)
    uint32_t iterationsPerBatch = 0;
    double checkpointEvery = 60.0;  // seconds of rendering between checkpoints of the batch in progress
    nlohmann::json description;     // scene, size, algorithm...: stored in <stem>.json, must match to resume
    const std::atomic<bool>* stop = nullptr;
    bool verbose = true;  // a line per batch on stdout
};

// Renders (or resumes) the job's batches through the one driver with `base`'s settings (its seed is the
// reference's seed), then writes <stem>.exr, <stem>.variance.exr and <stem>.json. Throws
// std::invalid_argument when <stem>.batches holds batches of another description.
BatchedReference renderBatchedReference(const Scene& scene, const RenderSettings& base, const ReferenceJob& job);

// A finished reference's files, or throws ImageError / std::runtime_error naming the file.
BatchedReference loadBatchedReference(const std::string& stem);

}  // namespace rl
