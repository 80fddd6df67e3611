// raylab.load(scene, **scene options) -> raylab.Scene: what a scene contains after loading (`raylab info`).
#include <pybind11/stl.h>

#include <cmath>
#include <memory>

#include "bind.h"
#include "cli_args.h"
#include "scene/scene.h"
#include "tools/commands.h"

namespace rlpy {

namespace {

// A loaded, finalized scene; its figures are those of its flattened view, as `raylab info` prints them.
struct LoadedScene {
    std::string spec;
    rl::Scene scene;
};

py::tuple tupleOf(const rl::Vec3& v) { return py::make_tuple(v.x, v.y, v.z); }

py::dict cameraOf(const rl::Camera& c) {
    py::dict d;
    d["width"] = c.width;
    d["height"] = c.height;
    d["position"] = tupleOf(c.position);
    d["forward"] = tupleOf(c.forward);
    d["up"] = tupleOf(c.up);
    d["right"] = tupleOf(c.right);
    d["fov"] = 2.0 * std::atan(double(c.tanHalfFovX)) * 180.0 / rl::kPi;  // horizontal, degrees
    return d;
}

std::shared_ptr<LoadedScene> load(const py::object& sceneArg, const py::kwargs& kwargs) {
    // The scene options of the commands (--size, --env, --sun, --lookat, --fov: scene_args.cpp) as keywords.
    rl::SceneArgs args;
    CLI::App app;
    CLI::App* cmd = app.add_subcommand("load");
    cmd->add_option("scene", args.spec)->required();
    rl::addSceneOptions(cmd, args);
    parseKeywords(
        app, cmd, pathOf(sceneArg), kwargs, [](const CLI::Option&) { return true; }, "raylab.load");
    requireScene(args.spec);
    auto loaded = std::make_shared<LoadedScene>();
    loaded->spec = args.spec;
    py::gil_scoped_release nogil;
    rl::loadSceneForCommand(args, loaded->scene);
    return loaded;
}

}  // namespace

void bindScene(py::module_& m) {
    using S = LoadedScene;
    py::class_<S, std::shared_ptr<S>>(m, "Scene", "A loaded scene (raylab.load); the figures of `raylab info`.")
        .def_property_readonly("spec", [](const S& s) { return s.spec; })
        .def_property_readonly(
            "triangles", [](const S& s) { return s.scene.numTriangles(); },
            "Triangles of the flattened scene (instances expanded, degenerate ones dropped).")
        .def_property_readonly("dropped_triangles", [](const S& s) { return s.scene.droppedTriangles; })
        .def_property_readonly("meshes", [](const S& s) { return s.scene.meshes.size(); })
        .def_property_readonly("instances", [](const S& s) { return s.scene.instances.size(); })
        .def_property_readonly("spheres", [](const S& s) { return s.scene.view().numSpheres; })
        .def_property_readonly(
            "lights", [](const S& s) { return s.scene.view().numLights; },
            "Lights, area lights (one per emissive triangle or sphere) included.")
        .def_property_readonly("materials", [](const S& s) { return s.scene.materials.size(); })
        .def_property_readonly("material_names", [](const S& s) { return s.scene.materialNames; })
        .def_property_readonly("textures", [](const S& s) { return s.scene.textures.size(); })
        .def_property_readonly("bounds",
                               [](const S& s) {
                                   const rl::SceneView v = s.scene.view();
                                   return py::make_tuple(tupleOf(v.boundsMin), tupleOf(v.boundsMax));
                               })
        .def_property_readonly(
            "scene_radius", [](const S& s) { return s.scene.view().sceneRadius; },
            "Radius of the bounding box's bounding sphere (render(radius=...) is a fraction of it).")
        .def_property_readonly("camera", [](const S& s) { return cameraOf(s.scene.camera); })
        .def_property_readonly("has_camera", [](const S& s) { return s.scene.hasCamera; })
        .def_property_readonly(
            "max_depth",
            [](const S& s) -> py::object {
                if (s.scene.maxDepth < 0) return py::none();
                return py::int_(s.scene.maxDepth);
            },
            "The scene file's maximum path depth, None when it gives none.")
        .def("__repr__", [](const S& s) {
            return "<raylab.Scene " + s.spec + ": " + std::to_string(s.scene.numTriangles()) + " triangles, " +
                   std::to_string(s.scene.view().numLights) + " lights, " + std::to_string(s.scene.camera.width) + "x" +
                   std::to_string(s.scene.camera.height) + ">";
        });
    m.def("load", &load, py::arg("scene"),
          "load(scene, size=None, env=None, sun=None, lookat=None, fov=None) -> Scene\n\n"
          "Loads a scene file or built-in with the scene options of `raylab render` / `raylab info` for "
          "inspection. A missing file raises FileNotFoundError, a bad one raylab.SceneError.");
}

}  // namespace rlpy
