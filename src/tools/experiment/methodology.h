// The thesis's time-to-quality methodology (section 4.7), one copy for the experiments and the benches: the
// target RMSE is what the baseline reaches in time T; a candidate's speedup is the baseline's time to that RMSE
// over the candidate's, both read from the RMSE-against-time curves the driver records (ConvergencePoint);
// repeated runs (seed + r) give a median and a spread (min, max) because the machines are noisy.
#pragma once

#include <string>
#include <vector>

#include "render/settings.h"
#include "tools/reference_batches.h"

namespace rl {

struct ExperimentOptions;

// The median of v (0 for none); non-finite values sort last.
double median(std::vector<double> v);

struct Spread {
    double median = 0.0, low = 0.0, high = 0.0;  // low, high: min and max over the repeats
};
Spread spreadOf(const std::vector<double>& v);

// Seconds until the curve first reaches `target`, linear in log-log between its points; infinity if never.
double timeToRmse(const std::vector<ConvergencePoint>& curve, double target);

// The curve's last RMSE (infinity without points).
double finalRmse(const RenderStats& stats);

// The target and the speedups of several candidates, each run `repeats` times (thesis 4.7).
struct TimeToQuality {
    double target = 0.0;          // median final RMSE of the baseline's runs of length T
    Spread baselineSeconds;       // the baseline's time to the target (about T)
    std::vector<Spread> seconds;  // each candidate's time to the target (infinity: not reached)
    std::vector<double> speedup;  // baseline median over candidate median (0: not reached)
};
// baseline: the baseline's runs; candidates[i]: candidate i's runs (each run's curve against one reference).
TimeToQuality timeToQuality(const std::vector<RenderResult>& baseline,
                            const std::vector<std::vector<RenderResult>>& candidates);

// The settings every experiment's renders start from: --device, --threads.
RenderSettings experimentSettings(const ExperimentOptions& options);

// Sets `algorithm` on `settings`; where settings.device cannot run its reference renderer (cuda: only pt),
// the catalog's first mapping of it that the device runs (bpt: NaiveBPT, vcm: VCMsk, ...). Throws
// std::invalid_argument when there is none (lt on cuda).
void setAlgorithmForDevice(RenderSettings& settings, Algorithm algorithm);

// `settings` rendered repeats times with seeds options.seed + r (seed + r + seedOffset).
std::vector<RenderResult> repeatedRenders(const Scene& scene, RenderSettings settings, const ExperimentOptions& options,
                                          uint32_t seedOffset = 0);

// The reference of `scene` (spec: its name in the file name) for the experiments: renderBatchedReference's
// files in options.refDir, rendered by `algorithm` in `batches` batches of seconds / batches, or read back
// (resumed) when the same reference was rendered before.
BatchedReference experimentReference(const ExperimentOptions& options, const std::string& spec, const Scene& scene,
                                     const std::string& algorithm, double seconds, int batches = 4);

// The scenes shared with raylab (the thesis-like comparison's meshes): <checkout>/../shared/scenes/<relative>,
// the checkout being the one the binary was built in; "" when it is not there.
std::string sharedScene(const std::string& relative);

// A scene as the commands load it (a default sun and sky when it has no light) at size WxH.
Scene loadExperimentScene(const std::string& spec, const std::string& size);

}  // namespace rl
