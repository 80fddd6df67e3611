// Instrumented copies of the header-only parsers that raylab takes from Debian's prebuilt libtinyobjloader and
// libstb: compiled here with the fuzzer's coverage and ASan, linked into the targets ahead of those shared
// libraries (an object library), so that the fuzzer sees into them and ASan checks their memory accesses.
// Same headers as the packaged libraries, so the same code. OpenEXR and pugixml stay prebuilt (uninstrumented).
#define TINYOBJLOADER_IMPLEMENTATION
#include <tiny_obj_loader.h>

#define STB_IMAGE_IMPLEMENTATION
#if __has_include(<stb_image.h>)
#include <stb_image.h>
#else
#include <stb/stb_image.h>
#endif
