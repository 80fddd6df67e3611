// tev's IPC packets (tev_protocol.h), in the byte order tev reads: its IStream copies raw values and swaps
// integers only on big-endian hosts, so the wire format is little-endian; this writer does the same.
#include "tools/preview/tev_protocol.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <stdexcept>

namespace rl::tev {

namespace {

static_assert(std::endian::native == std::endian::little, "tev's wire format is little-endian; add byte swaps");
static_assert(sizeof(float) == 4, "tev's image data are 32-bit floats");

// Appends values as tev's OStream does, and fills in the leading length when done.
class Writer {
 public:
    explicit Writer(PacketType type, size_t capacity = 64) {
        bytes_.reserve(capacity);
        put(uint32_t(0));  // the length, set by done()
        put(uint8_t(type));
    }
    template <class T>
    void put(T v) {
        const size_t at = bytes_.size();
        bytes_.resize(at + sizeof(T));
        std::memcpy(bytes_.data() + at, &v, sizeof(T));
    }
    void put(bool v) { bytes_.push_back(v ? 1 : 0); }
    void put(const std::string& s) {
        // A NUL inside the string would end it early on tev's side, and shift every field after it.
        if (s.find('\0') != std::string::npos) throw std::invalid_argument("tev packet: a string with a NUL byte");
        bytes_.insert(bytes_.end(), s.begin(), s.end());
        bytes_.push_back('\0');
    }
    void put(const char* s) { put(std::string(s)); }
    Packet done() {
        if (bytes_.size() > UINT32_MAX) throw std::length_error("tev packet over 4 GiB");
        const uint32_t n = uint32_t(bytes_.size());
        std::memcpy(bytes_.data(), &n, sizeof n);
        return std::move(bytes_);
    }

 private:
    Packet bytes_;
};

}  // namespace

Packet openImagePacket(const std::string& path, bool grabFocus, const std::string& channelSelector) {
    Writer w(PacketType::OpenImageV2);
    w.put(grabFocus);
    w.put(path);
    w.put(channelSelector);
    return w.done();
}

Packet createImagePacket(const std::string& name, int width, int height, const std::vector<std::string>& channels,
                         bool grabFocus) {
    Writer w(PacketType::CreateImage);
    w.put(grabFocus);
    w.put(name);
    w.put(int32_t(width));
    w.put(int32_t(height));
    w.put(int32_t(channels.size()));
    for (const std::string& c : channels) w.put(c);
    return w.done();
}

Packet updateImagePacket(const std::string& name, const Image& image, int x, int y, int w, int h, bool grabFocus) {
    if (x < 0 || y < 0 || w <= 0 || h <= 0 || x + w > image.width || y + h > image.height)
        throw std::invalid_argument("tev packet: tile outside the image");
    Writer p(PacketType::UpdateImageV3, 128 + name.size() + size_t(w) * size_t(h) * 3 * sizeof(float));
    p.put(grabFocus);
    p.put(name);
    p.put(int32_t(3));
    for (const char* c : {"R", "G", "B"}) p.put(c);
    p.put(int32_t(x));
    p.put(int32_t(y));
    p.put(int32_t(w));
    p.put(int32_t(h));
    for (int64_t c = 0; c < 3; ++c) p.put(c);       // offsets
    for (int c = 0; c < 3; ++c) p.put(int64_t(3));  // strides
    for (int row = y; row < y + h; ++row)
        for (int col = x; col < x + w; ++col)
            for (int c = 0; c < 3; ++c) p.put(image.pixel(col, row)[c]);
    return p.done();
}

Packet closeImagePacket(const std::string& name) {
    Writer w(PacketType::CloseImage);
    w.put(name);
    return w.done();
}

std::vector<Packet> imageTilePackets(const std::string& name, const Image& image) {
    std::vector<Packet> tiles;
    for (int y = 0; y < image.height; y += kTileSize)
        for (int x = 0; x < image.width; x += kTileSize)
            tiles.push_back(updateImagePacket(name, image, x, y, std::min(kTileSize, image.width - x),
                                              std::min(kTileSize, image.height - y), false));
    return tiles;
}

}  // namespace rl::tev
