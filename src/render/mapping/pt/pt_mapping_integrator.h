// The integrator of the PT mappings, written once over the back end B
// (CpuMappingBackend, GpuMappingBackend): an iteration is one frame of
// --paths-per-frame paths run by PtMappingRunner; the back end adds each
// pixel's paths to the film in path order, so every mapping reproduces the
// reference path tracer's image.
#pragma once

#include <algorithm>

#include "render/integrator.h"
#include "render/mapping/pt/pt_runner.h"

namespace rl {

template <class B, class Tracer>
class PtMappingIntegrator : public Integrator {
 public:
    // view: the scene as the kernels see it (device pointers on a GPU); iterations: paths per pixel of the run
    // (0: frames until the driver's time limit).
    PtMappingIntegrator(const Tracer& tracer, const SceneView& view, const PathTracerParams& params,
                        const MappingConfig& mapping, uint32_t iterations)
        : tracer_(tracer),
          pixels_(uint64_t(view.camera.width) * uint64_t(view.camera.height)),
          cfg_(resolvePtMapping(mapping, pixels_, defaultPool(backend_, mapping.id))),
          target_(uint64_t(iterations) * pixels_) {
        backend_.allocPtFilm(pixels_);
        runner_ = std::make_unique<PtMappingRunner<B>>(backend_, cfg_);
        f_.scene = view;
        f_.params = params;
        f_.numPixels = uint32_t(pixels_);
    }

    void iterate(uint32_t, Film& film, RenderStats& stats) override {
        f_.firstPath = film.paths;
        f_.numPaths =
            uint32_t(target_ ? std::min<uint64_t>(cfg_.pathsPerFrame, target_ - film.paths) : cfg_.pathsPerFrame);
        runner_->frame(f_, tracer_);
        stats.droppedSamples += backend_.addPaths(f_, runner_->results(), film);
        backend_.synchronize();
        film.paths += f_.numPaths;
        stats.rays = stats.shadowRays = 0;
        for (const LaunchRecord& r : backend_.records()) stats.rays += r.rays, stats.shadowRays += r.shadowRays;
    }
    void syncFilm(Film& film) override { backend_.syncFilm(film); }
    void loadFilm(const Film& film) override { backend_.loadFilm(film); }
    uint64_t pathsPerIteration(uint64_t) const override { return cfg_.pathsPerFrame; }

    void finish(RenderStats& stats) override {
        MappingStats& ms = stats.mapping;
        ms.mapping = nameOf(cfg_.id);
        ms.kernelCount = runner_->kernels();
        ms.pathsPerFrame = cfg_.pathsPerFrame;
        // The lanes launched: one per path for the naive mappings, the pool for the others.
        const bool lanePerPath = cfg_.id == Mapping::NaiveMk || cfg_.id == Mapping::NaiveSk;
        ms.poolSize = lanePerPath ? cfg_.pathsPerFrame : cfg_.poolSize;
        ms.frames = stats.iterations;
        ms.memory = backend_.memory;
        for (const auto& m : ms.memory) ms.memoryBytes += m.second;
        ms.liveAfterStep = runner_->liveAfterStep();
        collectMappingStats(runner_->kernelNames(), runner_->launches(), backend_.records(), ms);
    }

    // The pool without --pool-size: the lanes of the mapping's pool kernel that the device holds at once.
    static uint32_t defaultPool(const B& b, Mapping id) {
        switch (id) {
            case Mapping::RegenerationSk:
                return b.template residentLanes<SingleKernel>(kDefaultPoolSize);
            case Mapping::RegenerationMk:
                return b.template residentLanes<ExtendKernel>(kDefaultPoolSize);
            case Mapping::StreamingMk:
                return b.template residentLanes<StreamExtendKernel>(kDefaultPoolSize);
            default:
                return kDefaultPoolSize;  // the naive mappings launch a lane per path
        }
    }

    // One untimed frame, then everything it counted is forgotten (a GPU loads its modules lazily).
    void warmUp() {
        Film scratch(int(pixels_), 1);
        f_.firstPath = 0;
        f_.numPaths = uint32_t(std::min<uint64_t>(cfg_.pathsPerFrame, pixels_));
        runner_->frame(f_, tracer_);
        backend_.addPaths(f_, runner_->results(), scratch);
        backend_.synchronize();
        backend_.resetFilm();
        backend_.zeroRecords();
        runner_->resetCounts();
    }

 private:
    Tracer tracer_;
    uint64_t pixels_;
    B backend_;  // before cfg_: the default pool is the back end's
    MappingConfig cfg_;
    uint64_t target_;
    std::unique_ptr<PtMappingRunner<B>> runner_;
    PtFrame f_;
};

}  // namespace rl
