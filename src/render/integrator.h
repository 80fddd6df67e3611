// The one integrator interface. Every algorithm and every mapping, on every
// device, is an Integrator; the one progressive driver (render/driver) runs
// any of them. Preparation (ray caster, upload, preparation passes) is the
// construction by the catalog's factory (makeIntegrator); iterate() adds one
// iteration to the film; the statistics go into RenderStats.
#pragma once

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <vector>

#include "core/image.h"
#include "render/settings.h"

namespace rl {

// The running sum of every path's radiance per pixel, in double precision. Path g of the run belongs to
// pixel g % pixels, so after `paths` paths pixel p holds pixelSampleCount(paths, pixels, p) of them.
struct Film {
    int width = 0, height = 0;
    std::vector<double> sum;  // RGB
    uint64_t paths = 0;
    // The integrator's carried state (Integrator::carriedState) as of `paths`, filled by the driver before a
    // LoopHook sees the film, so that a checkpoint holds it.
    std::vector<uint64_t> state;

    Film() = default;
    Film(int w, int h) : width(w), height(h), sum(size_t(w) * size_t(h) * 3, 0.0) {}
    uint64_t pixels() const { return uint64_t(width) * uint64_t(height); }
    // Adds one iteration's image (width * height * 3 floats), one path per pixel.
    void addIteration(const std::vector<float>& frame) {
        for (size_t i = 0; i < sum.size(); ++i) sum[i] += frame[i];
        paths += pixels();
    }
    // The estimate: each pixel's sum over its paths.
    Image resolve() const;
};

// --device cuda where no GPU is usable, or in a build without the CUDA back end.
struct DeviceUnavailable : std::runtime_error {
    using std::runtime_error::runtime_error;
};

class Integrator {
 public:
    virtual ~Integrator() = default;
    // Adds iteration `iteration` to film (sum and paths; a GPU integrator may keep the sum on the device until
    // syncFilm) and its counters to stats (rays, shadowRays, droppedSamples, per-iteration figures).
    virtual void iterate(uint32_t iteration, Film& film, RenderStats& stats) = 0;
    // Brings film.sum up to date before the driver reads it.
    virtual void syncFilm(Film&) {}
    // The statistics known once the run is over (SIMT counters, memory).
    virtual void finish(RenderStats&) {}
    // Makes film (sum and paths) the one the next iteration adds to, where the sum is kept elsewhere (a GPU
    // integrator's device film): a resumed checkpoint, or a distributed rank's per-iteration frame.
    virtual void loadFilm(const Film&) {}
    // Paths that one iteration adds (a PT mapping's frame: --paths-per-frame; the last may be cut short).
    virtual uint64_t pathsPerIteration(uint64_t pixels) const { return pixels; }
    // What an iteration's image depends on besides the seed, its index and film.paths: state that one
    // iteration leaves for the next (lvc-bpt's and vcm's light vertex cache capacity, grown after an
    // overflow). Checkpoints save it so that a resumed render continues exactly; empty for most integrators.
    virtual std::vector<uint64_t> carriedState() const { return {}; }
    // Restores carriedState(); throws std::invalid_argument when it is not one this integrator wrote.
    virtual void restoreState(const std::vector<uint64_t>& state) {
        if (!state.empty()) throw std::invalid_argument("this integrator carries no state across iterations");
    }
};

// The catalog's factory (render/driver/integrator_factory.cpp): the integrator of algorithmOf(settings),
// settings.mapping and settings.device, prepared for this scene. Settings must be valid (validateSettings).
std::unique_ptr<Integrator> makeIntegrator(const Scene& scene, const RenderSettings& settings);

// Paths of pixel p among the run's first `done` paths (path g belongs to pixel g % pixels).
inline uint64_t pixelSampleCount(uint64_t done, uint64_t pixels, uint64_t p) {
    return done / pixels + (p < done % pixels ? 1 : 0);
}

}  // namespace rl
