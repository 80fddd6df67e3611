#include "scene/ply_reader.h"

#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

namespace rl {
namespace {

enum class PType { I8, U8, I16, U16, I32, U32, F32, F64, Invalid };

PType parseType(const std::string& s) {
    if (s == "char" || s == "int8") return PType::I8;
    if (s == "uchar" || s == "uint8") return PType::U8;
    if (s == "short" || s == "int16") return PType::I16;
    if (s == "ushort" || s == "uint16") return PType::U16;
    if (s == "int" || s == "int32") return PType::I32;
    if (s == "uint" || s == "uint32") return PType::U32;
    if (s == "float" || s == "float32") return PType::F32;
    if (s == "double" || s == "float64") return PType::F64;
    return PType::Invalid;
}

size_t typeSize(PType t) {
    switch (t) {
        case PType::I8:
        case PType::U8:
            return 1;
        case PType::I16:
        case PType::U16:
            return 2;
        case PType::I32:
        case PType::U32:
        case PType::F32:
            return 4;
        case PType::F64:
            return 8;
        default:
            return 0;
    }
}

struct Property {
    std::string name;
    PType type = PType::Invalid;
    bool list = false;
    PType countType = PType::Invalid;
};

struct Element {
    std::string name;
    size_t count = 0;
    std::vector<Property> props;
};

enum class Format { Ascii, BinaryLE, BinaryBE };

class PlyParser {
 public:
    explicit PlyParser(const std::string& path) : path_(path) {}

    Mesh parse() {
        std::ifstream in(path_, std::ios::binary);
        if (!in) throw SceneError(path_ + ": cannot open PLY file");
        std::stringstream ss;
        ss << in.rdbuf();
        data_ = ss.str();
        parseHeader();
        Mesh mesh;
        for (const Element& e : elements_) {
            context_ = e.name;
            if (e.name == "vertex")
                readVertices(e, mesh);
            else if (e.name == "face")
                readFaces(e, mesh);
            else
                skipElement(e);
        }
        if (!sawVertex_) fail("no 'vertex' element");
        mesh.triangleMaterial.assign(mesh.numTriangles(), 0);
        return mesh;
    }

 private:
    [[noreturn]] void fail(const std::string& msg) const {
        std::string where = path_;
        if ((inHeader_ || format_ == Format::Ascii) && line_ > 0) where += ":" + std::to_string(line_);
        throw SceneError(where + ": " + msg);
    }

    void parseHeader() {
        size_t p = 0;
        int lineNo = 0;
        bool gotFormat = false;
        for (;;) {
            if (p >= data_.size()) fail("truncated header (no end_header)");
            size_t e = data_.find('\n', p);
            if (e == std::string::npos) fail("truncated header (no end_header)");
            std::string text = data_.substr(p, e - p);
            if (!text.empty() && text.back() == '\r') text.pop_back();
            p = e + 1;
            line_ = ++lineNo;
            std::istringstream ls(text);
            std::string kw;
            ls >> kw;
            if (lineNo == 1) {
                if (kw != "ply") fail("not a PLY file (missing 'ply' magic)");
                continue;
            }
            if (kw.empty() || kw == "comment" || kw == "obj_info") continue;
            if (kw == "format") {
                std::string f, version;
                ls >> f >> version;
                if (f == "ascii")
                    format_ = Format::Ascii;
                else if (f == "binary_little_endian")
                    format_ = Format::BinaryLE;
                else if (f == "binary_big_endian")
                    format_ = Format::BinaryBE;
                else
                    fail("unsupported PLY format '" + f + "'");
                gotFormat = true;
            } else if (kw == "element") {
                Element el;
                long long count = -1;
                ls >> el.name >> count;
                if (el.name.empty() || count < 0) fail("malformed element line");
                el.count = size_t(count);
                elements_.push_back(el);
            } else if (kw == "property") {
                if (elements_.empty()) fail("property before any element");
                Property prop;
                std::string t;
                ls >> t;
                if (t == "list") {
                    std::string ct, it;
                    ls >> ct >> it >> prop.name;
                    prop.list = true;
                    prop.countType = parseType(ct);
                    prop.type = parseType(it);
                    if (prop.countType == PType::Invalid || prop.type == PType::Invalid ||
                        prop.countType == PType::F32 || prop.countType == PType::F64)
                        fail("unsupported list property types '" + ct + " " + it + "'");
                } else {
                    prop.type = parseType(t);
                    ls >> prop.name;
                    if (prop.type == PType::Invalid) fail("unsupported property type '" + t + "'");
                }
                if (prop.name.empty()) fail("property without a name");
                elements_.back().props.push_back(prop);
            } else if (kw == "end_header") {
                break;
            } else {
                fail("unexpected header keyword '" + kw + "'");
            }
        }
        if (!gotFormat) fail("missing format line");
        pos_ = p;
        line_ = lineNo + 1;
        inHeader_ = false;
    }

