cmake_minimum_required(VERSION 3.25)
project(sylva VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# C++20: g++ 12 compiles libtorch 1.13's headers in C++20 (checked, docs/DECISIONS.md).
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

option(SYLVA_BUILD_TESTS "Build unit tests" ON)
option(SYLVA_BUILD_BENCH "Build benchmarks" ON)
option(SYLVA_SANITIZE "Build with ASan + UBSan" OFF)
# The Python package (issue 25, python/): on where Debian's pybind11-dev is installed. The module is a
# shared object that links the static sylva libraries, so they are compiled position-independent.
# The interpreter is Debian's /usr/bin/python3 (its numpy and pytest), not a pyenv shim earlier on
# PATH; -DPython_EXECUTABLE=.venv/bin/python builds for another one.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter of the sylva package")
endif()
set(PYBIND11_FINDPYTHON ON)
if(NOT SYLVA_SANITIZE)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
include(CMakeDependentOption)
cmake_dependent_option(SYLVA_BUILD_PYTHON "Build the Python package (python/)" ON "pybind11_FOUND;NOT SYLVA_SANITIZE" OFF)
if(SYLVA_BUILD_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

add_compile_options(-Wall -Wextra)
if(SYLVA_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
include(cmake/SylvaFuzz.cmake)

# Real recorded data lives beside the project (../shared/data); tests skip when it is absent.
set(SYLVA_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "Shared real data")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(TBB REQUIRED)
find_package(embree 3 REQUIRED)
find_package(PNG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
# OpenVDB 10 (Debian) ships only a find module; TBB::tbb is already defined above.
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
find_package(OpenVDB REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs dnn)
# libtorch 1.13 (Debian libtorch-dev, CPU): the traversability network (issue 5), src/learning only.
find_package(Torch REQUIRED CONFIG PATHS /usr/lib/x86_64-linux-gnu/cmake/Torch)

# Debian's FindOpenVDB.cmake sets BUILD_SHARED_LIBS ON as a side effect; sylva's module
# libraries are static (one self-contained binary, link order as declared).
set(BUILD_SHARED_LIBS OFF)

add_subdirectory(src/core)
add_subdirectory(src/io)
add_subdirectory(src/sim)
add_subdirectory(src/eval)
add_subdirectory(src/odometry)
add_subdirectory(src/ros)
add_subdirectory(src/map)
add_subdirectory(src/grid)
add_subdirectory(src/fusion)
add_subdirectory(src/learning)
add_subdirectory(src/viz)
add_subdirectory(src/pipeline)
add_subdirectory(src/navigation)
add_subdirectory(apps/sylva)
add_subdirectory(web)

if(SYLVA_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
# After enable_testing(): python/ adds the pytest suite as the ctest test python_tests.
if(SYLVA_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(SYLVA_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
if(SYLVA_FUZZ)
  add_subdirectory(fuzz)
endif()
