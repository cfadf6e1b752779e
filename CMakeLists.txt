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
option(SILO_WARNINGS_AS_ERRORS "Treat warnings as errors" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

function(silo_read_list out file)
  file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/lists/${file}" lines)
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

set(SILO_WARNING_FLAGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(SILO_WARNINGS_AS_ERRORS)
  list(APPEND SILO_WARNING_FLAGS -Werror)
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
target_compile_options(silo_formats PRIVATE ${SILO_WARNING_FLAGS})

# --- tools ---------------------------------------------------------------------
if(SILO_BUILD_TOOLS)
  file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/lists/tools.txt" tool_lines)
  foreach(l IN LISTS tool_lines)
    if(l STREQUAL "" OR l MATCHES "^#")
      continue()
    endif()
    string(REGEX REPLACE "[ \t]+" ";" parts "${l}")
    list(GET parts 0 tool_name)
    list(GET parts 1 tool_main)
    add_executable(${tool_name} ${tool_main})
    target_link_libraries(${tool_name} PRIVATE silo_formats)
    target_include_directories(${tool_name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tools)
    target_compile_options(${tool_name} PRIVATE ${SILO_WARNING_FLAGS})
    set_target_properties(${tool_name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tools)
  endforeach()
endif()

# --- tests ---------------------------------------------------------------------
if(SILO_BUILD_TESTS)
  enable_testing()
  find_package(doctest REQUIRED)
  find_package(nlohmann_json 3 REQUIRED)
  silo_read_list(SILO_TEST_SOURCES tests.txt)
  add_executable(silo-tests ${SILO_TEST_SOURCES})
  target_include_directories(silo-tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  target_link_libraries(silo-tests PRIVATE silo_formats doctest::doctest nlohmann_json::nlohmann_json)
  target_compile_options(silo-tests PRIVATE ${SILO_WARNING_FLAGS})
  # Absolute paths, so tests never depend on the working directory.
  target_compile_definitions(silo-tests PRIVATE
    SILO_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
    SILO_TOOLS_DIR="${CMAKE_BINARY_DIR}/tools")
  add_test(NAME silo-tests COMMAND silo-tests)
endif()
