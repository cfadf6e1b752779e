cmake_minimum_required(VERSION 3.20)
file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/VERSION" SILO_VERSION LIMIT_COUNT 1)
project(silo VERSION ${SILO_VERSION} LANGUAGES CXX)

# Tests, tools and fuzzers default on only when silo is the top-level project
# (doctest's MAIN_PROJECT / {fmt}'s FMT_MASTER_PROJECT pattern).
set(SILO_MAIN_PROJECT OFF)
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(SILO_MAIN_PROJECT ON)
endif()
option(SILO_BUILD_TESTS "Build the doctest suite" ${SILO_MAIN_PROJECT})
option(SILO_BUILD_TOOLS "Build the command-line tools" ${SILO_MAIN_PROJECT})
option(SILO_BUILD_FUZZ "Build the fuzz harnesses (replay mode unless SILO_FUZZ_ENGINE=libfuzzer)" ${SILO_MAIN_PROJECT})
set(SILO_FUZZ_ENGINE "replay" CACHE STRING "replay or libfuzzer")
set_property(CACHE SILO_FUZZ_ENGINE PROPERTY STRINGS replay libfuzzer)
option(SILO_INSTALL "Install rules: headers, silo_formats, tools, CMake and pkg-config files" ${SILO_MAIN_PROJECT})
option(SILO_WARNINGS_AS_ERRORS "Treat warnings as errors" OFF)
set(SILO_SANITIZE "" CACHE STRING "Sanitizers for every silo target, e.g. address;undefined")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
include(GNUInstallDirs) # before the targets: their install include dir is CMAKE_INSTALL_INCLUDEDIR

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
# glTF export (formats/src/gltf_export.cpp): only tinygltf's header is used;
# formats/src/third_party_impl.cpp compiles its implementation with the
# project's stb.  Debian's libtinygltf.so is not linked: it brings a second stb
# (libstb.so).  The implementation needs nlohmann_json.
find_path(SILO_TINYGLTF_INCLUDE_DIR tiny_gltf.h REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# Lines of a list file (path relative to the source dir), without blanks and
# '#' comments.  Meson reads the same files the same way (meson.build).
function(silo_read_lines out path)
  # Re-run CMake when the list changes (others append to the lists).
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${path}")
  file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/${path}" lines)
  set(result "")
  foreach(l IN LISTS lines)
    string(STRIP "${l}" l)
    if(l STREQUAL "" OR l MATCHES "^#")
      continue()
    endif()
    list(APPEND result "${l}")
  endforeach()
  set(${out} "${result}" PARENT_SCOPE)
endfunction()
function(silo_read_list out file)
  silo_read_lines(result "lists/${file}")
  set(${out} "${result}" PARENT_SCOPE)
endfunction()

set(SILO_WARNING_FLAGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_GREATER_EQUAL 12
   AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  # GCC 12 false positive on `"literal" + std::string(...)` at -O2 and above
  # (GCC bug 105329, fixed in 13).  Same rule in meson.build.
  list(APPEND SILO_WARNING_FLAGS -Wno-restrict)
endif()
if(SILO_WARNINGS_AS_ERRORS)
  list(APPEND SILO_WARNING_FLAGS -Werror)
endif()

# Sanitizer and fuzzer instrumentation for every target of this project (set
# before the targets; directory-scoped, so a parent project is not affected).
if(NOT SILO_FUZZ_ENGINE MATCHES "^(replay|libfuzzer)$")
  message(FATAL_ERROR "SILO_FUZZ_ENGINE must be replay or libfuzzer, not '${SILO_FUZZ_ENGINE}'")
endif()
if(SILO_SANITIZE)
  list(JOIN SILO_SANITIZE "," silo_sanitizers)
  add_compile_options(-fsanitize=${silo_sanitizers} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${silo_sanitizers})
endif()
if(SILO_BUILD_FUZZ AND SILO_FUZZ_ENGINE STREQUAL "libfuzzer")
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SILO_FUZZ_ENGINE=libfuzzer needs clang (-DCMAKE_CXX_COMPILER=clang++)")
  endif()
  # Coverage instrumentation on everything (so the parsers guide the fuzzer);
  # the fuzzer runtime and its main() are linked into the fuzz targets only.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# --- silo::core: the header-only core -----------------------------------------
add_library(silo_core INTERFACE)
add_library(silo::core ALIAS silo_core)
target_include_directories(silo_core INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(silo_core INTERFACE Eigen3::Eigen)
target_compile_features(silo_core INTERFACE cxx_std_20)

# --- silo::formats: the file-format toolkit (may allocate) --------------------
silo_read_list(SILO_FORMATS_SOURCES formats.txt)
add_library(silo_formats STATIC ${SILO_FORMATS_SOURCES})
add_library(silo::formats ALIAS silo_formats)
target_include_directories(silo_formats PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/formats/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(silo_formats PUBLIC silo_core)
target_include_directories(silo_formats SYSTEM PRIVATE ${SILO_TINYGLTF_INCLUDE_DIR})
# Header-only and used inside the library only: BUILD_INTERFACE keeps it out of
# the exported link interface, so consumers of the installed package need no
# nlohmann_json (CMake 3.26's BUILD_LOCAL_INTERFACE; Debian 12 has 3.25).
target_link_libraries(silo_formats PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
target_compile_options(silo_formats PRIVATE ${SILO_WARNING_FLAGS})

# --- silo::pipeline: the pipeline over a whole clip (allocates once per clip) ------
# The stages of include/silo run in order over one clip, batch or online (clip_tracker.hpp),
# and the track taken to formats/' writers (clip_outputs.hpp).  silo-track is this plus options.
silo_read_list(SILO_PIPELINE_SOURCES pipeline.txt)
add_library(silo_pipeline STATIC ${SILO_PIPELINE_SOURCES})
add_library(silo::pipeline ALIAS silo_pipeline)
target_include_directories(silo_pipeline PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/pipeline/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(silo_pipeline PUBLIC silo_formats)
target_compile_options(silo_pipeline PRIVATE ${SILO_WARNING_FLAGS})

# --- tools ---------------------------------------------------------------------
# Tools go to <build>/tools, which is SILO_TOOLS_DIR in the tests (Meson: the
# same, through tools/meson.build).  The tests run them, so tests imply tools.
if(SILO_BUILD_TESTS AND NOT SILO_BUILD_TOOLS)
  message(STATUS "silo: building the tools anyway, because the tests run them")
  set(SILO_BUILD_TOOLS ON)
endif()
set(SILO_TOOLS_OUTPUT_DIR "${PROJECT_BINARY_DIR}/tools")
# Where the tests find the tools: <build>/tools, or (a cross build run under an emulator) a
# folder of scripts that run each tool through it (scripts/cross-test.sh).
set(SILO_TEST_TOOLS_DIR "${SILO_TOOLS_OUTPUT_DIR}" CACHE PATH "Folder the tests run the tools from")
set(SILO_TOOL_TARGETS "")
if(SILO_BUILD_TOOLS)
  # The tools' option parser (header-only, Debian's libcli11-dev); the library never uses it.
  find_package(CLI11 2 REQUIRED)
  silo_read_list(tool_lines tools.txt)
  foreach(l IN LISTS tool_lines)
    string(REGEX REPLACE "[ \t]+" ";" parts "${l}")
    list(GET parts 0 tool_name)
    list(SUBLIST parts 1 -1 tool_sources) # main.cpp first, then any further sources of the tool
    add_executable(${tool_name} ${tool_sources})
    target_link_libraries(${tool_name} PRIVATE silo_pipeline CLI11::CLI11)
    target_include_directories(${tool_name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tools)
    target_compile_options(${tool_name} PRIVATE ${SILO_WARNING_FLAGS})
    set_target_properties(${tool_name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${SILO_TOOLS_OUTPUT_DIR}")
    list(APPEND SILO_TOOL_TARGETS ${tool_name})
  endforeach()
endif()

# --- tests ---------------------------------------------------------------------
if(SILO_BUILD_TESTS OR SILO_BUILD_FUZZ)
  enable_testing()
endif()
if(SILO_BUILD_TESTS)
  find_package(doctest REQUIRED)
  find_package(nlohmann_json 3 REQUIRED)
  silo_read_list(SILO_TEST_SOURCES tests.txt)
  add_executable(silo-tests ${SILO_TEST_SOURCES})
  target_include_directories(silo-tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  target_include_directories(silo-tests SYSTEM PRIVATE ${SILO_TINYGLTF_INCLUDE_DIR})
  target_link_libraries(silo-tests PRIVATE silo_pipeline doctest::doctest nlohmann_json::nlohmann_json)
  target_compile_options(silo-tests PRIVATE ${SILO_WARNING_FLAGS})
  # Absolute paths, so tests never depend on the working directory.
  target_compile_definitions(silo-tests PRIVATE
    SILO_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
    SILO_TOOLS_DIR="${SILO_TEST_TOOLS_DIR}")
  if(SILO_TOOL_TARGETS)
    add_dependencies(silo-tests ${SILO_TOOL_TARGETS})
  endif()
  add_test(NAME silo-tests COMMAND silo-tests)
  set_tests_properties(silo-tests PROPERTIES TIMEOUT 900)
endif()

# --- fuzz harnesses ----------------------------------------------------------------
# One target per line of fuzz/targets.txt: fuzz_NAME from fuzz/fuzz_NAME.cpp.
# replay: linked with fuzz/replay_main.cpp (any compiler); the test
# fuzz_NAME_corpus runs the seed corpus fuzz/corpus/NAME through it.
# libfuzzer: a real fuzzer (clang, -fsanitize=fuzzer,address,undefined); the
# same test runs the corpus once (-runs=0).  scripts/test.sh --fuzz runs them.
if(SILO_BUILD_FUZZ)
  silo_read_lines(SILO_FUZZ_TARGETS fuzz/targets.txt)
  foreach(name IN LISTS SILO_FUZZ_TARGETS)
    set(target fuzz_${name})
    set(corpus "${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/${name}")
    if(SILO_FUZZ_ENGINE STREQUAL "libfuzzer")
      add_executable(${target} fuzz/${target}.cpp)
      target_link_options(${target} PRIVATE -fsanitize=fuzzer)
      add_test(NAME ${target}_corpus COMMAND ${target} -runs=0 "${corpus}")
    else()
      add_executable(${target} fuzz/${target}.cpp fuzz/replay_main.cpp)
      add_test(NAME ${target}_corpus COMMAND ${target} "${corpus}")
    endif()
    target_link_libraries(${target} PRIVATE silo_formats)
    target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/fuzz)
    target_compile_options(${target} PRIVATE ${SILO_WARNING_FLAGS})
    set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/fuzz")
    set_tests_properties(${target}_corpus PROPERTIES TIMEOUT 300)
  endforeach()
endif()

# --- install: cmake --install BUILD --prefix P -----------------------------------
# P/include/silo (core + silo/io + silo/pipeline), P/lib/libsilo_formats.a, libsilo_pipeline.a,
# P/bin/<tools>, P/lib/cmake/silo (find_package(silo): silo::core, silo::formats, silo::pipeline) and
# P/lib/pkgconfig/silo.pc, silo-formats.pc, silo-pipeline.pc (the same .pc templates as Meson's).
# Everything is relative to P, so --prefix may differ from CMAKE_INSTALL_PREFIX.
# scripts/package-test.sh builds the consumers of tests/package/ against it.
if(SILO_INSTALL)
  include(CMakePackageConfigHelpers)
  set(SILO_CMAKE_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/silo")
  set_target_properties(silo_core PROPERTIES EXPORT_NAME core)
  set_target_properties(silo_formats PROPERTIES EXPORT_NAME formats)
  set_target_properties(silo_pipeline PROPERTIES EXPORT_NAME pipeline)
  install(DIRECTORY include/silo formats/include/silo pipeline/include/silo
          DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}" FILES_MATCHING PATTERN "*.hpp")
  install(TARGETS silo_core silo_formats silo_pipeline EXPORT silo-targets
          ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}") # include dir: the targets' INSTALL_INTERFACE
  install(EXPORT silo-targets NAMESPACE silo:: FILE silo-targets.cmake DESTINATION "${SILO_CMAKE_DIR}")
  configure_package_config_file(cmake/silo-config.cmake.in "${PROJECT_BINARY_DIR}/silo-config.cmake"
    INSTALL_DESTINATION "${SILO_CMAKE_DIR}")
  # 0.x: a minor version may break the API.
  write_basic_package_version_file("${PROJECT_BINARY_DIR}/silo-config-version.cmake"
    COMPATIBILITY SameMinorVersion)
  install(FILES "${PROJECT_BINARY_DIR}/silo-config.cmake" "${PROJECT_BINARY_DIR}/silo-config-version.cmake"
          DESTINATION "${SILO_CMAKE_DIR}")
  if(SILO_TOOL_TARGETS)
    install(TARGETS ${SILO_TOOL_TARGETS} RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
  endif()

  # pkg-config: prefix found from the .pc file's own place (${pcfiledir}), so
  # the files stay right under any install prefix; absolute dirs stay absolute.
  set(SILO_PC_DIR "${CMAKE_INSTALL_LIBDIR}/pkgconfig")
  if(IS_ABSOLUTE "${SILO_PC_DIR}")
    set(SILO_PC_PREFIX "${CMAKE_INSTALL_PREFIX}")
  else()
    file(RELATIVE_PATH silo_up "/p/${SILO_PC_DIR}" "/p")
    string(REGEX REPLACE "/$" "" silo_up "${silo_up}")
    set(SILO_PC_PREFIX "\${pcfiledir}/${silo_up}")
  endif()
  foreach(d IN ITEMS INCLUDEDIR LIBDIR)
    if(IS_ABSOLUTE "${CMAKE_INSTALL_${d}}")
      set(SILO_PC_${d} "${CMAKE_INSTALL_${d}}")
    else()
      set(SILO_PC_${d} "\${prefix}/${CMAKE_INSTALL_${d}}")
    endif()
  endforeach()
  set(SILO_PC_VERSION "${PROJECT_VERSION}")
  foreach(pc IN ITEMS silo silo-formats silo-pipeline)
    configure_file("cmake/${pc}.pc.in" "${PROJECT_BINARY_DIR}/${pc}.pc" @ONLY)
    install(FILES "${PROJECT_BINARY_DIR}/${pc}.pc" DESTINATION "${SILO_PC_DIR}")
  endforeach()
endif()