    // Next scalar of type t, converted to double.
    double read(PType t) {
        if (format_ == Format::Ascii) return readAscii(t);
        size_t n = typeSize(t);
        if (pos_ + n > data_.size()) fail("truncated data in element '" + context_ + "'");
        unsigned char b[8];
        std::memcpy(b, data_.data() + pos_, n);
        pos_ += n;
        bool swap = (format_ == Format::BinaryLE) != (std::endian::native == std::endian::little);
        if (swap)
            for (size_t i = 0; i < n / 2; ++i) std::swap(b[i], b[n - 1 - i]);
        switch (t) {
            case PType::I8:
                return double(int8_t(b[0]));
            case PType::U8:
                return double(b[0]);
            case PType::I16: {
                int16_t v;
                std::memcpy(&v, b, 2);
                return v;
            }
            case PType::U16: {
                uint16_t v;
                std::memcpy(&v, b, 2);
                return v;
            }
            case PType::I32: {
                int32_t v;
                std::memcpy(&v, b, 4);
                return v;
            }
            case PType::U32: {
                uint32_t v;
                std::memcpy(&v, b, 4);
                return v;
            }
            case PType::F32: {
                float v;
                std::memcpy(&v, b, 4);
                return v;
            }
            case PType::F64: {
                double v;
                std::memcpy(&v, b, 8);
                return v;
            }
            default:
                fail("invalid property type");
        }
    }

    double readAscii(PType t) {
        while (pos_ < data_.size() && std::isspace(static_cast<unsigned char>(data_[pos_]))) {
            if (data_[pos_] == '\n') ++line_;
            ++pos_;
        }
        if (pos_ >= data_.size()) fail("truncated data in element '" + context_ + "'");
        const char* b = data_.data() + pos_;
        const char* e = b;
        const char* end = data_.data() + data_.size();
        while (e < end && !std::isspace(static_cast<unsigned char>(*e))) ++e;
        pos_ = size_t(e - data_.data());
        double v = 0.0;
        auto r = std::from_chars(b, e, v);
        if (r.ec != std::errc() || r.ptr != e) fail("invalid number '" + std::string(b, e) + "'");
        if (t != PType::F32 && t != PType::F64 && (!std::isfinite(v) || v != std::floor(v)))
            fail("expected an integer, got '" + std::string(b, e) + "'");
        return v;
    }

    size_t readCount(const Property& p) {
        double c = read(p.countType);
        if (c < 0 || c > 1e6) fail("invalid list length " + std::to_string(c));
        return size_t(c);
    }

    void skipElement(const Element& e) {
        if (e.props.empty()) return;  // entries without properties take no bytes (found by fuzz_ply: a huge count hung)
        checkDeclaredCount(e);
        for (size_t i = 0; i < e.count; ++i)
            for (const Property& p : e.props) {
                size_t n = p.list ? readCount(p) : 1;
                if (format_ != Format::Ascii) {
                    size_t bytes = n * typeSize(p.type);
                    if (pos_ + bytes > data_.size()) fail("truncated data in element '" + e.name + "'");
                    pos_ += bytes;
                } else {
                    for (size_t k = 0; k < n; ++k) read(p.type);
                }
            }
    }

    static int find(const Element& e, std::initializer_list<const char*> names) {
        for (const char* n : names)
            for (size_t i = 0; i < e.props.size(); ++i)
                if (!e.props[i].list && e.props[i].name == n) return int(i);
        return -1;
    }

