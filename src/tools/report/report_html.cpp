#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>

#include "core/atomic_file.h"
#include "tools/experiment/experiment.h"
#include "tools/experiment/svg_plot.h"
#include "tools/report/report.h"
#include "tools/report/report_css.h"
#include "tools/report/report_images.h"

namespace rl {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct Folder {
    fs::path dir, jsonPath;
    json doc;
    std::string key;  // its subfolder of <stem>_files
};

std::string esc(const std::string& s) {
    std::string o;
    for (char c : s)
        o += c == '<' ? "&lt;" : c == '>' ? "&gt;" : c == '&' ? "&amp;" : c == '"' ? "&quot;" : std::string(1, c);
    return o;
}

// A path relative to the page, as a URL (each byte outside the unreserved set percent-encoded).
std::string href(const fs::path& target, const fs::path& pageDir) {
    const std::string rel = fs::relative(fs::absolute(target), pageDir).generic_string();
    std::string o;
    for (unsigned char c : rel) {
        if (std::isalnum(c) || std::strchr("-._~/", c)) {
            o += char(c);
        } else {
            char b[4];
            std::snprintf(b, sizeof b, "%%%02X", c);
            o += b;
        }
    }
    return o;
}

std::string cell(const json& v) {
    if (v.is_null()) return "<td class=\"na\">&mdash;</td>";
    if (v.is_number()) {
        char b[32];
        std::snprintf(b, sizeof b, "%.4g", v.get<double>());
        return std::string("<td class=\"num\">") + b + "</td>";
    }
    if (v.is_boolean()) return v.get<bool>() ? "<td>yes</td>" : "<td>no</td>";
    return "<td>" + esc(v.is_string() ? v.get<std::string>() : v.dump()) + "</td>";
}

std::string text(const json& j, const char* field) {
    return j.contains(field) && j[field].is_string() ? j[field].get<std::string>() : "";
}

Folder load(const std::string& dirName) {
    Folder f;
    f.dir = fs::absolute(dirName);
    f.jsonPath = f.dir / "experiment.json";
    if (!fs::is_directory(f.dir)) throw std::runtime_error(dirName + ": not a folder");
    std::ifstream in(f.jsonPath);
    if (!in)
        throw std::runtime_error(f.jsonPath.string() +
                                 ": missing (not an experiment folder; `raylab experiment NAME --out DIR` writes one)");
    try {
        f.doc = json::parse(in);
    } catch (const json::exception& e) {
        throw std::runtime_error(f.jsonPath.string() + ": not valid JSON (" + e.what() + ")");
    }
    if (!f.doc.is_object() || !f.doc.contains("name") || !f.doc["name"].is_string())
        throw std::runtime_error(f.jsonPath.string() + ": no \"name\" (not an experiment.json)");
    for (const char* list : {"tables", "figures", "images", "references", "claims", "notes"})
        if (f.doc.contains(list) && !f.doc[list].is_array())
            throw std::runtime_error(f.jsonPath.string() + ": \"" + list + "\" is not a list");
    for (const json& im : f.doc.value("images", json::array()))
        for (const char* field : {"png", "exr"})
            if (!fs::exists(f.dir / text(im, field)) || text(im, field).empty())
                throw std::runtime_error(f.jsonPath.string() + ": image '" + text(im, "id") + "': its " + field +
                                         " file " + (f.dir / text(im, field)).string() + " is missing");
    return f;
}

// The EXR of an image id: one of the experiment's images, else one of its references.
fs::path exrOf(const Folder& f, const std::string& id) {
    for (const json& im : f.doc.value("images", json::array()))
        if (text(im, "id") == id) return f.dir / text(im, "exr");
    for (const json& r : f.doc.value("references", json::array()))
        if (text(r, "image") == id && !text(r, "exr").empty()) {
            const fs::path p = f.dir / text(r, "exr");
            if (!fs::exists(p))
                throw std::runtime_error(f.jsonPath.string() + ": reference " + p.string() + " is missing");
            return p;
        }
    throw std::runtime_error(f.jsonPath.string() + ": reference image '" + id +
                             "' is neither an image nor a reference");
}

void provenance(std::ostream& o, const json& d) {
    const json p = d.value("provenance", json::object()), m = p.value("machine", json::object());
    auto row = [&](const std::string& k, const std::string& v) {
        if (!v.empty()) o << "<tr><th>" << esc(k) << "</th><td>" << esc(v) << "</td></tr>\n";
    };
    auto str = [](const json& j, const char* k) {
        if (!j.contains(k) || j[k].is_null()) return std::string();
        if (j[k].is_number_float()) {
            char b[32];
            std::snprintf(b, sizeof b, "%.4g", j[k].get<double>());
            return std::string(b);
        }
        return j[k].is_string() ? j[k].get<std::string>() : j[k].dump();
    };
    o << "<table class=\"kv\">\n";
    row("command", str(p, "command"));
    row("commit", str(p, "commit") + (p.value("dirty", false) ? " (with uncommitted changes)" : ""));
    row("raylab", str(p, "raylab_version"));
    row("machine", str(m, "cpu") + ", " + str(m, "cores") + " cores, " + str(m, "memory_gib") + " GiB, " +
                       str(m, "os") + (str(m, "gpu").empty() || str(m, "gpu") == "\"\"" ? "" : ", " + str(m, "gpu")));
    row("run", std::string(d.value("quick", false) ? "--quick" : "full settings") + ", device " + str(d, "device") +
                   ", seed " + str(d, "seed") + ", " + str(d, "repeats") + " repeat(s), " + str(d, "threads") +
                   " threads");
    row("started", str(p, "started") + (p.contains("wall_seconds") ? ", " + str(p, "wall_seconds") + " s wall" : ""));
    const json settings = d.value("settings", json::object());
    for (const auto& [k, v] : settings.items()) row(k, v.is_string() ? v.get<std::string>() : v.dump());
    o << "</table>\n";
}

void tables(std::ostream& o, const json& d) {
    for (const json& t : d.value("tables", json::array())) {
        o << "<h3>" << esc(text(t, "title").empty() ? text(t, "id") : text(t, "title"))
          << "</h3>\n<table class=\"data\"><tr>";
        std::vector<bool> thesis;
        for (const json& c : t.value("columns", json::array())) {
            const std::string name = c.is_string() ? c.get<std::string>() : c.dump();
            thesis.push_back(name.find("thesis") != std::string::npos);
            o << "<th" << (thesis.back() ? " class=\"thesis\"" : "") << ">" << esc(name) << "</th>";
        }
        o << "</tr>\n";
        for (const json& r : t.value("rows", json::array())) {
            o << "<tr>";
            size_t i = 0;
            for (const json& v : r) {
                std::string c = cell(v);
                if (i < thesis.size() && thesis[i]) c.insert(3, " data-thesis");
                o << c;
                ++i;
            }
            o << "</tr>\n";
        }
        o << "</table>\n";
        if (!text(t, "note").empty()) o << "<p class=\"note\">" << esc(text(t, "note")) << "</p>\n";
    }
}

void figures(std::ostream& o, const Folder& f, const fs::path& out, const fs::path& pageDir) {
    for (const json& fj : f.doc.value("figures", json::array())) {
        ExperimentFigure fig;
        fig.id = text(fj, "id");
        fig.title = text(fj, "title");
        fig.xLabel = text(fj, "x_label");
        fig.yLabel = text(fj, "y_label");
        fig.logX = fj.value("log_x", false);
        fig.logY = fj.value("log_y", false);
        auto numbers = [](const json& s, const char* k) {
            std::vector<double> v;
            for (const json& x : s.value(k, json::array())) v.push_back(x.is_number() ? x.get<double>() : NAN);
            return v;
        };
        for (const json& s : fj.value("series", json::array()))
            fig.series.push_back(
                {text(s, "label"), numbers(s, "x"), numbers(s, "y"), numbers(s, "y_low"), numbers(s, "y_high")});
        const fs::path svg = out / (fig.id + ".svg");
        writeFileAtomically(svg.string(), svgPlot(fig, 720, 440));
        o << "<figure class=\"plot\"><img class=\"plot\" src=\"" << href(svg, pageDir) << "\" alt=\"" << esc(fig.title)
          << "\" width=\"720\" height=\"440\"><figcaption>" << esc(fig.title);
        if (fs::exists(f.dir / text(fj, "csv")) && !text(fj, "csv").empty())
            o << " &middot; <a href=\"" << href(f.dir / text(fj, "csv"), pageDir) << "\">CSV</a>";
        o << "</figcaption></figure>\n";
    }
}

// One group's images side by side, their differences against the reference and the zoomed crops.
void imageGroup(std::ostream& o, const Folder& f, const std::vector<json>& group, const std::string& name,
                const fs::path& out, const fs::path& pageDir) {
    o << "<h3>" << esc(name.empty() ? "Images" : name) << "</h3>\n<div class=\"row\">\n";
    for (const json& im : group)
        o << "<figure><img src=\"" << href(f.dir / text(im, "png"), pageDir) << "\" alt=\"" << esc(text(im, "label"))
          << "\"><figcaption><b>" << esc(text(im, "label").empty() ? text(im, "id") : text(im, "label")) << "</b> "
          << esc(text(im, "algorithm")) << "</figcaption></figure>\n";
    o << "</div>\n";

    std::map<std::string, Image> exr;  // by image id
    std::vector<std::vector<float>> diffs;
    std::vector<const json*> compared;
    for (const json& im : group) {
        exr[text(im, "id")] = loadImage((f.dir / text(im, "exr")).string());
        if (text(im, "reference").empty()) continue;
        const std::string refId = text(im, "reference");
        if (!exr.count(refId)) exr[refId] = loadImage(exrOf(f, refId).string());
        diffs.push_back(relativeDifference(exr[text(im, "id")], exr[refId],
                                           f.jsonPath.string() + ": image '" + text(im, "id") + "'"));
        compared.push_back(&im);
    }
    const Image& first = exr[text(group.front(), "id")];
    if (!diffs.empty()) {
        const double scale = falseColourScale(diffs);
        o << "<div class=\"row\">\n";
        size_t shown = 0;
        for (size_t i = 0; i < diffs.size(); ++i) {
            for (; &group[shown] != compared[i]; ++shown) o << "<figure class=\"blank\"></figure>\n";
            ++shown;
            const fs::path png = out / (text(*compared[i], "id") + ".diff.png");
            saveImage(falseColour(diffs[i], first.width, first.height, scale), png.string());
            o << "<figure><img class=\"diff\" src=\"" << href(png, pageDir)
              << "\" alt=\"relative difference\"><figcaption>" << esc(text(*compared[i], "label")) << " vs "
              << esc(text(*compared[i], "reference")) << "</figcaption></figure>\n";
        }
        const fs::path barPng = out / (text(group.front(), "id") + ".colourbar.png");
        saveImage(colourBar(256, 14), barPng.string());
        char s[32];
        std::snprintf(s, sizeof s, "%g", scale);
        o << "</div>\n<div class=\"bar\"><span>0</span><img src=\"" << href(barPng, pageDir)
          << "\" alt=\"colour scale\" width=\"256\" height=\"14\"><span>&ge; " << s
          << "</span> relative difference |render &minus; reference| / (reference + 0.01)</div>\n";

        std::vector<float> sum(diffs[0].size(), 0.f);
        for (const auto& d : diffs)
            for (size_t p = 0; p < d.size(); ++p) sum[p] += d[p];
        const std::vector<Crop> crops = chooseCrops(sum, first.width, first.height);
        const int zoom = std::max(1, 128 / std::max(1, crops.empty() ? 1 : crops[0].size));
        std::vector<std::string> ids;
        for (const json& im : group) ids.push_back(text(im, "id"));
        for (const json* c : compared)
            if (std::find(ids.begin(), ids.end(), text(*c, "reference")) == ids.end())
                ids.push_back(text(*c, "reference"));
        for (size_t k = 0; k < crops.size(); ++k) {
            const Crop& c = crops[k];
            o << "<div class=\"crops\"><div class=\"why\">" << esc(c.why) << "<br>(" << c.x << ", " << c.y << "), "
              << c.size << "&times;" << c.size << " px</div>\n";
            for (const std::string& id : ids) {
                const fs::path png = out / (id + ".crop" + std::to_string(k) + ".png");
                saveImage(cropImage(exr[id], c, zoom), png.string());
                o << "<figure><img class=\"crop\" src=\"" << href(png, pageDir) << "\" alt=\"crop\"><figcaption>"
                  << esc(id) << "</figcaption></figure>\n";
            }
            o << "</div>\n";
        }
    }
}

void images(std::ostream& o, const Folder& f, const fs::path& out, const fs::path& pageDir) {
    std::vector<std::string> order;
    std::map<std::string, std::vector<json>> groups;
    for (const json& im : f.doc.value("images", json::array())) {
        const std::string g = text(im, "group");
        if (!groups.count(g)) order.push_back(g);
        groups[g].push_back(im);
    }
    if (!order.empty()) o << "<h3 class=\"section\">Images</h3>\n";
    for (const std::string& g : order) imageGroup(o, f, groups[g], g, out, pageDir);
}

void claimsAndReferences(std::ostream& o, const json& d) {
    const json claims = d.value("claims", json::array());
    if (!claims.empty()) {
        o << "<h3>Claims</h3>\n<ul class=\"claims\">\n";
        for (const json& c : claims) {
            const bool holds = c.value("holds", false);
            o << "<li class=\"" << (holds ? "pass" : "fail") << "\"><span class=\"badge\">"
              << (holds ? "holds" : "fails") << "</span> " << esc(text(c, "text")) << " <span class=\"detail\">"
              << esc(text(c, "detail")) << "</span></li>\n";
        }
        o << "</ul>\n";
    }
    const json refs = d.value("references", json::array());
    if (!refs.empty()) {
        o << "<h3>References</h3>\n<table class=\"data\"><tr><th>scene</th><th>image</th><th>algorithm</th>"
             "<th>seconds</th><th>noise floor (relative RMSE)</th></tr>\n";
        for (const json& r : refs)
            o << "<tr>" << cell(r.value("scene", json())) << cell(r.value("image", json()))
              << cell(r.value("algorithm", json())) << cell(r.value("seconds", json()))
              << cell(r.value("noise_floor_rmse", json())) << "</tr>\n";
        o << "</table>\n<p class=\"note\">An RMSE against a reference cannot fall below the reference's own noise "
             "floor, estimated from the spread of its independent batches.</p>\n";
    }
    for (const json& n : d.value("notes", json::array()))
        o << "<p class=\"note\">" << esc(n.is_string() ? n.get<std::string>() : n.dump()) << "</p>\n";
}

}  // namespace

