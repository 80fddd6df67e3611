// glTF accessors as arrays: every legal component type (normalized or not), interleaved buffer views (byte
// strides), accessors without a buffer view (zeros) and sparse accessors. Every byte read is first checked to
// lie within its buffer: tinygltf checks buffer sizes, not what accessors and buffer views claim.
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "scene/gltf_internal.h"

namespace rl::gltf {
namespace {

// An accessor without a buffer view (zeros, or a sparse accessor's base) allocates what its count says, backed by
// no bytes of the file: more than 2^24 components (5.6 million VEC3s) are refused, so that a few bytes of JSON
// cannot ask for gigabytes. Accessors with a buffer view are bounded by their bytes.
constexpr uint64_t kMaxZeroValues = uint64_t(1) << 24;

const char* typeName(int type) {
    switch (type) {
        case TINYGLTF_TYPE_SCALAR:
            return "SCALAR";
        case TINYGLTF_TYPE_VEC2:
            return "VEC2";
        case TINYGLTF_TYPE_VEC3:
            return "VEC3";
        case TINYGLTF_TYPE_VEC4:
            return "VEC4";
        default:
            return "a matrix type";
    }
}

// Bytes of one component of a glTF accessor component type; 0 for types glTF does not allow in accessors
// (tinygltf also accepts INT and DOUBLE).
size_t componentSize(int type) {
    switch (type) {
        case TINYGLTF_COMPONENT_TYPE_BYTE:
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
            return 1;
        case TINYGLTF_COMPONENT_TYPE_SHORT:
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
            return 2;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
        case TINYGLTF_COMPONENT_TYPE_FLOAT:
            return 4;
        default:
            return 0;
    }
}

// One component as a double (exact for every glTF type); normalized integers map to [0, 1] or [-1, 1] as the
// glTF specification (3.11) says.
double component(const unsigned char* p, int type, bool normalized) {
    auto get = [p](auto v) {
        std::memcpy(&v, p, sizeof(v));  // glTF is little-endian, as raylab's hosts are
        return v;
    };
    switch (type) {
        case TINYGLTF_COMPONENT_TYPE_BYTE: {
            const double v = get(int8_t());
            return normalized ? std::fmax(v / 127.0, -1.0) : v;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
            return normalized ? get(uint8_t()) / 255.0 : get(uint8_t());
        case TINYGLTF_COMPONENT_TYPE_SHORT: {
            const double v = get(int16_t());
            return normalized ? std::fmax(v / 32767.0, -1.0) : v;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
            return normalized ? get(uint16_t()) / 65535.0 : get(uint16_t());
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
            return normalized ? get(uint32_t()) / 4294967295.0 : get(uint32_t());
        default:
            return get(float());
    }
}

// The bytes of buffer view `index`, checked to lie within its buffer.
const unsigned char* viewBytes(const Context& c, int index, const std::string& where, size_t& length) {
    const tinygltf::Model& m = c.model;
    if (index < 0 || size_t(index) >= m.bufferViews.size())
        c.fail(where, "buffer view " + std::to_string(index) + " does not exist (" +
                          std::to_string(m.bufferViews.size()) + " buffer views)");
    const tinygltf::BufferView& v = m.bufferViews[index];
    const std::string vw = at("bufferViews", index);
    if (v.buffer < 0 || size_t(v.buffer) >= m.buffers.size())
        c.fail(vw, "buffer " + std::to_string(v.buffer) + " does not exist");
    const size_t size = m.buffers[v.buffer].data.size();
    if (v.byteOffset > size || v.byteLength > size - v.byteOffset)
        c.fail(vw, "bytes [" + std::to_string(v.byteOffset) + ", " + std::to_string(v.byteOffset + v.byteLength) +
                       ") outside buffer " + std::to_string(v.buffer) + " of " + std::to_string(size) + " bytes");
    length = v.byteLength;
    return m.buffers[v.buffer].data.data() + v.byteOffset;
}

// True when `count` elements of `elementSize` bytes, `stride` apart, starting at `offset`, fit in `length` bytes.
bool fits(uint64_t offset, uint64_t count, uint64_t stride, uint64_t elementSize, uint64_t length) {
    if (count == 0) return offset <= length;
    if (offset > length || elementSize > length - offset) return false;
    return (count - 1) <= (length - offset - elementSize) / stride;
}

// The accessor's components as doubles (count x components), sparse substitution applied.
std::vector<double> readComponents(const Context& c, int index, int components, const std::string& use, bool indices) {
    const tinygltf::Model& m = c.model;
    if (index < 0 || size_t(index) >= m.accessors.size())
        c.fail(use, "accessor " + std::to_string(index) + " does not exist (" + std::to_string(m.accessors.size()) +
                        " accessors)");
    const tinygltf::Accessor& a = m.accessors[index];
    const std::string where = use + " (" + at("accessors", index) + ")";
    const int expected = components == 1 ? TINYGLTF_TYPE_SCALAR : components;  // VECn is n in tinygltf
    if (a.type != expected) c.fail(where, std::string("type ") + typeName(a.type) + ", expected " + typeName(expected));
    const size_t csize = componentSize(a.componentType);
    if (csize == 0)
        c.fail(where, "component type " + std::to_string(a.componentType) + " is not a glTF accessor component type");
    const bool integer = a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT;
    if (indices && (!integer || a.componentType == TINYGLTF_COMPONENT_TYPE_BYTE ||
                    a.componentType == TINYGLTF_COMPONENT_TYPE_SHORT))
        c.fail(where, "indices must be UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT (component type " +
                          std::to_string(a.componentType) + ")");
    const bool normalized = a.normalized && integer && !indices;
    const size_t elementSize = csize * size_t(components);

    std::vector<double> out;
    if (a.bufferView >= 0) {
        size_t length = 0;
        const unsigned char* bytes = viewBytes(c, a.bufferView, where, length);
        const size_t declared = m.bufferViews[a.bufferView].byteStride;
        const size_t stride = declared ? declared : elementSize;
        if (stride < elementSize)
            c.fail(where, "byte stride " + std::to_string(stride) + " of " + at("bufferViews", a.bufferView) +
                              " is smaller than an element (" + std::to_string(elementSize) + " bytes)");
        if (!fits(a.byteOffset, a.count, stride, elementSize, length))
            c.fail(where, std::to_string(a.count) + " elements at byte offset " + std::to_string(a.byteOffset) +
                              ", stride " + std::to_string(stride) + " overrun " + at("bufferViews", a.bufferView) +
                              " (" + std::to_string(length) + " bytes)");
        out.resize(a.count * size_t(components));
        for (size_t i = 0; i < a.count; ++i)
            for (int k = 0; k < components; ++k)
                out[i * components + k] =
                    component(bytes + a.byteOffset + i * stride + size_t(k) * csize, a.componentType, normalized);
    } else {
        if (!a.sparse.isSparse) c.warnAt(where, "no buffer view and not sparse: all zeros");
        if (uint64_t(a.count) * uint64_t(components) > kMaxZeroValues)
            c.fail(where, "count " + std::to_string(a.count) + " without a buffer view is more than raylab allocates");
        out.assign(a.count * size_t(components), 0.0);
    }

    if (a.sparse.isSparse) {  // glTF 3.6.2.3: replace the elements at the listed indices
        const std::string sw = where + ".sparse";
        const auto& s = a.sparse;
        if (s.count < 1 || size_t(s.count) > a.count)
            c.fail(sw, "count " + std::to_string(s.count) + " must be in [1, " + std::to_string(a.count) + "]");
        const int itype = s.indices.componentType;
        const size_t isize = componentSize(itype);
        if (isize == 0 || itype == TINYGLTF_COMPONENT_TYPE_FLOAT || itype == TINYGLTF_COMPONENT_TYPE_BYTE ||
            itype == TINYGLTF_COMPONENT_TYPE_SHORT)
            c.fail(sw + ".indices", "component type " + std::to_string(itype) + " is not an unsigned integer type");
        if (s.indices.byteOffset < 0 || s.values.byteOffset < 0) c.fail(sw, "negative byte offset");
        size_t ilen = 0, vlen = 0;
        const unsigned char* ib = viewBytes(c, s.indices.bufferView, sw + ".indices", ilen);
        const unsigned char* vb = viewBytes(c, s.values.bufferView, sw + ".values", vlen);
        if (!fits(uint64_t(s.indices.byteOffset), uint64_t(s.count), isize, isize, ilen))
            c.fail(sw + ".indices", std::to_string(s.count) + " indices overrun their buffer view");
        if (!fits(uint64_t(s.values.byteOffset), uint64_t(s.count), elementSize, elementSize, vlen))
            c.fail(sw + ".values", std::to_string(s.count) + " values overrun their buffer view");
        double previous = -1.0;
        for (int j = 0; j < s.count; ++j) {
            const double target = component(ib + s.indices.byteOffset + size_t(j) * isize, itype, false);
            if (target <= previous || target >= double(a.count))
                c.fail(sw + ".indices", "index " + std::to_string(uint64_t(target)) + " at " + std::to_string(j) +
                                            " is not increasing or not below the count " + std::to_string(a.count));
            previous = target;
            for (int k = 0; k < components; ++k)
                out[size_t(target) * components + k] =
                    component(vb + s.values.byteOffset + size_t(j) * elementSize + size_t(k) * csize, a.componentType,
                              normalized);
        }
    }
    return out;
}

}  // namespace

std::vector<float> readFloats(const Context& c, int accessor, int components, const std::string& where) {
    const std::vector<double> v = readComponents(c, accessor, components, where, false);
    std::vector<float> out(v.size());
    for (size_t i = 0; i < v.size(); ++i) {
        out[i] = float(v[i]);
        if (!std::isfinite(out[i]))
            c.fail(where, "element " + std::to_string(i / size_t(components)) + " is not finite");
    }
    return out;
}

std::vector<uint32_t> readIndices(const Context& c, int accessor, const std::string& where) {
    const std::vector<double> v = readComponents(c, accessor, 1, where, true);
    return std::vector<uint32_t>(v.begin(), v.end());
}

}  // namespace rl::gltf