    // A header may declare any count: before anything is allocated for element e, its entries must fit the
    // bytes left in the file (binary: the sizes of its scalars and list counts; ASCII: at least "0 " per scalar).
    void checkDeclaredCount(const Element& e) {
        size_t minBytes = 0;
        for (const Property& p : e.props)
            minBytes += format_ == Format::Ascii ? 2 : typeSize(p.list ? p.countType : p.type);
        const size_t left = data_.size() - std::min(pos_, data_.size());
        if (minBytes && e.count > left / minBytes)
            fail("element '" + e.name + "' declares " + std::to_string(e.count) + " entries of at least " +
                 std::to_string(minBytes) + " bytes, but only " + std::to_string(left) +
                 " bytes follow: a truncated file or a wrong header");
    }

    void readVertices(const Element& e, Mesh& mesh) {
        checkDeclaredCount(e);
        if (e.count > size_t(0xffffffffu)) fail("more vertices than 32-bit indices address");
        sawVertex_ = true;
        numVertices_ = e.count;
        int px = find(e, {"x"}), py = find(e, {"y"}), pz = find(e, {"z"});
        if (px < 0 || py < 0 || pz < 0) fail("vertex element lacks x, y or z");
        int nx = find(e, {"nx"}), ny = find(e, {"ny"}), nz = find(e, {"nz"});
        int pu = find(e, {"u", "s", "texture_u", "texture_s"});
        int pv = find(e, {"v", "t", "texture_v", "texture_t"});
        bool hasN = nx >= 0 && ny >= 0 && nz >= 0, hasUv = pu >= 0 && pv >= 0;
        mesh.positions.resize(e.count);
        if (hasN) mesh.normals.resize(e.count);
        if (hasUv) mesh.uvs.resize(e.count);
        std::vector<double> vals(e.props.size());
        for (size_t i = 0; i < e.count; ++i) {
            int startLine = line_;
            for (size_t k = 0; k < e.props.size(); ++k) {
                const Property& p = e.props[k];
                if (p.list) {
                    size_t n = readCount(p);
                    for (size_t j = 0; j < n; ++j) read(p.type);
                } else {
                    vals[k] = read(p.type);
                }
            }
            Vec3 pos{float(vals[px]), float(vals[py]), float(vals[pz])};
            if (!isFiniteVec(pos)) {
                line_ = startLine;
                fail("vertex " + std::to_string(i) + " has a non-finite coordinate");
            }
            mesh.positions[i] = pos;
            if (hasN) mesh.normals[i] = Vec3(float(vals[nx]), float(vals[ny]), float(vals[nz]));
            if (hasUv) mesh.uvs[i] = Vec2(float(vals[pu]), float(vals[pv]));
        }
    }

    void readFaces(const Element& e, Mesh& mesh) {
        if (!sawVertex_) fail("face element before the vertex element");
        int list = -1;
        for (size_t i = 0; i < e.props.size(); ++i)
            if (e.props[i].list && (e.props[i].name == "vertex_indices" || e.props[i].name == "vertex_index"))
                list = int(i);
        if (list < 0) fail("face element lacks a vertex_indices list");
        checkDeclaredCount(e);
        std::vector<uint32_t> face;
        mesh.indices.reserve(e.count * 3);
        for (size_t i = 0; i < e.count; ++i) {
            for (size_t k = 0; k < e.props.size(); ++k) {
                const Property& p = e.props[k];
                size_t n = p.list ? readCount(p) : 1;
                if (int(k) != list) {
                    for (size_t j = 0; j < n; ++j) read(p.type);
                    continue;
                }
                face.clear();
                for (size_t j = 0; j < n; ++j) {
                    double idx = read(p.type);
                    if (idx < 0 || idx >= double(numVertices_))
                        fail("face " + std::to_string(i) + " references vertex " +
                             std::to_string(static_cast<long long>(idx)) + " (file has " +
                             std::to_string(numVertices_) + ")");
                    face.push_back(uint32_t(idx));
                }
            }
            for (size_t j = 1; j + 1 < face.size(); ++j) {
                mesh.indices.push_back(face[0]);
                mesh.indices.push_back(face[j]);
                mesh.indices.push_back(face[j + 1]);
            }
        }
    }

    std::string path_, data_, context_ = "header";
    size_t pos_ = 0;
    int line_ = 0;
    bool inHeader_ = true;
    Format format_ = Format::Ascii;
    std::vector<Element> elements_;
    bool sawVertex_ = false;
    size_t numVertices_ = 0;
};

}  // namespace

Mesh readPly(const std::string& path) { return PlyParser(path).parse(); }

}  // namespace rl
