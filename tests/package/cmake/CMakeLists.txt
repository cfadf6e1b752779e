# A consumer of an installed silo through its CMake package:
#   cmake -S tests/package/cmake -B B -DCMAKE_PREFIX_PATH=PREFIX && cmake --build B
# (scripts/package-test.sh does this against a temporary install).  Builds
# tests/package/main.cpp twice: against silo::core alone (header-only) and
# against silo::formats.
cmake_minimum_required(VERSION 3.20)
project(silo_package_consumer LANGUAGES CXX)

find_package(silo 0.1 REQUIRED)

# C++20 comes from silo::core (its compile features); nothing is set here.
add_executable(consumer_core ../main.cpp)
target_compile_definitions(consumer_core PRIVATE SILO_PACKAGE_CORE_ONLY)
target_link_libraries(consumer_core PRIVATE silo::core)

add_executable(consumer_formats ../main.cpp)
target_link_libraries(consumer_formats PRIVATE silo::formats)

# The batch pipeline example (examples/track-video), built against the installed silo::pipeline
# as an application builds it; scripts/package-test.sh passes its source and compares its files
# with the installed silo-track's.
if(SILO_TRACK_VIDEO_SOURCE)
  add_executable(track_video ${SILO_TRACK_VIDEO_SOURCE})
  target_link_libraries(track_video PRIVATE silo::pipeline)
endif()
