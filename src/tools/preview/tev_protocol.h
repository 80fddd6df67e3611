// The packets of tev's IPC protocol (https://github.com/Tom94/tev, src/Ipc.cpp and include/tev/Ipc.h), written
// by hand: Debian has no package for a tev client. Every packet is little-endian and starts with its total length
// (uint32, the 4 bytes included) and a type byte; a bool is one byte (0 or 1), a string is its bytes and a NUL,
// integers and floats are raw.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/image.h"

namespace rl::tev {

// tev's IpcPacket::EType values.
enum class PacketType : uint8_t {
    OpenImage = 0,
    ReloadImage = 1,
    CloseImage = 2,
    UpdateImage = 3,
    CreateImage = 4,
    UpdateImageV2 = 5,  // several channels
    UpdateImageV3 = 6,  // several channels with an offset and a stride each
    OpenImageV2 = 7,    // path and channel selector apart
};

using Packet = std::vector<char>;

// OpenImageV2: tev loads the file at `path` itself (grabFocus, path, channel selector; "" = every channel).
Packet openImagePacket(const std::string& path, bool grabFocus, const std::string& channelSelector = "");
// CreateImage: an empty (black) image (grabFocus, name, width, height, channel count, channel names); one of an
// existing name is replaced.
Packet createImagePacket(const std::string& name, int width, int height, const std::vector<std::string>& channels,
                         bool grabFocus);
// UpdateImageV3 of the tile [x, x + w) x [y, y + h) of an RGB image, channels "R", "G", "B": (grabFocus, name,
// channel count, names, x, y, w, h, int64 offset per channel, int64 stride per channel, floats). The floats are
// the tile's pixels interleaved (offsets 0, 1, 2; stride 3), top row first.
Packet updateImagePacket(const std::string& name, const Image& image, int x, int y, int w, int h, bool grabFocus);
// CloseImage: tev removes the image of that name.
Packet closeImagePacket(const std::string& name);

// The tile edge pbrt-v4's display uses: a 128 x 128 RGB tile is 192 KiB, well below tev's 1 MiB receive buffer.
constexpr int kTileSize = 128;

// The UpdateImage packets of every tile of the image, row by row.
std::vector<Packet> imageTilePackets(const std::string& name, const Image& image);

}  // namespace rl::tev
