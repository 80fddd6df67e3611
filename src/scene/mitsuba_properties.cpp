// The Mitsuba XML document: line numbers from byte offsets, <default> parameters and $name substitution,
// ids and <ref>s, and the typed values of properties.
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include "core/log.h"
#include "scene/mitsuba_internal.h"

namespace rl::mitsuba {

std::string lower(std::string s) {
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

Node Document::open() {
    std::ifstream in(path_, std::ios::binary);
    if (!in) throw SceneError(path_ + ": cannot open Mitsuba XML file");
    std::stringstream ss;
    ss << in.rdbuf();
    text_ = ss.str();
    for (size_t i = 0; i < text_.size(); ++i)
        if (text_[i] == '\n') newlines_.push_back(i);
    dir_ = fs::path(path_).parent_path();
    pugi::xml_parse_result r = doc_.load_buffer(text_.data(), text_.size());
    if (!r) throw SceneError(path_ + ":" + std::to_string(lineAt(r.offset)) + ": XML error: " + r.description());
    Node root = doc_.child("scene");
    if (!root) throw SceneError(path_ + ": no <scene> root element");
    checkNesting(root);
    return root;
}

// The loader walks elements recursively ($name substitution, ids, nested BSDFs and shapes), so a nesting deep
// enough to exhaust the stack is refused first, by an iterative walk. Real scenes nest about ten levels.
void Document::checkNesting(Node root) const {
    constexpr int kMaxDepth = 100;
    std::vector<std::pair<Node, int>> stack{{root, 1}};
    while (!stack.empty()) {
        auto [n, depth] = stack.back();
        stack.pop_back();
        if (depth > kMaxDepth) fail(n, "elements nested more than " + std::to_string(kMaxDepth) + " levels deep");
        for (Node c : n.children())
            if (c.type() == pugi::node_element) stack.push_back({c, depth + 1});
    }
}

void Document::prepare(Node root) {
    std::map<std::string, std::string> defaults;
    for (Node d : root.children("default")) defaults.emplace(d.attribute("name").value(), d.attribute("value").value());
    for (auto& [k, v] : defaults) params_.emplace(k, v);  // caller's defines win
    substitute(root);
    collectIds(root);
}

// ---- diagnostics
int Document::lineAt(ptrdiff_t offset) const {
    return int(std::lower_bound(newlines_.begin(), newlines_.end(), size_t(std::max<ptrdiff_t>(offset, 0))) -
               newlines_.begin()) +
           1;
}

// Messages quote attribute values, which may be megabytes long: they are clipped, not echoed whole.
static std::string clipped(const std::string& msg) {
    constexpr size_t kMax = 400;
    if (msg.size() <= kMax) return msg;
    return msg.substr(0, kMax) + "... (" + std::to_string(msg.size() - kMax) + " more characters)";
}

void Document::fail(Node n, const std::string& msg) const { throw SceneError(where(n) + ": " + clipped(msg)); }

void Document::warnAt(Node n, const std::string& msg) const { rl::warn(where(n) + ": " + clipped(msg)); }

std::string Document::typeOf(Node n) {
    std::string t = n.attribute("type").value();
    return t.empty() ? "" : "'" + t + "'";
}

// ---- $parameters and ids
void Document::substitute(Node n) {
    for (Node c : n.children()) {
        if (c.type() != pugi::node_element || std::string(c.name()) == "default") continue;
        for (pugi::xml_attribute a : c.attributes()) {
            std::string v = a.value();
            if (v.find('$') == std::string::npos) continue;
            std::string out;
            for (size_t i = 0; i < v.size();) {
                size_t j = i + 1;
                while (v[i] == '$' && j < v.size() && (std::isalnum(static_cast<unsigned char>(v[j])) || v[j] == '_'))
                    ++j;
                if (v[i] != '$' || j == i + 1) {
                    out += v[i++];
                    continue;
                }
                std::string name = v.substr(i + 1, j - i - 1);
                auto it = params_.find(name);
                if (it == params_.end()) fail(c, "undefined parameter '$" + name + "' (no <default> and not given)");
                out += it->second;
                i = j;
            }
            a.set_value(out.c_str());
        }
        substitute(c);
    }
}

void Document::collectIds(Node n) {
    for (Node c : n.children()) {
        if (c.type() != pugi::node_element) continue;
        std::string id = c.attribute("id").value();
        if (!id.empty() && std::string(c.name()) != "ref") {
            if (ids_.count(id)) fail(c, "duplicate id '" + id + "'");
            ids_[id] = c;
        }
        collectIds(c);
    }
}

Node Document::resolve(Node n) const {
    if (std::string(n.name()) != "ref") return n;
    std::string id = n.attribute("id").value();
    auto it = ids_.find(id);
    if (it == ids_.end()) fail(n, "reference to unknown id '" + id + "'");
    return it->second;
}

// ---- values
float Document::parseNumber(Node n, std::string s, const std::string& what) const {
    size_t b = s.find_first_not_of(" \t\r\n"), e = s.find_last_not_of(" \t\r\n");
    s = b == std::string::npos ? "" : s.substr(b, e - b + 1);
    const char* p = s.c_str() + (s.size() > 1 && s[0] == '+' ? 1 : 0);
    float v = 0.f;
    auto r = std::from_chars(p, s.c_str() + s.size(), v);
    if (s.empty() || r.ec != std::errc() || r.ptr != s.c_str() + s.size() || !std::isfinite(v))
        fail(n, "expected a number for " + what + ", got '" + s + "'");
    return v;
}

std::vector<float> Document::parseList(Node n, const std::string& s, const std::string& what) const {
    std::vector<float> out;
    std::string tok;
    for (size_t i = 0; i <= s.size(); ++i) {
        if (i == s.size() || s[i] == ',' || std::isspace(static_cast<unsigned char>(s[i]))) {
            if (!tok.empty()) out.push_back(parseNumber(n, tok, what));
            tok.clear();
        } else {
            tok += s[i];
        }
    }
    return out;
}

Vec3 Document::parseVec3(Node n, const std::string& s, const std::string& what) const {
    std::vector<float> v = parseList(n, s, what);
    if (v.size() != 3) fail(n, "expected 3 numbers for " + what + ", got '" + s + "'");
    return {v[0], v[1], v[2]};
}

Node Document::prop(Node n, const char* name) {
    for (Node c : n.children())
        if (c.type() == pugi::node_element && std::string(c.attribute("name").value()) == name) return c;
    return Node();
}

float Document::getFloat(Node n, const char* name, float def) const {
    Node p = prop(n, name);
    if (!p) return def;
    std::string tag = p.name();
    if (tag != "float" && tag != "integer") {
        warnAt(p, std::string("'") + name + "' as <" + tag + "> is not supported, using " + std::to_string(def));
        return def;
    }
    return parseNumber(p, p.attribute("value").value(), std::string("'") + name + "'");
}

int Document::getInt(Node n, const char* name, int def) const {
    Node p = prop(n, name);
    if (!p) return def;
    std::string s = p.attribute("value").value();
    int v = 0;
    auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size())
        fail(p, std::string("expected an integer for '") + name + "', got '" + s + "'");
    return v;
}

bool Document::getBool(Node n, const char* name, bool def) const {
    Node p = prop(n, name);
    if (!p) return def;
    std::string s = lower(p.attribute("value").value());
    if (s == "true" || s == "1") return true;
    if (s == "false" || s == "0") return false;
    fail(p, std::string("expected true or false for '") + name + "', got '" + s + "'");
}

std::string Document::getString(Node n, const char* name, const std::string& def) const {
    Node p = prop(n, name);
    return p ? std::string(p.attribute("value").value()) : def;
}

Vec3 Document::pointValue(Node p) const {
    if (p.attribute("value")) return parseVec3(p, p.attribute("value").value(), "a point");
    Vec3 v(0.f);
    const char* axes[3] = {"x", "y", "z"};
    for (int i = 0; i < 3; ++i)
        if (p.attribute(axes[i])) v[i] = parseNumber(p, p.attribute(axes[i]).value(), axes[i]);
    return v;
}

std::optional<Vec3> Document::getPoint(Node n, const char* name) const {
    Node p = prop(n, name);
    if (!p) return std::nullopt;
    return pointValue(p);
}

Vec3 Document::colorValue(Node p) const {
    std::string tag = p.name(), value = p.attribute("value").value();
    if (tag == "float") return Vec3(parseNumber(p, value, "a float"));
    if (tag == "spectrum") {
        if (p.attribute("filename")) {
            warnAt(p, "spectrum files are not supported, using 1");
            return Vec3(1.f);
        }
        if (value.find(':') == std::string::npos) return Vec3(parseNumber(p, value, "a spectrum"));
        std::vector<float> v;
        std::string s = value;
        std::replace(s.begin(), s.end(), ':', ' ');
        v = parseList(p, s, "a spectrum");
        if (v.size() < 2 || v.size() % 2) fail(p, "malformed spectrum '" + value + "'");
        float sum = 0.f, lo = v[1], hi = v[1];
        for (size_t i = 1; i < v.size(); i += 2) sum += v[i], lo = std::min(lo, v[i]), hi = std::max(hi, v[i]);
        float mean = sum / float(v.size() / 2);
        if (hi > lo) warnAt(p, "non-uniform spectrum approximated by its mean " + std::to_string(mean));
        return Vec3(mean);
    }
    if (tag == "rgb") {
        std::vector<float> v = parseList(p, value, "an rgb value");
        if (v.size() == 1) return Vec3(v[0]);
        if (v.size() != 3) fail(p, "expected 1 or 3 numbers in rgb value '" + value + "'");
        return {v[0], v[1], v[2]};
    }
    fail(p, "expected a colour (rgb, spectrum or float), got <" + tag + ">");
}

Vec3 Document::getColor(Node n, const char* name, Vec3 def) const {
    Node p = prop(n, name);
    if (p && std::string(resolve(p).name()) == "texture") {
        warnAt(p, std::string("textured '") + name + "' is not supported, using a constant");
        return def;
    }
    return p ? colorValue(p) : def;
}

std::string Document::resolveFile(Node n, const std::string& file, const char* what) const {
    if (file.empty()) fail(n, std::string(what) + " without a filename");
    fs::path p = fs::path(file).is_absolute() ? fs::path(file) : dir_ / file;
    std::string s = p.lexically_normal().string();
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) fail(n, std::string("cannot find ") + what + " '" + s + "'");
    return s;
}

}  // namespace rl::mitsuba
