// Checkpoints of a progressive render (docs/render.md, "Checkpoints"): the film's double sums and path
// count, the iterations done, the rendering time, the statistics' counters and RMSE curve, the integrator's
// carried state (Integrator::carriedState), and the identity of the scene and of the settings that shape the
// image. A resumed render continues from it and equals an uninterrupted one bit for bit.
//
// File layout (little-endian): "RLCKPT\r\n", u32 version, u64 payload bytes, payload, u64 checksum of the
// payload (FNV-1a over 64-bit words). Payload: identity (u32 count, then per field a u32-length name and
// value), u32 width, u32 height, u64 paths, u32 iterations, f64 seconds, u64 rays, shadow rays, dropped
// samples, u32 state count + u64 words, u32 curve points (f64 seconds, u32 iterations, f64 rmse), then
// width x height x 3 f64 sums.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "render/driver/driver.h"

namespace rl {

// A checkpoint file that cannot be read, or one of another render: the message names the file and what.
struct CheckpointError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// What makes two renders' iterations the same: (name, value) pairs, compared field by field on resume.
using CheckpointIdentity = std::vector<std::pair<std::string, std::string>>;

// The scene's content (a hash of its flattened arrays, camera and materials) and every setting that
// changes the image. Not the iteration count, the time budget or the thread count: an image does not
// depend on the threads (docs/render.md), and resuming may ask for more iterations.
CheckpointIdentity checkpointIdentity(const Scene& scene, const RenderSettings& settings);

struct Checkpoint {
    CheckpointIdentity identity;
    RenderStart start;
};

// Writes atomically (a temporary renamed over path); throws std::runtime_error naming the file.
void writeCheckpoint(const std::string& path, const CheckpointIdentity& identity, const RenderStart& state);
// Reads and validates every field against the file's actual size; throws CheckpointError.
Checkpoint readCheckpoint(const std::string& path);
// Throws CheckpointError naming each field in which the checkpoint's render differs from this one.
void checkSameRender(const std::string& path, const CheckpointIdentity& saved, const CheckpointIdentity& now);

// The state of the loop as a hook sees it, to be written as a checkpoint.
RenderStart renderStartOf(const Film& film, const RenderStats& stats);

// A LoopHook that writes a checkpoint every `periodSeconds` of rendering time (<= 0: only at the end) and
// when the loop ends, interrupted or not.
LoopHook checkpointHook(const std::string& path, double periodSeconds, CheckpointIdentity identity);

}  // namespace rl
