// Thesis sections 4.4.4, 4.6.3 and 4.7: the BPT mappings' speedups at equal RMSE (Tables 4.3 and A.1), VCM's
// single- and multi-kernel mappings (Table 4.7) and the RMSE against time of every algorithm (Figure 4.10),
// all by the time-to-quality methodology of methodology.h against cached batched references.
#include "tools/experiment/experiments_bidir.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "render/driver/driver.h"
#include "tools/bench_mappings.h"
#include "tools/experiment/methodology.h"
#include "tools/reference_cache.h"

namespace rl {

namespace {

std::string fixed(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%g", v);
    return b;
}

// The scenes, sizes and times of the mapping races. The thesis's scenes are not available; full runs add the
// shared Cornell box to SmallVCM's.
struct RaceSetup {
    std::vector<std::string> scenes;
    std::vector<std::string> sizes;  // frame sizes (a bidirectional frame is one iteration of the image)
    double seconds = 0.0;            // T: the baseline's time, whose final RMSE is the target
    double candidateFactor = 0.0;    // the others run until factor x T
    double refSeconds = 0.0;
};

RaceSetup raceSetup(const ExperimentOptions& o, const std::vector<std::string>& quickScenes, int sizes) {
    if (o.quick) {
        RaceSetup s{quickScenes, {"64x64"}, 0.8, 2.5, 3.0};
        if (sizes > 1) s.sizes = {"48x48", "96x96"};
        return s;
    }
    RaceSetup s{{"smallvcm:0", "smallvcm:1", "smallvcm:2", "smallvcm:3"}, {"1000x1000"}, 30.0, 2.5, 600.0};
    if (sizes > 1) s.sizes = {"1000x1000", "2000x2000"};  // thesis: 10^6 and 10^7 samples per pass
    if (const std::string p = sharedScene("bitterli-cornell-box/scene.xml"); !p.empty()) s.scenes.push_back(p);
    return s;
}

void recordSetup(ExperimentOutput& out, const RaceSetup& s, const std::string& refAlgo) {
    out.setting("scenes", s.scenes);
    out.setting("sizes", s.sizes);
    out.setting("baseline_seconds", s.seconds);
    out.setting("candidate_seconds", s.seconds * s.candidateFactor);
    out.setting("reference", {{"algorithm", refAlgo}, {"seconds", s.refSeconds}});
    out.setting("rmse", "absolute RMSE of linear RGB against the reference (the driver's curve, ImageDiff::rmse)");
}

// The reference of a scene, recorded with its image and noise floor.
Image referenceOf(ExperimentOutput& out, const std::string& spec, const Scene& scene, const std::string& algo,
                  double seconds, double* noiseFloor = nullptr) {
    const BatchedReference ref = experimentReference(out.options(), spec, scene, algo, seconds);
    char id[160];
    std::snprintf(id, sizeof id, "ref-%s-%dx%d", sceneFileStem(spec).c_str(), scene.camera.width, scene.camera.height);
    out.image({id, "reference (" + algo + ")", spec, algo, sceneFileStem(spec), ""}, ref.mean);
    out.reference(spec, id, ref.info);
    if (noiseFloor) *noiseFloor = ref.info.noiseFloorAbsoluteRmse;
    return ref.mean;
}

RenderSettings raceSettings(const ExperimentOptions& o, const Image& reference, double seconds) {
    RenderSettings st = experimentSettings(o);
    st.accel = Accel::Bvh;
    st.reference = &reference;
    st.timeLimit = seconds;
    return st;
}

// One race of mappings (the baseline first) on one scene at one size: their speedups at the RMSE the baseline
// reaches in T, and their camera-side lane utilization.
struct Race {
    TimeToQuality q;
    std::vector<double> utilization;
    std::vector<std::string> failures;  // a mapping that could not run (its message)
};

Race raceMappings(ExperimentOutput& out, const std::string& spec, const Scene& scene,
                  const std::vector<std::string>& mappings, const RaceSetup& s, const std::string& refAlgo) {
    const ExperimentOptions& o = out.options();
    double floor = 0.0;
    const Image ref = referenceOf(out, spec, scene, refAlgo, s.refSeconds, &floor);
    std::vector<RenderResult> baseline;
    std::vector<std::vector<RenderResult>> candidates;
    Race race;
    for (size_t i = 0; i < mappings.size(); ++i) {
        RenderSettings st = raceSettings(o, ref, i == 0 ? s.seconds : s.candidateFactor * s.seconds);
        st.mapping.id = parseMapping(mappings[i]);
        std::vector<RenderResult> runs;
        try {
            runs = repeatedRenders(scene, st, o);
            race.utilization.push_back(cameraUtilization(runs.front().stats.mapping));
            race.failures.push_back("");
        } catch (const std::exception& e) {
            if (i == 0) throw;
            race.utilization.push_back(std::nan(""));
            race.failures.push_back(e.what());
        }
        if (i == 0)
            baseline = std::move(runs);
        else
            candidates.push_back(std::move(runs));
    }
    race.q = timeToQuality(baseline, candidates);
    char floorNote[200];
    std::snprintf(floorNote, sizeof floorNote,
                  "%s %dx%d: the reference's noise floor (absolute RMSE %.3g) is %.0f%% of the target RMSE %.3g",
                  sceneFileStem(spec).c_str(), scene.camera.width, scene.camera.height, floor,
                  100 * floor / race.q.target, race.q.target);
    out.note(floorNote);
    std::printf("  %s %dx%d: target RMSE %.4g (%s in %.3g s)\n", sceneFileStem(spec).c_str(), scene.camera.width,
                scene.camera.height, race.q.target, mappings[0].c_str(), s.seconds);
    for (size_t i = 1; i < mappings.size(); ++i)
        std::printf("    %-14s %8.3f s  %.2fx\n", mappings[i].c_str(), race.q.seconds[i - 1].median,
                    race.q.speedup[i - 1]);
    std::fflush(stdout);
    return race;
}

// Speedups of a race as table cells: the baseline 1, a mapping that did not reach the target 0.
std::vector<nlohmann::json> speedupCells(const Race& r) {
    std::vector<nlohmann::json> cells = {1.0};
    for (size_t i = 0; i < r.q.speedup.size(); ++i)
        cells.push_back(r.failures[i + 1].empty() ? nlohmann::json(r.q.speedup[i]) : nlohmann::json());
    return cells;
}

std::vector<std::string> thesisNames(const std::vector<std::string>& mappings) {
    std::vector<std::string> n;
    for (const std::string& m : mappings) n.push_back(info(parseMapping(m)).thesis);
    return n;
}

// Thesis Tables 4.3 / A.1 (lines 4234-4258, 6036-6078): StreamingBPT NaiveBPT MultiBPT LVC-BPTsk LVC-BPTmk.
struct SpeedupRow {
    const char* scene;
    double v[5];
};
const std::vector<std::string> kBptMappings = {"streaming-bpt", "naive-bpt", "multi-bpt", "lvc-bpt-sk", "lvc-bpt-mk"};
struct ThesisBlock {
    const char* source;
    SpeedupRow rows[6];  // five scenes and the average
};
const ThesisBlock kBptThesis[] = {
    {"thesis GTX 580, 10^6 samples per pass",
     {{"CoronaRoom", {1.00, 0.91, 0.81, 1.15, 1.21}},
      {"CoronaWatch", {1.00, 1.41, 0.93, 1.41, 1.15}},
      {"BiolitFull", {1.00, 0.52, 0.57, 1.53, 1.81}},
      {"CrytekSponza", {1.00, 1.07, 0.93, 1.35, 1.29}},
      {"GrandCentral", {1.00, 0.70, 0.70, 1.29, 1.34}},
      {"Average", {1.00, 0.85, 0.77, 1.33, 1.33}}}},
    {"thesis GTX 680, 10^6 samples per pass",
     {{"CoronaRoom", {0.86, 0.72, 0.69, 1.24, 1.19}},
      {"CoronaWatch", {0.74, 1.17, 0.80, 1.32, 1.07}},
      {"BiolitFull", {0.89, 0.42, 0.58, 1.73, 1.92}},
      {"CrytekSponza", {0.84, 0.92, 0.92, 1.55, 1.12}},
      {"GrandCentral", {0.97, 0.55, 0.68, 1.39, 1.49}},
      {"Average", {0.85, 0.68, 0.71, 1.38, 1.27}}}},
    {"thesis GTX 580, 10^7 samples per pass",
     {{"CoronaRoom", {1.18, 0.92, 1.05, 1.18, 1.55}},
      {"CoronaWatch", {1.13, 1.15, 1.00, 1.18, 1.42}},
      {"BiolitFull", {1.02, 0.52, 0.95, 1.53, 2.07}},
      {"CrytekSponza", {1.07, 1.00, 1.05, 1.29, 1.44}},
      {"GrandCentral", {1.10, 0.71, 0.96, 1.28, 1.50}},
      {"Average", {1.17, 0.86, 1.07, 1.36, 1.66}}}},
    {"thesis GTX 680, 10^7 samples per pass",
     {{"CoronaRoom", {0.99, 0.73, 0.87, 1.26, 1.37}},
      {"CoronaWatch", {0.93, 1.18, 1.01, 1.40, 1.21}},
      {"BiolitFull", {0.94, 0.42, 0.96, 1.76, 2.13}},
      {"CrytekSponza", {0.92, 0.92, 1.11, 1.57, 1.22}},
      {"GrandCentral", {1.03, 0.55, 0.91, 1.41, 1.57}},
      {"Average", {0.95, 0.68, 0.96, 1.42, 1.41}}}},
};

void addThesisBlock(ExperimentTable& t, const ThesisBlock& b) {
    for (const SpeedupRow& r : b.rows) {
        std::vector<nlohmann::json> row = {r.scene, b.source};
        for (double v : r.v) row.push_back(v);
        t.rows.push_back(row);
    }
}

// Rows "scene, source, speedups..." of every scene (and their average) at each size of the setup.
void bptTable(ExperimentOutput& out, ExperimentTable& t, const RaceSetup& s, const std::vector<std::string>& maps,
              const std::string& refAlgo) {
    for (const std::string& size : s.sizes) {
        std::vector<double> sum(maps.size(), 0.0);
        const std::string source = "raylab " + out.options().device + ", " + size + " samples per pass";
        for (const std::string& spec : s.scenes) {
            const Scene scene = loadExperimentScene(spec, size);
            const Race r = raceMappings(out, spec, scene, maps, s, refAlgo);
            std::vector<nlohmann::json> row = {sceneFileStem(spec), source};
            const std::vector<nlohmann::json> cells = speedupCells(r);
            row.insert(row.end(), cells.begin(), cells.end());
            for (size_t i = 0; i < maps.size(); ++i) sum[i] += cells[i].is_number() ? cells[i].get<double>() : 0.0;
            t.rows.push_back(row);
            for (size_t i = 1; i < maps.size(); ++i)
                if (!r.failures[i].empty()) out.note(maps[i] + " on " + spec + ": " + r.failures[i]);
        }
        std::vector<nlohmann::json> avg = {"Average", source};
        for (double v : sum) avg.push_back(v / double(s.scenes.size()));
        t.rows.push_back(avg);
    }
}

const char* kSpeedupNote =
    "Speedup: the baseline's time to the target RMSE over the mapping's, the target being the RMSE the baseline "
    "reaches in T (the median over the repeats; thesis section 4.4.4, lines 4206-4222); 0: the target was not "
    "reached in the candidates' time. ";

}  // namespace

void runTable43(ExperimentOutput& out) {
    const RaceSetup s = raceSetup(out.options(), {"smallvcm:2"}, 1);
    recordSetup(out, s, "bpt");
    ExperimentTable t{
        "table-4.3", "Relative BPT speedup at equal RMSE, relative to StreamingBPT", {"scene", "source"}, {}, ""};
    for (const std::string& n : thesisNames(kBptMappings)) t.columns.push_back(n);
    bptTable(out, t, s, kBptMappings, "bpt");
    addThesisBlock(t, kBptThesis[0]);
    addThesisBlock(t, kBptThesis[1]);
    t.note = std::string(kSpeedupNote) + "raylab: T = " + fixed(s.seconds) +
             " s, relative to its own StreamingBPT on the same device; reference: bpt in 4 batches. Thesis: Table "
             "4.3 (lines 4234-4258), relative to StreamingBPT on GTX 580 after 10 minutes, reference NaiveBPT 10 h.";
    out.table(t);
    bool finite = true;
    for (const auto& row : t.rows)
        if (row[1].get<std::string>().rfind("raylab", 0) == 0)
            for (size_t c = 2; c < row.size(); ++c) finite = finite && row[c].is_number() && row[c].get<double>() > 0;
    out.claim("every BPT mapping reaches the baseline's target RMSE (a finite speedup) on every scene", finite,
              "a speedup 0 or missing: not reached in " + fixed(s.candidateFactor) + " x T");
}

void runTableA1(ExperimentOutput& out) {
    const RaceSetup s = raceSetup(out.options(), {"smallvcm:2"}, 2);
    recordSetup(out, s, "bpt");
    ExperimentTable t{
        "table-a.1", "Relative BPT speedup at equal RMSE at two frame sizes", {"scene", "source"}, {}, ""};
    for (const std::string& n : thesisNames(kBptMappings)) t.columns.push_back(n);
    bptTable(out, t, s, kBptMappings, "bpt");
    for (const ThesisBlock& b : kBptThesis) addThesisBlock(t, b);
    t.note = std::string(kSpeedupNote) +
             "raylab: a bidirectional frame is one iteration over the image, so the samples per pass are the "
             "image's pixels; each size is relative to StreamingBPT at that size with its own reference (RMSEs of "
             "different image sizes do not compare), the thesis's to StreamingBPT at 10^6 on GTX 580 (Table A.1, "
             "lines 6036-6078).";
    out.table(t);
}

void runTable47(ExperimentOutput& out) {
    const RaceSetup s = raceSetup(out.options(), {"smallvcm:1"}, 1);
    recordSetup(out, s, "vcm");
    const std::vector<std::string> maps = {"vcm-sk", "vcm-mk"};
    ExperimentTable t{
        "table-4.7", "Relative performance of VCMsk and VCMmk", {"scene", "source", "VCMsk", "VCMmk"}, {}, ""};
    bptTable(out, t, s, maps, "vcm");
    // Thesis Table 4.7 (lines 4781-4790): VCMsk VCMmk on GTX 580, then on GTX 680 (relative to VCMsk on 580).
    const SpeedupRow thesis[] = {{"CoronaRoom", {1.00, 0.98, 0.93, 0.85}},   {"CoronaWatch", {1.00, 0.79, 0.87, 0.71}},
                                 {"LivingRoom", {1.00, 1.04, 0.92, 0.88}},   {"BiolitFull", {1.00, 1.03, 0.92, 0.86}},
                                 {"CrytekSponza", {1.00, 0.91, 1.00, 0.85}}, {"GrandCentral", {1.00, 0.97, 0.92, 0.87}},
                                 {"Average", {1.00, 0.95, 0.93, 0.83}}};
    for (int gpu = 0; gpu < 2; ++gpu)
        for (const SpeedupRow& r : thesis)
            t.rows.push_back({r.scene, gpu ? "thesis GTX 680" : "thesis GTX 580", r.v[2 * gpu], r.v[2 * gpu + 1]});
    t.note = std::string(kSpeedupNote) +
             "raylab: relative to its own VCMsk; reference: vcm in 4 batches. Thesis: "
             "Table 4.7 (lines 4781-4790), relative to VCMsk on GTX 580.";
    out.table(t);
}

void runFigure410(ExperimentOutput& out) {
    const ExperimentOptions& o = out.options();
    const std::vector<std::string> algos = {"pt", "lt", "bpt", "lvc-bpt", "ppm", "sppm", "pbpm", "vcm"};
    std::vector<std::string> scenes = {"smallvcm:0", "smallvcm:1", "smallvcm:2", "smallvcm:3"};
    const std::string size = o.quick ? "64x64" : "512x512";
    const double seconds = o.quick ? 0.5 : 60.0, refSeconds = o.quick ? 2.0 : 1800.0;
    if (!o.quick)
        for (const char* rel : {"bitterli-cornell-box/scene.xml"})
            if (const std::string p = sharedScene(rel); !p.empty()) scenes.push_back(p);
    out.setting("scenes", scenes);
    out.setting("algorithms", algos);
    out.setting("size", size);
    out.setting("seconds", seconds);
    out.setting("reference", {{"algorithm", "vcm"}, {"seconds", refSeconds}});
    out.setting("rmse", "absolute RMSE of linear RGB against the reference (the driver's curve, ImageDiff::rmse)");
    ExperimentTable t{
        "figure-4.10-time-to-rmse", "Seconds to the target RMSE of every algorithm", {"scene", "target"}, {}, ""};
    for (const std::string& a : algos) t.columns.push_back(a);
    for (const std::string& spec : scenes) {
        const Scene scene = loadExperimentScene(spec, size);
        const Image ref = referenceOf(out, spec, scene, "vcm", refSeconds);
        const std::string stem = sceneFileStem(spec);
        ExperimentFigure f{"figure-4.10-" + stem, "RMSE against time on " + stem, "seconds", "RMSE", true, true, {}};
        std::vector<std::vector<RenderResult>> runs;
        for (const std::string& a : algos) {
            RenderSettings st = raceSettings(o, ref, seconds);
            st.accel = experimentSettings(o).accel;  // the default CPU caster: algorithms, not mappings
            try {
                setAlgorithmForDevice(st, parseAlgorithm(a));
            } catch (const std::invalid_argument& e) {  // lt on cuda
                out.note(std::string(e.what()) + ": left out on " + stem);
                runs.emplace_back();
                f.series.push_back({a, {}, {}, {}, {}});
                continue;
            }
            runs.push_back(repeatedRenders(scene, st, o));
            FigureSeries series{a, {}, {}, {}, {}};
            const size_t n = std::min_element(runs.back().begin(), runs.back().end(), [](auto& x, auto& y) {
                                 return x.stats.curve.size() < y.stats.curve.size();
                             })->stats.curve.size();
            for (size_t i = 0; i < n; ++i) {  // the driver samples every run at the same log-spaced times
                std::vector<double> ts, es;
                for (const RenderResult& r : runs.back()) {
                    ts.push_back(r.stats.curve[i].seconds);
                    es.push_back(r.stats.curve[i].rmse);
                }
                const Spread e = spreadOf(es);
                series.x.push_back(median(ts));
                series.y.push_back(e.median);
                series.yLow.push_back(e.low);
                series.yHigh.push_back(e.high);
            }
            f.series.push_back(series);
            out.image({stem + "-" + a, a, spec, a, stem, "ref-" + stem + "-" + size}, runs.back().front().image);
        }
        out.figure(f);
        // Target as bench algorithms picks it: the worst final RMSE of pt, bpt, vcm and ppm (SmallVCM's four).
        double target = 0.0;
        for (size_t i = 0; i < algos.size(); ++i)
            if (algos[i] == "pt" || algos[i] == "bpt" || algos[i] == "vcm" || algos[i] == "ppm")
                for (const RenderResult& r : runs[i]) target = std::max(target, finalRmse(r.stats));
        std::vector<nlohmann::json> row = {stem, target};
        std::vector<double> times;
        for (const auto& rs : runs) {
            std::vector<double> ts;
            for (const RenderResult& r : rs) ts.push_back(timeToRmse(r.stats.curve, target));
            times.push_back(rs.empty() ? std::nan("") : median(ts));  // not run on this device
            row.push_back(std::isfinite(times.back()) ? nlohmann::json(times.back()) : nlohmann::json());
        }
        t.rows.push_back(row);
        if (spec == "smallvcm:0") {
            // The caustic scene: the glass sphere under the sun focuses a caustic that only light-side
            // techniques sample (pt cannot: the sun is a delta light).
            double worst = 0.0;
            std::string worstName;
            for (size_t i = 0; i < algos.size(); ++i)
                if (algos[i] != "vcm" && times[i] >= worst) worst = times[i], worstName = algos[i];
            const double vcm = times.back();
            char d[160];
            std::snprintf(d, sizeof d, "vcm %.3g s, slowest single technique %s %.3g s (inf: never), target %.4g", vcm,
                          worstName.c_str(), worst, target);
            out.claim(
                "on the caustic scene (smallvcm:0) vcm reaches the target RMSE, no later than the slowest "
                "other algorithm",
                std::isfinite(vcm) && vcm <= worst, d);
        }
    }
    t.note =
        "Seconds until each algorithm's RMSE curve (median over repeats) first reaches the scene's target, "
        "the worst final RMSE of pt, bpt, vcm and ppm after " +
        fixed(seconds) +
        " s (as `raylab bench algorithms`); empty: never reached. The thesis's Figure 4.10 is a plot on "
        "its own scenes (lines 4828-4968) whose values the text extraction lost.";
    out.table(t);
}

}  // namespace rl
