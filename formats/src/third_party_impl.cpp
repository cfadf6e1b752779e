// The one translation unit that compiles the single-file third-party
// libraries (stb_image, stb_image_write).  Everything else includes their
// headers for declarations only.  A later tinygltf export is to use this same
// stb (TINYGLTF_NO_INCLUDE_STB_IMAGE), never a vendored copy.
//
// Warnings are switched off for these headers only: they are not our code.
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wall"
#pragma GCC diagnostic ignored "-Wextra"
#pragma GCC diagnostic ignored "-Wpedantic"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wsign-conversion"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wdouble-promotion"
#pragma GCC diagnostic ignored "-Wcast-qual"
#pragma GCC diagnostic ignored "-Wimplicit-fallthrough"
#endif

// Cap untrusted image sizes (stb's default is 2^24 per side).
#define STBI_MAX_DIMENSIONS (1 << 15)
#define STB_IMAGE_IMPLEMENTATION
#include <stb/stb_image.h>

#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb/stb_image_write.h>

// tinygltf (used by gltf_export.cpp), compiled here instead of linking Debian's
// libtinygltf.so: that library pulls in its own stb (libstb.so), which would
// put a second stb into every program.  This copy uses the stb defined just
// above; the header stays macro-free in every other TU (same class layout).
#if !defined(STBI_INCLUDE_STB_IMAGE_H) || !defined(INCLUDE_STB_IMAGE_WRITE_H)
#error "tinygltf must come after the stb_image and stb_image_write implementations"
#endif
#define TINYGLTF_NO_INCLUDE_STB_IMAGE
#define TINYGLTF_NO_INCLUDE_STB_IMAGE_WRITE
#define TINYGLTF_IMPLEMENTATION
#include <tiny_gltf.h>

#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif
