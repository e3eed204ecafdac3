cmake_minimum_required(VERSION 3.25)
project(Bagnold VERSION 0.1.0 DESCRIPTION "DEM engine and validation suite for rapid granular flows" LANGUAGES C CXX)

# ---- options ---------------------------------------------------------------
option(BAGNOLD_NATIVE   "Tune for the build machine (-march=native); binaries may not run on other CPUs" OFF)
option(BAGNOLD_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(BAGNOLD_TESTS    "Build the GoogleTest suite" ON)
option(BAGNOLD_BENCH    "Build the Google Benchmark targets" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Release: -O3 for the x86-64 baseline, so a binary built here runs on any x86-64 CPU (CI and
# users may differ from the build machine). BAGNOLD_NATIVE adds -march=native for local speed.
# No -ffast-math: the tests compare trajectories bit for bit and rely on IEEE NaN checks.
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
add_compile_options(-Wall -Wextra -Wpedantic)
if(BAGNOLD_NATIVE)
  add_compile_options(-march=native)
endif()
if(BAGNOLD_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# ---- dependencies (all from Debian packages; see engine/scripts/install_deps.sh) ----
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(GSL REQUIRED)
find_package(Threads REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

add_subdirectory(engine)

if(BAGNOLD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
