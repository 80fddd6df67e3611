// The Python module `raylab` (docs/python.md): render, load, rte, the catalog and image I/O over the public
// C++ API (include/raylab/raylab.h). Its keyword arguments are the options of the `raylab` command.
#include <CLI/CLI.hpp>

#include "bind.h"
#include "raylab/raylab.h"
#include "render/integrator.h"
#include "scene/builtin_scenes.h"

namespace rlpy {

namespace {

py::list devicesOf(uint32_t mask) {
    py::list names;
    for (const auto& d : rl::deviceNames())
        if (mask & rl::deviceBit(d.value)) names.append(d.name);
    return names;
}

template <class Row>
py::list rowsOf(std::span<const Row> rows) {
    py::list out;
    for (const Row& r : rows) out.append(py::dict(py::arg("name") = r.name, py::arg("help") = r.help));
    return out;
}

// The catalog (render/catalog.h) as Python data: every list comes from its name tables.
py::dict catalog() {
    py::list algorithms, mappings;
    for (const rl::AlgorithmInfo& a : rl::algorithmCatalog()) {
        py::list own;
        for (const rl::MappingInfo& m : rl::mappingCatalog())
            if (m.algorithm == a.id) own.append(m.name);
        algorithms.append(py::dict(py::arg("name") = a.name, py::arg("help") = a.help,
                                   py::arg("devices") = devicesOf(a.devices),
                                   py::arg("bidirectional") = a.bidirectional, py::arg("many_light") = a.manyLight,
                                   py::arg("merges") = a.merges, py::arg("mappings") = own));
    }
    for (const rl::MappingInfo& m : rl::mappingCatalog()) {
        py::list kernels;
        for (uint32_t k = 0; k < 32; ++k)
            if (m.kernelConfigs & (1u << k)) kernels.append(k);
        mappings.append(py::dict(py::arg("name") = m.name, py::arg("algorithm") = rl::nameOf(m.algorithm),
                                 py::arg("thesis") = m.thesis, py::arg("kernels") = kernels,
                                 py::arg("devices") = devicesOf(m.devices)));
    }
    py::list scenes;
    for (const rl::BuiltinSceneInfo& s : rl::builtinScenes())
        scenes.append(py::dict(py::arg("name") = s.name, py::arg("help") = s.description));
    py::dict d;
    d["algorithms"] = algorithms;
    d["mappings"] = mappings;
    d["photon_grids"] = rowsOf(rl::photonGridNames());
    d["photon_queries"] = rowsOf(rl::photonQueryNames());
    d["accels"] = rowsOf(rl::accelNames());
    d["devices"] = rowsOf(rl::deviceNames());
    d["mis"] = rowsOf(rl::misNames());
    d["samplers"] = rowsOf(rl::samplerNames());
    d["roulette"] = rowsOf(rl::rouletteNames());
    d["light_selections"] = rowsOf(rl::lightSelectionNames());
    d["vpl_visibility"] = rowsOf(rl::vplVisibilityNames());
    d["builtin_scenes"] = scenes;
    return d;
}

}  // namespace

py::object pythonOf(const nlohmann::json& j) {
    // Through the json module: one conversion for every nesting, and NaN / Inf arrive as null, as in the
    // CLI's JSON files.
    return py::module_::import("json").attr("loads")(j.dump());
}

}  // namespace rlpy

PYBIND11_MODULE(raylab, m) {
    namespace py = pybind11;
    m.doc() =
        "raylab, a light-transport lab: render(), load(), rte(), catalog(), save_image(), load_image() "
        "(docs/python.md)";
    m.attr("__version__") = raylab::version();
    // Errors with their messages: bad options and values are ValueError (std::invalid_argument, CLI11's
    // parse errors); a scene or image that cannot be read is raylab.SceneError / raylab.ImageError.
    py::register_exception<rl::SceneError>(m, "SceneError", PyExc_RuntimeError);
    py::register_exception<rl::ImageError>(m, "ImageError", PyExc_RuntimeError);
    py::register_exception<rl::DeviceUnavailable>(m, "DeviceUnavailable", PyExc_RuntimeError);
    m.def("catalog", &rlpy::catalog,
          "The catalog (`raylab list`): algorithms, mappings, photon searches, ray casters, devices, MIS "
          "heuristics, many-light visibilities and built-in scenes, each a list of dicts.");
    m.def(
        "algorithms",
        [] {
            py::list names;
            for (const rl::AlgorithmInfo& a : rl::algorithmCatalog()) names.append(a.name);
            return names;
        },
        "The names of the catalog's algorithms (render(algo=...)).");
    m.def(
        "mappings",
        [] {
            py::list names;
            for (const rl::MappingInfo& mi : rl::mappingCatalog()) names.append(mi.name);
            return names;
        },
        "The names of the catalog's wide-SIMD mappings (render(mapping=...)).");
    m.def("format_catalog", &rl::formatCatalog, "The catalog as the table `raylab list` prints.");
    m.def(
        "build_info",
        [] {
            py::dict d;
            d["version"] = raylab::version();
            d["cuda"] = bool(RAYLAB_HAVE_CUDA);      // the CUDA back end is compiled in (a GPU may still lack)
            d["embree"] = bool(RAYLAB_HAVE_EMBREE);  // else --accel bvh only
            // -ffp-contract=off: images independent of inlining, so equal bit for bit to the CLI's; in the
            // default build, the linker's choice among a kernel's inline copies (fused differently) may
            // differ from the CLI's, and images with it in the last bits of a few pixels.
            d["strict_fp"] = bool(RAYLAB_STRICT_FP);
            return d;
        },
        "How this module was built: version, cuda, embree, strict_fp.");
    rlpy::bindImage(m);
    rlpy::bindScene(m);
    rlpy::bindRender(m);
    rlpy::bindRte(m);
}
