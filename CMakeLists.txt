cmake_minimum_required(VERSION 3.25)
project(easecam VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

# Warnings are errors in the project's presets (CMakePresets.json) and so in CI; a plain
# `cmake -DCMAKE_BUILD_TYPE=Release` (a user, a packager, another compiler) only prints them.
option(EASECAM_WERROR "Treat build warnings as errors" OFF)
option(EASECAM_BUILD_TESTS "Build the CppUTest suites and benchmarks" ON)
option(EASECAM_BUILD_HOST "Build the host tool (needs CLI11, nlohmann-json, Eigen)" ON)
set(EASECAM_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined")
option(EASECAM_BUILD_FUZZ "Build the libFuzzer targets of tests/fuzz (needs clang; see docs/reliability.md)" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(EasecamWarnings)

if(EASECAM_SANITIZE)
  add_compile_options(-fsanitize=${EASECAM_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${EASECAM_SANITIZE})
endif()

if(EASECAM_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "EASECAM_BUILD_FUZZ needs clang (libFuzzer): use the 'fuzz' preset")
  endif()
  # Coverage instrumentation everywhere; only the fuzz targets link libFuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

if(EASECAM_BUILD_TESTS)
  enable_testing()
endif()

add_subdirectory(algo)
add_subdirectory(common)
add_subdirectory(hal)
add_subdirectory(firmware)
if(EASECAM_BUILD_HOST)
  add_subdirectory(host_tool)
endif()
add_subdirectory(board)  # after the programs it packages
if(EASECAM_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(EASECAM_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
