// Thesis section 4.5 (lines 4404-4723): the photon search structures of PPM, SPPM and PBPM. Table 4.4:
// WhileQuery against NaiveQuery (Algorithm 2); Table 4.5: Full Hash Grid, Rectified Stochastic Hash Grid and
// kD-tree at equal quality (the time-to-quality method of methodology.h), with their memory; Table 4.6: the
// time of each pass per frame; Figure 4.8: the bias of the original stochastic grid on the albedo-0.99 box.
// The thesis's scenes are not available: raylab's rows are SmallVCM's boxes, the thesis's are typed in beside.
#include "tools/experiment/experiments_photon.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "render/driver/driver.h"
#include "render/driver/photon_grid_bias.h"
#include "scene/scene_loader.h"
#include "tools/experiment/methodology.h"
#include "tools/reference_cache.h"

namespace rl {

namespace {

using nlohmann::json;

struct PhotonSetup {
    std::vector<std::string> scenes;
    std::string size;
    uint32_t iterations;  // per timed render (Tables 4.4, 4.6)
};

PhotonSetup photonSetup(const ExperimentOptions& o) {
    if (o.quick) return {{"smallvcm:0", "smallvcm:1"}, "128x128", 8};
    return {{"smallvcm:0", "smallvcm:1", "smallvcm:2", "smallvcm:3"}, "512x512", 20};
}

// The thesis's six scenes (Tables 4.4-4.6).
const char* const kThesisScenes[6] = {"CoronaRoom", "CoronaWatch",  "LivingRoom",
                                      "BiolitFull", "CrytekSponza", "GrandCentral"};

json cell(double v) { return std::isfinite(v) ? json(v) : json(); }

// Rows of raylab's scenes (thesis cells null), then the average row with both, then the thesis's scenes
// (raylab cells null): raylab's and the thesis's numbers stand in the same columns only where the scenes
// agree, in the averages.
void addSideBySideRows(ExperimentTable& t, const std::vector<std::string>& scenes,
                       const std::vector<std::vector<double>>& raylab, const double thesis[7][6]) {
    const size_t nr = raylab.empty() ? 0 : raylab[0].size();
    std::vector<double> avg(nr, 0.0);
    for (size_t s = 0; s < scenes.size(); ++s) {
        std::vector<json> row = {scenes[s]};
        for (size_t c = 0; c < nr; ++c) row.push_back(cell(raylab[s][c])), avg[c] += raylab[s][c] / scenes.size();
        for (int c = 0; c < 6; ++c) row.push_back(json());
        t.rows.push_back(row);
    }
    std::vector<json> a = {"Average"};
    for (double v : avg) a.push_back(cell(v));
    for (int c = 0; c < 6; ++c) a.push_back(thesis[6][c]);
    t.rows.push_back(a);
    for (int s = 0; s < 6; ++s) {
        std::vector<json> row = {std::string(kThesisScenes[s]) + " (thesis)"};
        for (size_t c = 0; c < nr; ++c) row.push_back(json());
        for (int c = 0; c < 6; ++c) row.push_back(thesis[s][c]);
        t.rows.push_back(row);
    }
}

RenderSettings photonSettings(const ExperimentOptions& o, const char* algorithm, const char* grid, const char* query) {
    RenderSettings st = experimentSettings(o);
    st.algorithm = parseAlgorithm(algorithm);
    st.photonGrid = parsePhotonGrid(grid);
    st.photonQuery = parsePhotonQuery(query);
    return st;
}

// Table 4.4, lines 4619-4626: WhileQuery speedup, GTX 580 PPM SPPM PBPM, GTX 680 PPM SPPM PBPM.
const double kThesis44[7][6] = {{0.99, 0.99, 0.99, 0.98, 1.03, 1.03}, {1.01, 1.01, 1.01, 1.02, 0.99, 1.01},
                                {1.03, 1.03, 1.00, 1.01, 1.03, 1.01}, {1.33, 1.31, 1.03, 1.43, 1.34, 1.04},
                                {1.09, 1.08, 1.05, 1.11, 1.13, 1.08}, {1.03, 1.03, 1.01, 0.98, 0.98, 1.02},
                                {1.09, 1.09, 1.01, 1.10, 1.10, 1.03}};

// Table 4.5, lines 4635-4642: time-to-quality speedup relative to Full on GTX 580; GTX 580 Full Stoch. kD,
// GTX 680 Full Stoch. kD.
const double kThesis45[7][6] = {{1.00, 0.87, 0.43, 0.91, 0.78, 0.46}, {1.00, 0.54, 0.44, 0.91, 0.48, 0.43},
                                {1.00, 0.51, 0.15, 1.06, 0.59, 0.13}, {1.00, 0.45, 0.11, 1.04, 0.50, 0.10},
                                {1.00, 0.64, 0.25, 1.21, 0.80, 0.22}, {1.00, 0.53, 0.21, 1.10, 0.61, 0.18},
                                {1.00, 0.55, 0.22, 1.06, 0.61, 0.20}};

// Table 4.6, lines 4669-4674 (GTX 580): photons per frame [k], then ms of Full (light, construct, camera),
// Rectified Stochastic (light, camera: photons are inserted during the light pass), kD-tree (light,
// construct, camera).
const double kThesis46[6][9] = {{147, 16.81, 1.56, 10.82, 16.72, 10.59, 18.50, 34.45, 15.37},
                                {175, 15.18, 1.68, 14.77, 15.21, 12.97, 14.69, 41.76, 20.75},
                                {1788, 49.93, 9.49, 27.29, 51.52, 21.16, 47.85, 506.27, 31.56},
                                {1493, 36.73, 6.69, 17.78, 37.95, 12.32, 35.55, 504.84, 25.05},
                                {571, 42.73, 3.50, 14.26, 43.65, 12.14, 36.77, 191.52, 13.51},
                                {746, 44.30, 4.54, 18.76, 44.77, 16.02, 42.00, 254.72, 20.18}};

const char* const kGrids[3] = {"full", "stochastic-rectified", "kdtree"};

}  // namespace

void runTable44(ExperimentOutput& out) {
    const ExperimentOptions& o = out.options();
    const PhotonSetup s = photonSetup(o);
    const char* algorithms[3] = {"ppm", "sppm", "pbpm"};
    out.setting("scenes", s.scenes);
    out.setting("size", s.size);
    out.setting("iterations", s.iterations);
    out.setting("grid", "full");
    std::vector<std::vector<double>> speedups;
    bool identical = true;
    std::string differing;
    for (const std::string& spec : s.scenes) {
        const Scene scene = loadExperimentScene(spec, s.size);
        std::vector<double> row;
        for (const char* algo : algorithms) {
            std::vector<double> ratios;  // naive time / while time, one per repeat, the two runs interleaved
            for (int r = 0; r < repeatsOf(o); ++r) {
                RenderSettings st = photonSettings(o, algo, "full", "naive");
                st.iterations = s.iterations;
                st.seed = o.seed + uint32_t(r);
                const RenderResult naive = renderProgressive(scene, st);
                st.photonQuery = PhotonQueryMode::While;
                const RenderResult wq = renderProgressive(scene, st);
                ratios.push_back(naive.stats.seconds / wq.stats.seconds);
                if (naive.image.rgb != wq.image.rgb) identical = false, differing += " " + spec + "/" + algo;
            }
            row.push_back(spreadOf(ratios).median);
            std::printf("  %s %s: WhileQuery speedup %.3f\n", spec.c_str(), algo, row.back());
            std::fflush(stdout);
        }
        speedups.push_back(row);
    }
    ExperimentTable t;
    t.id = "table-4.4";
    t.title = "WhileQuery speedup over NaiveQuery (Full Hash Grid)";
    t.columns = {"scene",
                 "PPM",
                 "SPPM",
                 "PBPM",
                 "thesis GTX 580 PPM",
                 "thesis 580 SPPM",
                 "thesis 580 PBPM",
                 "thesis GTX 680 PPM",
                 "thesis 680 SPPM",
                 "thesis 680 PBPM"};
    addSideBySideRows(t, s.scenes, speedups, kThesis44);
    t.note =
        "Speedup = rendering time with NaiveQuery / with WhileQuery (Algorithm 2, lines 4531-4602) for the "
        "same iterations and seed, median over the repeats. On a CPU a thread runs one query at a time, so "
        "there is no warp divergence for WhileQuery to remove and speedups near 1 are expected; the "
        "thesis's GPU speedups (Table 4.4, lines 4619-4626) come from scenes with strongly varying photon "
        "density. Thesis rows are its scenes, not raylab's.";
    out.table(t);
    out.claim("WhileQuery visits the photons NaiveQuery visits, in the same order: identical images", identical,
              identical ? "every scene and algorithm bit-identical" : "differing:" + differing);
}

void runTable45(ExperimentOutput& out) {
    const ExperimentOptions& o = out.options();
    const std::vector<std::string> scenes = o.quick ? std::vector<std::string>{"smallvcm:1"} : photonSetup(o).scenes;
    const std::string size = o.quick ? "64x64" : "512x512";
    const double T = o.quick ? 1.0 : 60.0, factor = o.quick ? 2.5 : 3.0, refSeconds = o.quick ? 3.0 : 1200.0;
    out.setting("scenes", scenes);
    out.setting("size", size);
    out.setting("baseline_seconds", T);
    out.setting("candidate_seconds", T * factor);
    out.setting("reference", {{"algorithm", "vcm"}, {"seconds", refSeconds}});
    out.setting("algorithm", "ppm");
    std::vector<std::vector<double>> speedups, memory;
    for (const std::string& spec : scenes) {
        const Scene scene = loadExperimentScene(spec, size);
        const BatchedReference ref = experimentReference(o, spec, scene, "vcm", refSeconds);
        const std::string refId = "ref-" + sceneFileStem(spec);
        out.image({refId, "reference (vcm)", spec, "vcm", sceneFileStem(spec), ""}, ref.mean);
        out.reference(spec, refId, ref.info);
        std::vector<std::vector<RenderResult>> runs;
        for (int g = 0; g < 3; ++g) {
            RenderSettings st = photonSettings(o, "ppm", kGrids[g], "while");
            st.reference = &ref.mean;
            st.timeLimit = g == 0 ? T : T * factor;
            runs.push_back(repeatedRenders(scene, st, o));
            const std::string id = sceneFileStem(spec) + "-ppm-" + kGrids[g];
            out.image({id, std::string("ppm, ") + kGrids[g], spec, "ppm", sceneFileStem(spec), refId},
                      runs.back().front().image);
        }
        const TimeToQuality q = timeToQuality(runs[0], {runs[1], runs[2]});
        speedups.push_back({1.0, q.speedup[0], q.speedup[1]});
        std::printf("  %s: target RMSE %.4g; rectified %.3fx, kd-tree %.3fx\n", spec.c_str(), q.target, q.speedup[0],
                    q.speedup[1]);
        std::fflush(stdout);
        // Memory per frame (the last iteration of the first repeat): photon positions and each structure.
        std::vector<double> mem;
        for (int g = 0; g < 3; ++g) {
            const BidirIterationStats& b = runs[g].front().stats.bidir.back();
            if (g == 0) mem.push_back(double(b.lightVertices)), mem.push_back(b.photonBytes / 1e6);
            mem.push_back(b.gridBytes / 1e6);
            if (g == 0) mem.push_back(double(b.gridBytes) / std::max<double>(1.0, double(b.lightVertices)));
        }
        memory.push_back(mem);
    }
    ExperimentTable t;
    t.id = "table-4.5";
    t.title = "Photon search structures: speedup at equal quality relative to the Full Hash Grid (PPM)";
    t.columns = {"scene",
                 "Full",
                 "Stoch.",
                 "kD",
                 "thesis GTX 580 Full",
                 "thesis 580 Stoch.",
                 "thesis 580 kD",
                 "thesis GTX 680 Full",
                 "thesis 680 Stoch.",
                 "thesis 680 kD"};
    addSideBySideRows(t, scenes, speedups, kThesis45);
    t.note =
        "Speedup = the Full Hash Grid's time to the RMSE it reaches in T over each structure's time to it "
        "(methodology.h, thesis 4.4.4), PPM with WhileQuery; Stoch. is the Rectified Stochastic Hash Grid "
        "(the original one converges to another image, lines 4697-4700). 0: not reached in the candidates' "
        "time. Thesis values: Table 4.5, lines 4635-4642 (its baseline: Full on GTX 580 in 10 minutes).";
    out.table(t);
    ExperimentTable m;
    m.id = "table-4.5-memory";
    m.title = "Photon search structure memory per frame (thesis 4.5.4)";
    m.columns = {"scene", "photons", "photons [MB]", "Full [MB]", "Full [B/photon]", "Rectified [MB]", "kD-tree [MB]"};
    for (size_t s = 0; s < scenes.size(); ++s) {
        std::vector<json> row = {scenes[s]};
        for (double v : memory[s]) row.push_back(cell(v));
        m.rows.push_back(row);
    }
    m.rows.push_back({"thesis (lines 4604-4611)", json(), json(), 3.5, "4 B per cell", 3.5, "< 20"});
    m.note =
        "The structure the queries read, without the photons (BidirIterationStats::gridBytes), and the "
        "photon positions (12 B each). The thesis: both hash grids take 4 B per cell and 3.5 MB in its "
        "setup, the kD-tree always below 20 MB, and the photons dominate (lines 4604-4611).";
    out.table(m);
}

void runTable46(ExperimentOutput& out) {
    const ExperimentOptions& o = out.options();
    const PhotonSetup s = photonSetup(o);
    out.setting("scenes", s.scenes);
    out.setting("size", s.size);
    out.setting("iterations", s.iterations);
    out.setting("algorithm", "ppm");
    ExperimentTable t;
    t.id = "table-4.6";
    t.title = "Time per frame of the passes of PPM [ms] for each search structure";
    t.columns = {"scene",       "#photons [k]",  "Full Light",       "Full Construct.",
                 "Full Camera", "Rect. Light",   "Rect. Construct.", "Rect. Camera",
                 "kD Light",    "kD Construct.", "kD Camera"};
    bool kdSlower = true;
    std::string kdDetail;
    for (const std::string& spec : s.scenes) {
        const Scene scene = loadExperimentScene(spec, s.size);
        std::vector<json> row = {spec};
        std::vector<double> build[3];  // per structure: every iteration's construction time of every repeat
        for (int g = 0; g < 3; ++g) {
            RenderSettings st = photonSettings(o, "ppm", kGrids[g], "while");
            st.iterations = s.iterations;
            std::vector<double> light, camera;
            double photons = 0;
            for (const RenderResult& r : repeatedRenders(scene, st, o))
                for (const BidirIterationStats& b : r.stats.bidir) {
                    light.push_back(b.lightPassSeconds * 1e3);
                    build[g].push_back(b.buildSeconds * 1e3);
                    camera.push_back(b.cameraPassSeconds * 1e3);
                    photons = double(b.lightVertices) / 1e3;
                }
            if (g == 0) row.push_back(photons);
            row.push_back(median(light)), row.push_back(median(build[g])), row.push_back(median(camera));
        }
        // The fastest frame of each: other processes on a shared machine only ever add time, so the minimum
        // over the frames is the estimate of the cost least disturbed by them.
        const Spread full = spreadOf(build[0]), kd = spreadOf(build[2]);
        if (!(kd.low > full.low)) kdSlower = false;
        char d[200];
        std::snprintf(d, sizeof d, " %s: kD %.3g ms (median %.3g), Full %.3g ms (median %.3g);", spec.c_str(), kd.low,
                      kd.median, full.low, full.median);
        kdDetail += d;
        t.rows.push_back(row);
        std::printf("  %s done\n", spec.c_str());
        std::fflush(stdout);
    }
    for (int sc = 0; sc < 6; ++sc) {
        const double* v = kThesis46[sc];
        t.rows.push_back({std::string(kThesisScenes[sc]) + " (thesis GTX 580)", v[0], v[1], v[2], v[3], v[4], json(),
                          v[5], v[6], v[7], v[8]});
    }
    t.note =
        "Median over the frames (iterations) of all repeats of each pass: photon tracing (Light), building "
        "the search structure (Construct.), camera sub-paths with density estimation (Camera). raylab's "
        "Rectified Stochastic grid inserts photons during the light pass and its Construct. is the "
        "reservoir choice per cell (finishStochastic); the thesis's has no such pass. Thesis rows: Table "
        "4.6, lines 4669-4674 (GTX 580; its GTX 680 rows are lines 4678-4683), 15-minute averages; its "
        "#photons is per frame.";
    out.table(t);
    out.claim(
        "Building the kD-tree takes longer than building the Full Hash Grid (thesis: up to 75x, line 4654): "
        "the fastest frame of each",
        kdSlower, "construction times, fastest frame:" + kdDetail);
}

void runFigure48(ExperimentOutput& out) {
    const ExperimentOptions& o = out.options();
    const std::string spec = "albedo-box";
    Scene scene = loadScene(spec);
    const int size = o.quick ? 32 : 64;
    scene.camera.width = scene.camera.height = size;
    GridBiasOptions g;  // the test's measurement (tests/render/test_stochastic_grid.cpp)
    g.seeds = o.quick ? 40 : 200;
    g.iterations = o.quick ? 8 : 32;
    g.firstSeed = o.seed + 1;
    g.threads = o.threads;
    out.setting("scene", spec + " at " + std::to_string(size) + "x" + std::to_string(size));
    out.setting("algorithm", "ppm");
    out.setting("radius", g.radius);
    out.setting("seeds", g.seeds);
    out.setting("iterations", g.iterations);
    // Two-sided level 1e-3 for "unbiased"; "biased" needs 5 standard errors, so that it cannot hold by noise.
    const double zUnbiased = 3.2905, zBiased = 5.0;
    ExperimentFigure f;
    f.id = "figure-4.8";
    f.title = "Image mean of PPM with a stochastic grid relative to the Full Hash Grid (paired by seed)";
    f.xLabel = "iterations";
    f.yLabel = "(grid - full) / full, mean over seeds";
    ExperimentTable t;
    t.id = "figure-4.8-bias";
    t.title = "Relative difference of the image mean from the Full Hash Grid after the last iteration";
    t.columns = {"grid", "relative difference", "standard error", "z (absolute)", "verdict"};
    const std::pair<PhotonGridType, const char*> grids[2] = {{PhotonGridType::StochasticOriginal, "original"},
                                                             {PhotonGridType::StochasticRectified, "rectified"}};
    for (const auto& [type, label] : grids) {
        const GridBiasCurve c = measureGridBias(scene, type, g);
        FigureSeries fs{std::string(label) + " stochastic grid", {}, {}, {}, {}};
        for (size_t i = 0; i < c.relativeDifference.size(); ++i) {
            fs.x.push_back(double(i + 1));
            fs.y.push_back(c.relativeDifference[i]);
            fs.yLow.push_back(c.relativeDifference[i] - zUnbiased * c.standardError[i]);
            fs.yHigh.push_back(c.relativeDifference[i] + zUnbiased * c.standardError[i]);
        }
        f.series.push_back(fs);
        const double z = c.zScore();
        const bool biased = type == PhotonGridType::StochasticOriginal;
        t.rows.push_back({label, c.relativeDifference.back(), c.standardError.back(), z,
                          z > zBiased     ? "biased"
                          : z < zUnbiased ? "consistent with unbiased"
                                          : "undecided"});
        char d[200];
        std::snprintf(d, sizeof d, "(%s - full) / full = %.3g +- %.2g (1 s.e., %u seeds), |z| = %.2f", label,
                      c.relativeDifference.back(), c.standardError.back(), g.seeds, z);
        if (biased)
            out.claim("The original stochastic hash grid is biased (|z| > 5)", z > zBiased, d);
        else
            out.claim("The rectified stochastic hash grid is unbiased (|z| < 3.29, two-sided level 1e-3)",
                      z < zUnbiased, d);
        std::printf("  %s\n", d);
        std::fflush(stdout);
    }
    t.note =
        "Paired renders (render/driver/photon_grid_bias.h): per seed the image mean with the stochastic grid "
        "minus the one with the Full Hash Grid, which sees the same photons; the band of the figure is "
        "+-3.29 standard errors. The thesis shows the same as difference images against a path-traced "
        "reference (Figure 4.8, lines 4476-4479, 4505-4520): the original grid keeps the last photon "
        "written, and photons of longer paths arrive last.";
    out.figure(f);
    out.table(t);
    // The three images, each against the Full Hash Grid's (thesis Figure 4.8 a-c).
    const int imageSize = o.quick ? 64 : 256;
    scene.camera.width = scene.camera.height = imageSize;
    RenderSettings st = photonSettings(o, "ppm", "full", "while");
    st.radius = g.radius;
    st.iterations = o.quick ? 16 : 256;
    const char* ids[3] = {"albedo-box-full", "albedo-box-rectified", "albedo-box-original"};
    const char* names[3] = {"full", "stochastic-rectified", "stochastic-original"};
    for (int k = 0; k < 3; ++k) {
        st.photonGrid = parsePhotonGrid(names[k]);
        out.image({ids[k], std::string("ppm, ") + names[k] + " grid", spec, "ppm", "albedo-box", k ? ids[0] : ""},
                  renderProgressive(scene, st).image);
    }
}

}  // namespace rl
