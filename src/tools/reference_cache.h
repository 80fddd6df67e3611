// The benches' cached reference renders (bench algorithms, bench vpl), keyed by every setting that changes
// the image: the scene (its spec, and a file's size and modification time), the image size, the algorithm,
// its seconds, threads and seed, and raylab's version. The key is stored beside the image
// (<name>.json) and must match exactly; the file name carries a hash of it, so references of other
// settings live side by side instead of being silently reused.
#pragma once

#include <functional>
#include <string>

#include "core/image.h"
#include "tools/reference_batches.h"  // ReferenceInfo: the experiments' references (batches, noise floor)

namespace rl {

struct ReferenceKey {
    std::string scene;      // as given: a file path or a built-in name
    std::string size;       // WxH
    std::string algorithm;  // of the reference render
    double seconds = 0.0;
    int threads = 0;
    unsigned seed = 0;
};

// A scene spec as a file-name stem: the file's name without folder and extension, ':' as '_' (smallvcm_1).
std::string sceneFileStem(std::string spec);

// The cached image for `key` in `dir`, or `render()`'s, then cached. Prints which.
Image cachedReference(const std::string& dir, const ReferenceKey& key, const std::function<Image()>& render);

}  // namespace rl
