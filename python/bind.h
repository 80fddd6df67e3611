// The parts of the Python module `raylab` (raylab_module.cpp), one file each, and what they share.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <nlohmann/json.hpp>

#include "core/image.h"

namespace rlpy {

namespace py = pybind11;

void bindImage(py::module_& m);   // save_image, load_image
void bindRender(py::module_& m);  // render, render_options
void bindScene(py::module_& m);   // load, Scene
void bindRte(py::module_& m);     // rte, rte_options

// An H x W x 3 float32 array, row 0 the top row (Image's layout), owning the image's pixels (no copy).
py::array_t<float> arrayOf(rl::Image&& image);
// An H x W x 3 array (converted to float32) as an Image; ValueError for another shape.
rl::Image imageOf(const py::handle& array, const char* what);

// A JSON value as Python objects (dict, list, str, int, float, bool, None).
py::object pythonOf(const nlohmann::json& j);

}  // namespace rlpy
