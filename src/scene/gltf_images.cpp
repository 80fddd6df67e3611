// glTF images and textures. tinygltf hands over each embedded image's bytes (data: URI or buffer view) through
// keepImageBytes, which keeps them undecoded; an image is decoded when a material uses it, by raylab's own code
// with the checks of core/image_guards.h (an embedded PNG must not make stb_image allocate what its header claims
// without the bytes to back it). External image files are read by rl::loadImage. Colour textures are sRGB.
#include <cmath>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "core/image.h"
#include "core/image_png.h"
#include "scene/gltf_internal.h"

namespace rl::gltf {
namespace {

int hexDigit(char h) {
    if (h >= '0' && h <= '9') return h - '0';
    if (h >= 'a' && h <= 'f') return h - 'a' + 10;
    if (h >= 'A' && h <= 'F') return h - 'A' + 10;
    return -1;
}

// A URI's %XX escapes decoded (glTF URIs are RFC 3986 references: "my%20texture.png").
std::string decodeUri(const std::string& uri) {
    std::string out;
    for (size_t i = 0; i < uri.size(); ++i) {
        if (uri[i] == '%' && i + 2 < uri.size() && hexDigit(uri[i + 1]) >= 0 && hexDigit(uri[i + 2]) >= 0) {
            out += char(hexDigit(uri[i + 1]) * 16 + hexDigit(uri[i + 2]));
            i += 2;
        } else {
            out += uri[i];
        }
    }
    return out;
}

// An embedded PNG or JPEG as linear RGB, decoded as image files are (core/image_png.h).
Image decodeEmbedded(const Context& c, const std::vector<unsigned char>& bytes, const std::string& where) {
    try {
        return decodeImageBytes(bytes.data(), bytes.size(), "embedded image");
    } catch (const ImageError& e) {
        c.fail(where, e.what());
    }
}

int32_t imageTexture(Context& c, int index) {
    if (auto it = c.textures.find(index); it != c.textures.end()) return it->second;
    const std::string where = at("images", index);
    if (index < 0 || size_t(index) >= c.model.images.size()) c.fail(where, "does not exist");
    const tinygltf::Image& gi = c.model.images[index];
    Image img;
    std::string name = gi.name;
    if (gi.image.empty() && !gi.uri.empty()) {  // an external file (tinygltf keeps embedded bytes in `image`)
        const std::string file = (std::filesystem::path(c.dir) / decodeUri(gi.uri)).string();
        try {
            img = loadImage(file);
        } catch (const std::exception& e) {
            c.fail(where, e.what());
        }
        if (name.empty()) name = gi.uri;
    } else {
        img = decodeEmbedded(c, gi.image, where);
    }
    Texture t;
    t.name = name.empty() ? where : name;
    t.width = uint32_t(img.width), t.height = uint32_t(img.height);
    t.rgb = std::move(img.rgb);
    return c.textures[index] = int32_t(c.scene.addTexture(std::move(t)));
}

}  // namespace

bool keepImageBytes(tinygltf::Image* image, const int index, std::string* err, std::string*, int, int,
                    const unsigned char* bytes, int size, void* modelPointer) {
    // tinygltf takes a buffer view's bytes without checking them against the buffer (the pointer it passes may
    // lie outside it): check before reading. The buffers and buffer views are parsed before the images.
    const auto* model = static_cast<const tinygltf::Model*>(modelPointer);
    if (image->bufferView >= 0) {
        const tinygltf::BufferView& v = model->bufferViews.at(size_t(image->bufferView));
        const size_t have = model->buffers.at(size_t(v.buffer)).data.size();
        if (v.byteOffset > have || v.byteLength > have - v.byteOffset || v.byteLength > size_t(INT32_MAX)) {
            if (err)
                *err += "images[" + std::to_string(index) + "]: bufferViews[" + std::to_string(image->bufferView) +
                        "] lies outside its buffer (" + std::to_string(have) + " bytes)\n";
            return false;
        }
    }
    if (size <= 0 || !bytes) {
        if (err) *err += "images[" + std::to_string(index) + "]: no image data\n";
        return false;
    }
    image->image.assign(bytes, bytes + size);
    image->as_is = true;  // undecoded
    return true;
}

int32_t textureFor(Context& c, int index, const std::string& where) {
    if (index < 0 || size_t(index) >= c.model.textures.size())
        c.fail(where, "texture " + std::to_string(index) + " does not exist (" +
                          std::to_string(c.model.textures.size()) + " textures)");
    const tinygltf::Texture& t = c.model.textures[index];
    if (t.source < 0) {
        c.warnAt(at("textures", index), "no image source (an image extension raylab lacks?), texture ignored");
        return -1;
    }
    if (t.sampler >= 0 && size_t(t.sampler) < c.model.samplers.size()) {
        const tinygltf::Sampler& s = c.model.samplers[t.sampler];
        if (s.wrapS != TINYGLTF_TEXTURE_WRAP_REPEAT || s.wrapT != TINYGLTF_TEXTURE_WRAP_REPEAT)
            c.warnAt(at("samplers", t.sampler), "clamped or mirrored wrapping not supported, textures repeat");
    }
    return imageTexture(c, t.source);
}

Vec3 meanTexel(const Scene& scene, int32_t texture) {
    const Texture& t = scene.textures[texture];
    double sum[3] = {0, 0, 0};
    for (size_t i = 0; i < t.rgb.size(); ++i) sum[i % 3] += t.rgb[i];
    const double n = double(t.rgb.size() / 3);
    return n > 0 ? Vec3(float(sum[0] / n), float(sum[1] / n), float(sum[2] / n)) : Vec3(1.f);
}

}  // namespace rl::gltf
