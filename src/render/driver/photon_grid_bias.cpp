#include "render/driver/photon_grid_bias.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "render/driver/driver.h"

namespace rl {

namespace {

// The image mean after every iteration of one render: a hook whose period (1 us) is shorter than any
// iteration sees the film after each (the driver steps a hook's next time by its period, so not shorter).
std::vector<double> meanPerIteration(const Scene& scene, const RenderSettings& settings) {
    std::vector<double> means(settings.iterations, std::nan(""));
    LoopHook hook;
    hook.periodSeconds = 1e-6;
    hook.onFilm = [&](const Film& film, const RenderStats& stats, bool) {
        if (stats.iterations == 0 || stats.iterations > means.size() || film.paths == 0) return;
        double sum = 0;
        for (double v : film.sum) sum += v;
        means[stats.iterations - 1] = sum / (double(film.paths) * 3.0);
    };
    renderProgressive(scene, settings, {}, {hook});
    return means;
}

}  // namespace

double GridBiasCurve::zScore() const {
    if (relativeDifference.empty() || !(standardError.back() > 0)) return 0.0;
    return std::fabs(relativeDifference.back()) / standardError.back();
}

GridBiasCurve measureGridBias(const Scene& scene, PhotonGridType grid, const GridBiasOptions& o) {
    const size_t n = o.iterations;
    std::vector<std::vector<double>> diff(n);  // per iteration count, one difference per seed
    std::vector<double> fullSum(n, 0.0);
    for (uint32_t k = 0; k < o.seeds; ++k) {
        RenderSettings st;
        st.algorithm = Algorithm::Ppm;
        st.iterations = o.iterations;
        st.seed = o.firstSeed + k;
        st.radius = o.radius;
        st.threads = o.threads;
        st.photonGrid = PhotonGridType::Full;
        std::vector<double> full = meanPerIteration(scene, st);
        st.photonGrid = grid;
        std::vector<double> other = meanPerIteration(scene, st);
        for (size_t i = 0; i < n; ++i) {
            if (!std::isfinite(full[i]) || !std::isfinite(other[i]))
                throw std::runtime_error("measureGridBias: iteration " + std::to_string(i + 1) + " was not seen");
            diff[i].push_back(other[i] - full[i]);
            fullSum[i] += full[i];
        }
    }
    GridBiasCurve c;
    for (size_t i = 0; i < n; ++i) {
        const double m = double(diff[i].size()), full = fullSum[i] / m;
        double mean = 0, var = 0;
        for (double d : diff[i]) mean += d;
        mean /= m;
        for (double d : diff[i]) var += (d - mean) * (d - mean);
        double se = m > 1 ? std::sqrt(var / (m - 1) / m) : 0.0;
        c.relativeDifference.push_back(mean / full);
        c.standardError.push_back(se / full);
        c.fullMean = full;
    }
    return c;
}

}  // namespace rl
