// raylab.render(scene, **options): the options of `raylab render` (src/tools/render_command.cpp) as keywords,
// parsed and validated by that command's own CLI11 options, rendered by the one driver with the GIL released,
// stopped by Ctrl-C (KeyboardInterrupt).
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <mutex>
#include <optional>
#include <set>
#include <thread>

#include "bind.h"
#include "cli_args.h"
#include "render/driver/driver.h"
#include "tools/commands.h"
#include "tools/render_args.h"

namespace rlpy {

namespace {

// The options of `raylab render` that are keywords (plus the many-light group, all of them). Not keywords:
// the files the CLI writes (--output, --png, --exposure, --log, --stats) and --quiet, since render() returns
// the image and the statistics; nor an option added to the CLI later, until it is handled here.
const std::set<std::string> kRenderKeywords = {
    "algo",      "device", "radius", "alpha",  "photon-grid", "photon-query", "mapping", "kernels",  "paths-per-frame",
    "pool-size", "accel",  "mis",    "spp",    "time",        "max-depth",    "seed",    "threads",  "reference",
    "size",      "env",    "sun",    "lookat", "fov",         "sampler",      "rr",      "rr-depth", "light-select"};

bool isRenderKeyword(const CLI::Option& o) {
    return kRenderKeywords.count(o.get_lnames().front()) || o.get_group() == rl::kVplOptionsGroup;
}

// Renders on a worker thread while this (the calling, normally the main) thread polls Python's signal
// handlers: only the main thread runs them, and a render may take far longer than the interval. A handler's
// exception (KeyboardInterrupt) sets RenderSettings::stop and is raised once the driver has returned.
rl::RenderResult renderInterruptibly(const rl::Scene& scene, rl::RenderSettings st) {
    std::atomic<bool> stop{false};
    st.stop = &stop;
    rl::RenderResult result;
    std::exception_ptr failure;
    std::optional<py::error_already_set> signal;
    std::mutex m;
    std::condition_variable cv;
    bool done = false;
    {
        py::gil_scoped_release nogil;
        std::thread worker([&] {
            try {
                result = rl::renderProgressive(scene, st);
            } catch (...) {
                failure = std::current_exception();
            }
            std::lock_guard<std::mutex> lock(m);
            done = true;
            cv.notify_one();
        });
        std::unique_lock<std::mutex> lock(m);
        while (!cv.wait_for(lock, std::chrono::milliseconds(50), [&] { return done; })) {
            if (signal) continue;
            lock.unlock();
            {
                py::gil_scoped_acquire gil;
                if (PyErr_CheckSignals() != 0) {
                    signal.emplace();  // fetches the handler's exception
                    stop = true;
                }
            }
            lock.lock();
        }
        lock.unlock();
        worker.join();
    }
    if (signal) throw *signal;
    if (failure) std::rethrow_exception(failure);
    return result;
}

// The render command's options bound to `o`, its callback (the CLI's render and file writing) cleared.
CLI::App* renderCommand(CLI::App& app, rl::RenderOptions& o) {
    rl::addRenderCommand(app, o);
    CLI::App* cmd = app.get_subcommand("render");
    cmd->callback(std::function<void()>());
    return cmd;
}

py::tuple render(const py::object& sceneArg, py::kwargs kwargs) {
    // reference= may be an array instead of the CLI's file name.
    std::optional<rl::Image> referenceArray;
    if (kwargs.contains("reference") && py::isinstance<py::array>(kwargs["reference"])) {
        referenceArray = imageOf(kwargs["reference"], "reference");
        PyDict_DelItemString(kwargs.ptr(), "reference");
    }
    rl::RenderOptions o;
    CLI::App app;
    CLI::App* cmd = renderCommand(app, o);
    parseKeywords(app, cmd, pathOf(sceneArg), kwargs, isRenderKeyword, "raylab.render");
    rl::RenderSettings st = rl::renderSettingsOf(o);  // before loading the scene, as the CLI
    rl::refuseInapplicable(cmd, st);
    requireScene(o.scene.spec);
    std::error_code ec;
    if (!o.reference.empty() && !std::filesystem::exists(o.reference, ec))
        throwFileNotFound(o.reference, "reference: no such image file");
    rl::Scene scene;
    rl::Image reference;
    {
        py::gil_scoped_release nogil;
        rl::loadSceneForCommand(o.scene, scene);
        if (!o.reference.empty()) reference = rl::loadImage(o.reference);
    }
    if (referenceArray) reference = std::move(*referenceArray);
    if (referenceArray || !o.reference.empty()) {
        if (reference.width != scene.camera.width || reference.height != scene.camera.height)
            throw std::invalid_argument("reference is " + std::to_string(reference.width) + "x" +
                                        std::to_string(reference.height) + ", the render " +
                                        std::to_string(scene.camera.width) + "x" + std::to_string(scene.camera.height));
        st.reference = &reference;
    }
    rl::RenderResult r = renderInterruptibly(scene, st);
    py::object stats = pythonOf(rl::renderStatsJson(o, st, scene, r.stats));  // the keys of --stats
    return py::make_tuple(arrayOf(std::move(r.image)), stats);
}

}  // namespace

void bindRender(py::module_& m) {
    m.def("render", &render, py::arg("scene"),
          "render(scene, **options) -> (image, stats)\n\n"
          "Renders a scene file (.obj, .ply, .xml, .pbrt, .gltf, .glb) or built-in (smallvcm:1, furnace:0.5) "
          "progressively. The "
          "keywords are the options of `raylab render` in snake_case (spp=16, max_depth=8, size=(w, h), "
          "mapping='vcm-mk', ...; render_options() lists them), validated as the CLI validates them: a bad one "
          "raises ValueError naming the option. reference= is an image file or an H x W x 3 array (the RMSE "
          "curve). Returns an H x W x 3 float32 array (row 0 the top row) and a dict of statistics. The GIL is "
          "released while rendering; Ctrl-C stops the render and raises KeyboardInterrupt.");
    m.def(
        "render_options",
        [] {
            rl::RenderOptions o;
            CLI::App app;
            return keywordTable(renderCommand(app, o), isRenderKeyword);
        },
        "The keywords of render(): [{keyword, option, help, domain, group}], from the CLI's definitions.");
}

}  // namespace rlpy
