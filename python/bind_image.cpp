// Images between NumPy and raylab's image I/O (core/image.h: EXR, PFM, HDR, PNG).
#include <cmath>
#include <cstring>
#include <filesystem>
#include <memory>

#include "bind.h"
#include "cli_args.h"
#include "scene/camera.h"

namespace rlpy {

py::array_t<float> arrayOf(rl::Image&& image) {
    auto owned = std::make_unique<rl::Image>(std::move(image));
    const py::ssize_t h = owned->height, w = owned->width;
    float* data = owned->rgb.data();
    py::capsule free(owned.get(), [](void* p) { delete static_cast<rl::Image*>(p); });
    owned.release();  // the capsule owns it now
    return py::array_t<float>({h, w, py::ssize_t(3)}, data, free);
}

rl::Image imageOf(const py::handle& object, const char* what) {
    auto a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(object);
    if (!a) throw py::value_error(std::string(what) + ": expected an array of shape (height, width, 3)");
    if (a.ndim() != 3 || a.shape(2) != 3 || a.shape(0) < 1 || a.shape(1) < 1)
        throw py::value_error(std::string(what) + ": expected an array of shape (height, width, 3), got ndim " +
                              std::to_string(a.ndim()));
    const std::string problem = rl::imageSizeProblem(a.shape(1), a.shape(0));
    if (!problem.empty()) throw py::value_error(std::string(what) + ": " + problem);
    rl::Image image(int(a.shape(1)), int(a.shape(0)));
    std::memcpy(image.rgb.data(), a.data(), image.rgb.size() * sizeof(float));
    return image;
}

void bindImage(py::module_& m) {
    m.def(
        "save_image",
        [](const py::handle& array, const py::handle& path, float exposure) {
            if (!std::isfinite(exposure)) throw py::value_error("exposure must be a finite number of stops");
            rl::Image image = imageOf(array, "save_image");
            const std::string file = pathOf(path);
            py::gil_scoped_release nogil;
            rl::saveImage(image, file, exposure);
        },
        py::arg("array"), py::arg("path"), py::arg("exposure") = 0.f,
        "Writes an H x W x 3 array by the file's extension: .exr (float), .pfm, .hdr, .png (exposure in stops, "
        "then clamped and sRGB-encoded). Row 0 is the top row.");
    m.def(
        "load_image",
        [](const py::handle& path) {
            const std::string file = pathOf(path);
            std::error_code ec;
            if (!std::filesystem::exists(file, ec)) throwFileNotFound(file, "no such image file");
            rl::Image image;
            {
                py::gil_scoped_release nogil;
                image = rl::loadImage(file);
            }
            return arrayOf(std::move(image));
        },
        py::arg("path"), "Reads an EXR, PFM, HDR or PNG as an H x W x 3 float32 array (linear; row 0 the top row).");
}

}  // namespace rlpy
