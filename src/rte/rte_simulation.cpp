// simulateRte (rte/rte_simulation.h).
#include "rte/rte_simulation.h"

#include <chrono>
#include <memory>
#include <stdexcept>

#include "accel/embree_tracer.h"
#include "render/settings.h"
#include "rte/rte_two_level.h"

namespace rl {

namespace {

double secondsSince(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace

RteSimulationResult simulateRte(const Scene& scene, const RteSimulationOptions& o) {
    if (o.workload != "ao16" && o.workload != "pt")
        throw std::invalid_argument("--workload '" + o.workload + "': expected ao16 or pt");
    if (o.instances != "auto" && o.instances != "flatten")
        throw std::invalid_argument("--instances '" + o.instances + "': expected auto or flatten");
    validateRteConfig(o.config);
    const SceneView view = scene.view();
    if (view.numSpheres > 0)
        throw std::invalid_argument("the RTE unit intersects triangles only; " + scene.name + " has " +
                                    std::to_string(view.numSpheres) + " sphere(s)");
    if (view.numTriangles == 0) throw std::invalid_argument(scene.name + ": the scene has no triangles");
    RteWorkloadOptions wo = o.workloadOptions;
    RenderSettings rs;
    rs.maxDepth = wo.maxDepth;
    wo.maxDepth = pathTracerParams(scene, rs).maxDepth;

    RteSimulationResult r;
    auto t0 = std::chrono::steady_clock::now();
    RteBuildOptions bo = rteBuildOptionsFor(o.config);
    bo.bkdBuilder = o.bkdBuilder;
    RteAccel accel;
    r.twoLevel = o.instances == "auto" && rteSceneHasInstancing(scene);
    if (r.twoLevel) {
        RteSceneTwoLevel two = buildRteSceneTwoLevel(scene, o.accel, bo);
        accel = std::move(two.accel);
        r.bottomTrees = two.bottomTrees, r.worldTriangles = two.worldTriangles;
    } else {
        accel = buildRteAccel(view, o.accel, bo);
    }
    r.buildSeconds = secondsSince(t0);
    r.instances = accel.numInstances, r.imageTriangles = accel.numTriangles;

    std::unique_ptr<RteShadingWorkload> workload = makeRteWorkload(o.workload, view, wo);
    RteUnit unit(accel, o.config);
    t0 = std::chrono::steady_clock::now();
    runRteWorkload(unit, *workload);
    r.simSeconds = secondsSince(t0);
    r.stats = unit.stats();
    r.image = workload->image();
    r.width = uint32_t(workload->width());
    r.height = uint32_t(workload->height());
    r.triangles = view.numTriangles;
    r.accelNodes = accel.numNodes;
    r.accelBytes = accel.bytes.size();
    r.treelets = accel.treeletBytes.size();
    r.droppedContributions = workload->droppedContributions();
    r.maxDepth = wo.maxDepth;
    if (o.keepRays) r.rays = workload->rays(), r.hits = workload->hits();
    if (!o.validate) return r;

    // Every ray against Embree; the image against the same shading with an immediate ray caster.
    t0 = std::chrono::steady_clock::now();
    EmbreeScene embree(view);
    r.validation = validateRteRays(view, embree.tracer(), accel, workload->rays(), workload->hits());
    RteWorkloadOptions immediate = wo;
    immediate.record = false;
    std::unique_ptr<RteShadingWorkload> software = makeRteWorkload(o.workload, view, immediate);
    software->runImmediate(accel);
    // AO sums integers: bitwise. pt sums a pixel's contributions (tail) or paths (spp > 1) in
    // arrival order, which differs from the immediate caster's: allow the double-sum rounding.
    const float tolerance = o.workload == "pt" ? 1e-5f : 0.f;
    r.differingPixels = countDifferingPixels(r.image, software->image(), tolerance);
    r.validateSeconds = secondsSince(t0);
    return r;
}

}  // namespace rl
