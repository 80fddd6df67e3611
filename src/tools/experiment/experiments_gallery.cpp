// The gallery (README "Reproducing the thesis"): pt, bpt and vcm for equal time on two SmallVCM scenes,
// each against a batched vcm reference (tools/reference_batches.h), with their RMSE-against-time curves
// (thesis section 4.7, as Figure 4.10) and the images side by side. Small and quick, it is also the
// fixture of the report's browser test.
#include "tools/experiment/experiments_gallery.h"

#include <cmath>
#include <string>

#include "render/driver/driver.h"
#include "tools/experiment/experiment.h"
#include "tools/experiment/methodology.h"
#include "tools/reference_cache.h"

namespace rl {

namespace {

struct GallerySetup {
    std::vector<std::string> scenes;
    std::vector<std::string> algorithms;
    std::string size;
    double seconds, referenceSeconds;
    int batches;
};

GallerySetup gallerySetup(const ExperimentOptions& o) {
    if (o.quick) return {{"smallvcm:1", "smallvcm:3"}, {"pt", "bpt", "vcm"}, "64x64", 1.0, 6.0, 4};
    return {{"smallvcm:1", "smallvcm:3"}, {"pt", "bpt", "vcm"}, "256x256", 10.0, 120.0, 8};
}

}  // namespace

void runGallery(ExperimentOutput& out) {
    const ExperimentOptions& o = out.options();
    const GallerySetup g = gallerySetup(o);
    out.setting("scenes", g.scenes);
    out.setting("algorithms", g.algorithms);
    out.setting("size", g.size);
    out.setting("seconds_per_render", g.seconds);
    out.setting("reference_seconds", g.referenceSeconds);
    out.setting("reference_batches", g.batches);
    ExperimentFigure fig{
        "gallery-rmse", "RMSE against time (absolute, against the vcm reference)", "seconds", "RMSE", true, true, {}};
    ExperimentTable table{"gallery", "Final RMSE after equal time", {"scene"}, {}, ""};
    for (const std::string& a : g.algorithms) table.columns.push_back(a);
    table.columns.push_back("reference noise floor");
    table.note = "Absolute RMSE (ImageDiff::rmse) after " + std::to_string(g.seconds) +
                 " s each; the noise floor is the reference's own RMSE from the spread of its batches.";
    for (const std::string& spec : g.scenes) {
        const Scene scene = loadExperimentScene(spec, g.size);
        const BatchedReference ref = experimentReference(o, spec, scene, "vcm", g.referenceSeconds, g.batches);
        const std::string stem = sceneFileStem(spec), refId = stem + "-reference";
        out.image({refId, "reference (vcm, " + std::to_string(int(g.referenceSeconds)) + " s)", spec, "vcm", spec, ""},
                  ref.mean);
        out.reference(spec, refId, ref.info);
        std::vector<nlohmann::json> row{spec};
        for (const std::string& a : g.algorithms) {
            RenderSettings st = experimentSettings(o);
            st.algorithm = parseAlgorithm(a);
            st.timeLimit = g.seconds;
            st.reference = &ref.mean;
            const RenderResult r = renderProgressive(scene, st);
            FigureSeries s{a + " " + spec, {}, {}, {}, {}};
            for (const ConvergencePoint& p : r.stats.curve) {
                s.x.push_back(p.seconds);
                s.y.push_back(p.rmse);
            }
            const bool falls = s.y.size() >= 2 && s.y.back() < s.y.front();
            out.claim(a + " on " + spec + ": the RMSE falls with time", falls,
                      s.y.empty() ? "no curve"
                                  : "first " + std::to_string(s.y.front()) + ", last " + std::to_string(s.y.back()));
            out.claim(a + " on " + spec + ": its final RMSE lies above the reference's noise floor",
                      finalRmse(r.stats) > ref.info.noiseFloorAbsoluteRmse,
                      "final " + std::to_string(finalRmse(r.stats)) + ", floor " +
                          std::to_string(ref.info.noiseFloorAbsoluteRmse));
            row.push_back(finalRmse(r.stats));
            fig.series.push_back(std::move(s));
            out.image({stem + "-" + a, a + ", " + std::to_string(int(g.seconds)) + " s", spec, a, spec, refId},
                      r.image);
        }
        row.push_back(ref.info.noiseFloorAbsoluteRmse);
        table.rows.push_back(std::move(row));
    }
    out.table(table);
    out.figure(fig);
}

}  // namespace rl
