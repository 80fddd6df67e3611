// ExperimentOutput: one experiment's folder (tables as CSV and markdown, figures as CSV and SVG, images as EXR
// and PNG) and its experiment.json (schema in docs/experiments.md).
#include "tools/experiment/experiment.h"

#include <sys/utsname.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "core/atomic_file.h"
#include "raylab/raylab.h"
#include "tools/experiment/svg_plot.h"
#include "tools/reference_batches.h"

namespace rl {

namespace fs = std::filesystem;

namespace {

std::string isoNowUtc() {
    const std::time_t t = std::time(nullptr);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
    return buf;
}

// The first line a shell command prints ("" when it fails).
std::string commandLine(const std::string& cmd) {
    FILE* p = popen((cmd + " 2>/dev/null").c_str(), "r");
    if (!p) return "";
    char buf[512];
    std::string s = fgets(buf, sizeof buf, p) ? buf : "";
    const int rc = pclose(p);
    while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
    return rc == 0 ? s : "";
}

// The value after "key<spaces>:" in a /proc file's first matching line.
std::string procField(const char* file, const std::string& key) {
    std::ifstream f(file);
    std::string line;
    while (std::getline(f, line))
        if (line.rfind(key, 0) == 0) {
            const size_t c = line.find(':');
            return c == std::string::npos ? "" : line.substr(line.find_first_not_of(" \t", c + 1));
        }
    return "";
}

nlohmann::json machine() {
    utsname u{};
    uname(&u);
    const std::string memKb = procField("/proc/meminfo", "MemTotal");
    return {{"cpu", procField("/proc/cpuinfo", "model name")},
            {"cores", int(std::thread::hardware_concurrency())},
            {"memory_gib", memKb.empty() ? 0.0 : std::stod(memKb) / (1024.0 * 1024.0)},
            {"os", std::string(u.sysname) + " " + u.release},
            {"gpu", commandLine("nvidia-smi --query-gpu=name --format=csv,noheader")}};
}

// The commit of the checkout the binary was built in (it lives in the source tree's build folder).
nlohmann::json commitOf() {
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    const std::string dir = ec ? std::string(".") : exe.parent_path().string();
    const std::string git = "git -C '" + dir + "' ";
    const std::string commit = commandLine(git + "rev-parse HEAD");
    if (commit.empty()) return {{"commit", "unknown"}, {"dirty", false}};
    const std::string dirty = commandLine(git + "status --porcelain --untracked-files=no | head -1");
    return {{"commit", commit}, {"dirty", !dirty.empty()}};
}

std::string csvCell(const nlohmann::json& v) {
    if (v.is_null()) return "";
    if (v.is_string()) {
        std::string s = v.get<std::string>();
        if (s.find_first_of(",\"\n") == std::string::npos) return s;
        std::string q = "\"";
        for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
        return q + "\"";
    }
    return v.dump();
}

std::string markdownCell(const nlohmann::json& v) {
    if (v.is_null()) return "–";
    if (v.is_string()) {  // a '|' would end the cell
        std::string s;
        for (char c : v.get<std::string>()) s += c == '|' ? std::string("\\|") : std::string(1, c);
        return s;
    }
    if (v.is_number_float()) {
        const double d = v.get<double>();
        if (!std::isfinite(d)) return "∞";
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.4g", d);
        return buf;
    }
    return v.dump();
}

// JSON has no infinity: a non-finite number is written as null (not measured / not reached).
nlohmann::json finiteOrNull(double d) { return std::isfinite(d) ? nlohmann::json(d) : nlohmann::json(); }

nlohmann::json numbers(const std::vector<double>& v) {
    nlohmann::json a = nlohmann::json::array();
    for (double d : v) a.push_back(finiteOrNull(d));
    return a;
}

}  // namespace

ExperimentOutput::ExperimentOutput(const std::string& name, const ExperimentOptions& options)
    : name_(name), options_(options), started_(isoNowUtc()), start_(std::chrono::steady_clock::now()) {
    if (options_.outDir.empty()) options_.outDir = "experiments/" + name;
    if (options_.refDir.empty()) options_.refDir = (fs::path(options_.outDir).parent_path() / "refs").string();
    if (options_.refDir.empty() || fs::path(options_.outDir).parent_path().empty()) options_.refDir = "refs";
    std::error_code ec;
    fs::create_directories(fs::path(options_.outDir) / "images", ec);
    const std::string probe = path(".write_probe");
    if (ec || !std::ofstream(probe)) throw std::invalid_argument("--out '" + options_.outDir + "': cannot write there");
    fs::remove(probe, ec);
    doc_ = {{"schema", 1},
            {"name", name},
            {"title", ""},
            {"thesis", ""},
            {"quick", options_.quick},
            {"device", options_.device},
            {"seed", options_.seed},
            {"repeats", repeatsOf(options_)},
            {"threads", options_.threads > 0 ? options_.threads : int(std::thread::hardware_concurrency())},
            {"settings", nlohmann::json::object()},
            {"tables", nlohmann::json::array()},
            {"figures", nlohmann::json::array()},
            {"images", nlohmann::json::array()},
            {"references", nlohmann::json::array()},
            {"claims", nlohmann::json::array()},
            {"notes", nlohmann::json::array()}};
}

void ExperimentOutput::describe(const std::string& title, const std::string& thesisRef, const std::string& command) {
    doc_["title"] = title;
    doc_["thesis"] = thesisRef;
    doc_["provenance"]["command"] = command;
}

std::string ExperimentOutput::path(const std::string& relative) const {
    return (fs::path(options_.outDir) / relative).string();
}

void ExperimentOutput::setting(const std::string& key, nlohmann::json value) { doc_["settings"][key] = value; }

void ExperimentOutput::table(const ExperimentTable& t) {
    std::ostringstream csv, md;
    for (size_t c = 0; c < t.columns.size(); ++c) csv << (c ? "," : "") << csvCell(t.columns[c]);
    csv << "\n";
    md << "### " << t.title << "\n\n|";
    for (const std::string& c : t.columns) md << " " << c << " |";
    md << "\n|";
    for (size_t c = 0; c < t.columns.size(); ++c) md << (c ? " ---: |" : " --- |");
    md << "\n";
    nlohmann::json rows = nlohmann::json::array();
    for (const auto& row : t.rows) {
        if (row.size() != t.columns.size())
            throw std::logic_error(t.id + ": a row has " + std::to_string(row.size()) + " cells for " +
                                   std::to_string(t.columns.size()) + " columns");
        nlohmann::json jr = nlohmann::json::array();
        md << "|";
        for (size_t c = 0; c < row.size(); ++c) {
            const nlohmann::json& v = row[c];
            const bool bad = v.is_number_float() && !std::isfinite(v.get<double>());
            jr.push_back(bad ? nlohmann::json() : v);
            csv << (c ? "," : "") << csvCell(bad ? nlohmann::json() : v);
            md << " " << markdownCell(v) << " |";
        }
        csv << "\n";
        md << "\n";
        rows.push_back(jr);
    }
    if (!t.note.empty()) md << "\n" << t.note << "\n";
    writeFileAtomically(path(t.id + ".csv"), csv.str());
    writeFileAtomically(path(t.id + ".md"), md.str());
    doc_["tables"].push_back({{"id", t.id},
                              {"title", t.title},
                              {"csv", t.id + ".csv"},
                              {"markdown", t.id + ".md"},
                              {"columns", t.columns},
                              {"rows", rows},
                              {"note", t.note}});
}

void ExperimentOutput::figure(const ExperimentFigure& f) {
    // Long form: one line per point, so series of different lengths share one file.
    std::ostringstream csv;
    csv << "series," << csvCell(f.xLabel) << "," << csvCell(f.yLabel) << ",y_low,y_high\n";
    nlohmann::json series = nlohmann::json::array();
    for (const FigureSeries& s : f.series) {
        for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
            csv << csvCell(s.label) << "," << s.x[i] << "," << s.y[i] << ",";
            if (i < s.yLow.size()) csv << s.yLow[i];
            csv << ",";
            if (i < s.yHigh.size()) csv << s.yHigh[i];
            csv << "\n";
        }
        series.push_back({{"label", s.label},
                          {"x", numbers(s.x)},
                          {"y", numbers(s.y)},
                          {"y_low", numbers(s.yLow)},
                          {"y_high", numbers(s.yHigh)}});
    }
    writeFileAtomically(path(f.id + ".csv"), csv.str());
    writeFileAtomically(path(f.id + ".svg"), svgPlot(f));
    doc_["figures"].push_back({{"id", f.id},
                               {"title", f.title},
                               {"csv", f.id + ".csv"},
                               {"svg", f.id + ".svg"},
                               {"x_label", f.xLabel},
                               {"y_label", f.yLabel},
                               {"log_x", f.logX},
                               {"log_y", f.logY},
                               {"series", series}});
}

