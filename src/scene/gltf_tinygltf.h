// tinygltf with the configuration every raylab TU that includes it shares (the macros change the default member
// initializers of tinygltf::TinyGLTF, so all includers must agree): JSON from Debian's nlohmann-json3-dev, no
// stb_image inside tinygltf (images are kept as their file bytes and decoded by raylab's guarded decoders, see
// gltf_images.cpp), no image writing, external images not read by tinygltf (raylab's loadImage reads them, with
// its checks). The implementation is compiled once, in gltf_tinygltf.cpp.
#pragma once

#ifndef TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE
#endif
#ifndef TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#endif
#ifndef TINYGLTF_NO_EXTERNAL_IMAGE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#endif

#include <tiny_gltf.h>
