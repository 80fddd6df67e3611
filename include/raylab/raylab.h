// raylab's public C++ API: load a scene, choose an algorithm, a mapping and a
// device from the catalog, render progressively to an image with statistics,
// and run the ray traversal engine simulator. A small surface over the engine
// (the one driver, render/driver/driver.h; the one catalog, render/catalog.h),
// found by CMake with find_package(raylab) and linked as raylab::raylab.
//
//   raylab::Scene scene = raylab::loadScene("smallvcm:1");
//   raylab::RenderSettings st;
//   st.algorithm = raylab::parseAlgorithm("vcm");
//   st.iterations = 16;
//   raylab::RenderResult r = raylab::render(scene, st);
//   raylab::saveImage(r.image, "vcm.exr");
#pragma once

#include <string>

#include "core/image.h"
#include "render/catalog.h"
#include "render/driver/driver.h"
#include "rte/rte_simulation.h"
#include "scene/scene_loader.h"

namespace raylab {

// Scenes: OBJ+MTL, PLY, a Mitsuba 3 XML subset, a pbrt-v4 subset, glTF 2.0, built-ins (smallvcm:0..3, furnace:A).
using rl::LoadOptions;
using rl::Scene;
using rl::SceneError;
inline Scene loadScene(const std::string& fileOrBuiltin, const LoadOptions& options = {}) {
    return rl::loadScene(fileOrBuiltin, options);
}

// Images: EXR, PFM, HDR, PNG.
using rl::Image;
using rl::ImageDiff;
using rl::ImageError;
inline Image loadImage(const std::string& path) { return rl::loadImage(path); }
inline void saveImage(const Image& image, const std::string& path, float exposureStops = 0.f) {
    rl::saveImage(image, path, exposureStops);
}
inline ImageDiff diffImages(const Image& a, const Image& b) { return rl::diffImages(a, b); }

// The catalog: enums and their names (formatCatalog() is `raylab list`).
using rl::Accel;
using rl::accelNames;
using rl::Algorithm;
using rl::algorithmCatalog;
using rl::Device;
using rl::deviceNames;
using rl::formatCatalog;
using rl::LightSelection;
using rl::lightSelectionNames;
using rl::Mapping;
using rl::mappingCatalog;
using rl::MisHeuristic;
using rl::misNames;
using rl::nameOf;
using rl::parseAccel;
using rl::parseAlgorithm;
using rl::parseDevice;
using rl::parseLightSelection;
using rl::parseMapping;
using rl::parseMis;
using rl::parsePhotonGrid;
using rl::parsePhotonQuery;
using rl::parseRoulette;
using rl::parseSampler;
using rl::photonGridNames;
using rl::PhotonGridType;
using rl::PhotonQueryMode;
using rl::photonQueryNames;
using rl::rouletteNames;
using rl::RouletteRule;
using rl::SamplerKind;
using rl::samplerNames;

// Rendering on either device: one option set, one result type.
using rl::DeviceUnavailable;
using rl::MappingConfig;
using rl::ProgressCallback;
using rl::RenderResult;
using rl::RenderSettings;
using rl::RenderStats;
using rl::validateSettings;
inline RenderResult render(const Scene& scene, const RenderSettings& settings, const ProgressCallback& progress = {}) {
    return rl::renderProgressive(scene, settings, progress);
}

// The ray traversal engine simulator (thesis chapter 3).
using rl::RteConfig;
using rl::RteSimulationOptions;
using rl::RteSimulationResult;
using rl::RteStats;
inline RteSimulationResult simulateRte(const Scene& scene, const RteSimulationOptions& options = {}) {
    return rl::simulateRte(scene, options);
}

const char* version();

}  // namespace raylab
