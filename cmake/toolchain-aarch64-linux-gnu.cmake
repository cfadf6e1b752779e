# CMake toolchain: cross-build silo for 64-bit ARM Linux with Debian 12's
# g++-aarch64-linux-gnu, statically linked so qemu-aarch64 (Debian qemu-user)
# runs the binaries without an ARM sysroot.  scripts/cross-test.sh uses it:
#
#   cmake -S . -B build-aarch64 -G Ninja -DCMAKE_BUILD_TYPE=Release \
#         -DCMAKE_TOOLCHAIN_FILE=cmake/toolchain-aarch64-linux-gnu.cmake
#
# The dependencies are header-only (Eigen, doctest, nlohmann_json, tinygltf,
# stb), so the host's Debian packages serve the cross build too.  Their headers
# live in /usr/include beside the host's C library, which must not be seen by
# the cross compiler, so this file links just those headers, and copies their
# CMake package files, into <build>/cross-deps, the only extra place the cross
# build searches.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)

set(silo_cross_deps "${CMAKE_BINARY_DIR}/cross-deps")
# Every run fills in what is missing, so a build folder made before a dependency was added
# gets it too.
file(MAKE_DIRECTORY "${silo_cross_deps}/include")
foreach(h IN ITEMS eigen3 doctest nlohmann stb tiny_gltf.h CLI)
  if(EXISTS "/usr/include/${h}" AND NOT EXISTS "${silo_cross_deps}/include/${h}")
    file(CREATE_LINK "/usr/include/${h}" "${silo_cross_deps}/include/${h}" SYMBOLIC)
  endif()
endforeach()
# Package files, at the same place relative to their prefix, so their include directories
# resolve to cross-deps/include.
foreach(d IN ITEMS share/eigen3/cmake lib/cmake/doctest share/cmake/nlohmann_json share/cmake/CLI11)
  if(EXISTS "/usr/${d}" AND NOT EXISTS "${silo_cross_deps}/${d}")
    file(COPY "/usr/${d}/" DESTINATION "${silo_cross_deps}/${d}")
  endif()
endforeach()

set(CMAKE_FIND_ROOT_PATH /usr/aarch64-linux-gnu "${silo_cross_deps}")
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
set(CMAKE_PREFIX_PATH "${silo_cross_deps}")
# stb is included as <stb/...> without a find step: the cross-deps headers are a system directory.
# -ffp-contract=off: GCC fuses a * b + c into one fmadd (one rounding, not two) on aarch64 by
# default, even with -std=c++20; x86-64 without -march has no FMA.  Off, both round every
# product and sum alike, so the tracks agree bit for bit (scripts/cross-test.sh checks it).
# -U__ARM_FEATURE_FMA: Eigen's NEON code calls fused multiply-adds (vfmaq) when the target has
# them, which -ffp-contract cannot reach; without the macro it uses vmlaq, a multiply then an add.
set(CMAKE_CXX_FLAGS_INIT "-isystem ${silo_cross_deps}/include -ffp-contract=off -U__ARM_FEATURE_FMA")
# -O2, not -O3, for Release: Debian 12's aarch64 GCC 12.2 stops with an internal compiler error
# (vect_transform_reduction) on tests/features/turning_angle_test.cpp at -O3.  Without
# -ffast-math neither level reorders floating-point arithmetic, so results do not change.
set(CMAKE_CXX_FLAGS_RELEASE_INIT "-O2 -DNDEBUG")
set(CMAKE_EXE_LINKER_FLAGS_INIT "-static")
# Run the tests' tools through the emulator (scripts/cross-test.sh writes the wrappers).
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64)