void ExperimentOutput::image(const ExperimentImage& meta, const Image& img) {
    const std::string exr = "images/" + meta.id + ".exr", png = "images/" + meta.id + ".png";
    saveImage(img, path(exr));
    saveImage(img, path(png));
    doc_["images"].push_back({{"id", meta.id},
                              {"label", meta.label},
                              {"png", png},
                              {"exr", exr},
                              {"scene", meta.scene},
                              {"algorithm", meta.algorithm},
                              {"group", meta.group},
                              {"reference", meta.referenceId}});
}

void ExperimentOutput::reference(const std::string& scene, const std::string& imageId, const ReferenceInfo& info) {
    // Paths relative to the folder where the reference lies inside it, else as given.
    auto rel = [&](const std::string& p) {
        if (p.empty()) return p;
        std::error_code ec;
        const fs::path r = fs::relative(p, options_.outDir, ec);
        return ec || r.empty() ? p : r.string();
    };
    doc_["references"].push_back({{"scene", scene},
                                  {"image", imageId},
                                  {"exr", rel(info.exr)},
                                  {"variance_exr", rel(info.varianceExr)},
                                  {"algorithm", info.algorithm},
                                  {"seconds", info.seconds},
                                  {"noise_floor_rmse", finiteOrNull(info.noiseFloorRmse)},
                                  {"noise_floor_absolute_rmse", finiteOrNull(info.noiseFloorAbsoluteRmse)},
                                  {"batches", info.batches}});
}

void ExperimentOutput::claim(const std::string& text, bool holds, const std::string& detail) {
    doc_["claims"].push_back({{"text", text}, {"holds", holds}, {"detail", detail}});
    std::printf("claim %s: %s (%s)\n", holds ? "holds" : "DOES NOT HOLD", text.c_str(), detail.c_str());
}

void ExperimentOutput::note(const std::string& text) { doc_["notes"].push_back(text); }

void ExperimentOutput::finish() {
    nlohmann::json& p = doc_["provenance"];
    const nlohmann::json c = commitOf();
    p["commit"] = c["commit"];
    p["dirty"] = c["dirty"];
    p["raylab_version"] = raylab::version();
    if (!p.contains("command")) p["command"] = "raylab experiment " + name_;
    p["machine"] = machine();
    p["started"] = started_;
    p["wall_seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    writeFileAtomically(path("experiment.json"), doc_.dump(2) + "\n");
}

}  // namespace rl