void buildReport(const std::vector<std::string>& experimentDirs, const std::string& htmlPath) {
    if (experimentDirs.empty()) throw std::invalid_argument("report: give at least one experiment folder");
    std::vector<Folder> folders;
    std::set<std::string> keys;
    for (const std::string& d : experimentDirs) {
        folders.push_back(load(d));
        std::string key = folders.back().doc["name"].get<std::string>();
        for (int n = 2; keys.count(key); ++n)
            key = folders.back().doc["name"].get<std::string>() + "-" + std::to_string(n);
        keys.insert(key);
        folders.back().key = key;
    }
    const fs::path page = fs::absolute(htmlPath), pageDir = page.parent_path();
    const fs::path files = pageDir / (page.stem().string() + "_files");
    std::ostringstream o;
    o << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>raylab report</title>\n<style>"
      << kReportCss << "</style></head>\n<body>\n<header><h1>raylab experiments</h1>\n<nav>";
    for (const Folder& f : folders)
        o << "<a href=\"#" << esc(f.key) << "\">" << esc(f.doc["name"].get<std::string>()) << "</a> ";
    o << "</nav></header>\n<main>\n";
    for (const Folder& f : folders) {
        const fs::path out = files / f.key;
        fs::create_directories(out);
        const json& d = f.doc;
        int held = 0, claims = 0;
        for (const json& c : d.value("claims", json::array())) held += c.value("holds", false), ++claims;
        o << "<section id=\"" << esc(f.key) << "\"><h2>" << esc(d["name"].get<std::string>()) << " <small>"
          << esc(text(d, "title")) << "</small></h2>\n<p class=\"thesis\">" << esc(text(d, "thesis"));
        if (claims) o << " &middot; claims: " << held << " of " << claims << " hold";
        o << "</p>\n";
        provenance(o, d);
        claimsAndReferences(o, d);
        tables(o, d);
        figures(o, f, out, pageDir);
        images(o, f, out, pageDir);
        o << "</section>\n";
    }
    // The page checks itself once loaded (the browser test reads these attributes): images decoded, script errors.
    o << "</main>\n<pre id=\"errors\"></pre>\n<script>\n"
         "window.onerror = function (m) { document.getElementById('errors').textContent += m + '\\n'; };\n"
         "window.addEventListener('load', function () {\n"
         "  var all = document.images, ok = 0;\n"
         "  for (var i = 0; i < all.length; ++i) if (all[i].complete && all[i].naturalWidth > 0) ++ok;\n"
         "  document.body.setAttribute('data-images', all.length);\n"
         "  document.body.setAttribute('data-images-decoded', ok);\n"
         "});\n</script>\n</body></html>\n";
    writeFileAtomically(page.string(), o.str());
}

}  // namespace rl
