#include "tools/reference_cache.h"

#include <sys/stat.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "raylab/raylab.h"

namespace rl {

namespace {

nlohmann::json keyJson(const ReferenceKey& k) {
    nlohmann::json j = {{"scene", k.scene},     {"size", k.size}, {"algorithm", k.algorithm},   {"seconds", k.seconds},
                        {"threads", k.threads}, {"seed", k.seed}, {"raylab", raylab::version()}};
    struct stat st {};
    if (::stat(k.scene.c_str(), &st) == 0) {  // a file, not a built-in scene
        j["scene_bytes"] = (long long)st.st_size;
        j["scene_mtime"] = (long long)st.st_mtime;
    }
    return j;
}

// FNV-1a over the key's text: a short, stable name for it.
std::string hashOf(const std::string& text) {
    uint64_t h = 1469598103934665603ull;
    for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
    char out[17];
    std::snprintf(out, sizeof out, "%016llx", (unsigned long long)h);
    return std::string(out, 8);
}

std::string stemOf(const std::string& dir, const ReferenceKey& key, const nlohmann::json& j) {
    char seconds[32];
    std::snprintf(seconds, sizeof seconds, "%gs", key.seconds);
    return dir + "/" + sceneFileStem(key.scene) + "_" + key.size + "_" + key.algorithm + "_" + seconds + "_" +
           hashOf(j.dump());
}

}  // namespace

std::string sceneFileStem(std::string spec) {
    const size_t slash = spec.find_last_of('/');
    if (slash != std::string::npos) spec = spec.substr(slash + 1);
    const size_t dot = spec.find_last_of('.');
    if (dot != std::string::npos && dot > 0) spec = spec.substr(0, dot);
    std::replace(spec.begin(), spec.end(), ':', '_');
    return spec;
}

Image cachedReference(const std::string& dir, const ReferenceKey& key, const std::function<Image()>& render) {
    const nlohmann::json j = keyJson(key);
    const std::string stem = stemOf(dir, key, j);
    const std::string image = stem + ".exr", keyFile = stem + ".json";
    std::ifstream stored(keyFile);
    if (stored) {
        nlohmann::json was;
        try {
            stored >> was;
        } catch (const nlohmann::json::exception&) {
            was = nullptr;
        }
        if (was == j && std::ifstream(image).good()) {
            std::printf("%s: cached %s reference %s\n", key.scene.c_str(), key.algorithm.c_str(), image.c_str());
            return loadImage(image);
        }
    }
    std::printf("%s: rendering a %g s %s reference -> %s\n", key.scene.c_str(), key.seconds, key.algorithm.c_str(),
                image.c_str());
    std::fflush(stdout);
    Image ref = render();
    saveImage(ref, image);
    writeFileAtomically(keyFile, j.dump(2) + "\n");
    return ref;
}

}  // namespace rl
