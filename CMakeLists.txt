cmake_minimum_required(VERSION 3.22)
project(vggt_edge VERSION 0.1.0 LANGUAGES CXX)

# vggt-edge: VGGT on Vulkan compute. One CMake library per src/ folder so the
# dependency graph reads from the build files:
#   runtime <- ops <- model <- select, quant, profile <- cli ;  io, eval, view are host-only.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(VGGT_EDGE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(VGGT_EDGE_WERROR "Treat compiler warnings as errors" ON)

# Vulkan structs are written `VkFooInfo info{VK_STRUCTURE_TYPE_FOO_INFO};` (the rest
# zero-initialised by the language), which -Wmissing-field-initializers flags.
add_compile_options(-Wall -Wextra -Wno-missing-field-initializers)
# GCC 12 reports false -Wrestrict positives inside std::string concatenation at -O3
# (GCC bug 105651); the warning is off for that compiler only.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  add_compile_options(-Wno-restrict)
endif()
if(VGGT_EDGE_WERROR)
  add_compile_options(-Werror)
endif()
# Release builds target the build machine's baseline x86-64 (no -march=native):
# the binary must run on the CI machine and the user's alike.

# Fuzzing (tests/fuzz, tools/fuzz.sh): libFuzzer targets for the file parsers. Every library is
# then instrumented for coverage and checked by ASan + UBSan; UBSan stops at the first report
# (-fno-sanitize-recover) so undefined behaviour is a finding, not a log line. Programs link
# the sanitizer runtimes; the fuzz targets add libFuzzer's main (tests/fuzz/CMakeLists.txt).
option(VGGT_EDGE_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; instruments everything)" OFF)
if(VGGT_EDGE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "VGGT_EDGE_FUZZ needs clang (libFuzzer): configure with CXX=clang++")
  endif()
  # _GLIBCXX_ASSERTIONS: bounds-checked operator[] in the standard containers (no ABI change).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -D_GLIBCXX_ASSERTIONS)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Vulkan REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenMP REQUIRED)  # Eigen uses it for the multi-threaded CPU references in benchmarks

find_program(GLSLC glslc REQUIRED)

include(cmake/EmbedShaders.cmake)

add_subdirectory(shaders)
add_subdirectory(src/runtime)
add_subdirectory(src/ops)
add_subdirectory(src/io)
add_subdirectory(src/eval)
add_subdirectory(src/select)
add_subdirectory(src/model)
add_subdirectory(src/quant)
add_subdirectory(src/profile)  # profiler issue: `vggt-edge profile`
add_subdirectory(src/view)  # viewer issue: `vggt-edge view`, `reconstruct --view`
add_subdirectory(src/pipeline)  # --- main job issue ---: `reconstruct`, `demo`
add_subdirectory(src/cli)
add_subdirectory(tools)

if(VGGT_EDGE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(VGGT_EDGE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
