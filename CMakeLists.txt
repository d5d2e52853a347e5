cmake_minimum_required(VERSION 3.25)
project(phasebench VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PHASEBENCH_BUILD_TESTS "Build the GoogleTest suites" ON)
option(PHASEBENCH_BUILD_BENCHMARKS "Build the Google Benchmark suites" ON)

# Debian packages only (scripts/install-deps.sh installs them).
find_package(OpenMP REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
# Eigen hands its large matrix products to the system BLAS (Debian's alternatives select OpenBLAS,
# libopenblas0-pthread): 4x Eigen's own kernels here because OpenBLAS picks AVX2 at run time while
# our binaries are built for baseline x86-64. Defined for every target so Eigen's templates agree.
find_package(BLAS REQUIRED)
add_compile_definitions(EIGEN_USE_BLAS)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
# Image files: the format libraries themselves (OpenImageIO's Debian build drags in 260 shared
# libraries, 0.6 s of start-up for every command).
find_package(OpenEXR 3 REQUIRED)
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc ximgproc)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3f)
find_library(FFTW3F_THREADS_LIB fftw3f_threads REQUIRED)
# LibTorch 1.13 (libtorch-dev): LISTA and FCN training only.
find_package(Torch REQUIRED)
separate_arguments(TORCH_CXX_FLAGS_LIST UNIX_COMMAND "${TORCH_CXX_FLAGS}")

# Warnings for our own targets only.
add_library(phasebench_warnings INTERFACE)
# -Wno-restrict: GCC 12 false positive inside std::string concatenation (GCC bug 105329).
target_compile_options(phasebench_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-restrict
  -Wno-sign-conversion)
# -march is not set: the binaries must run on any x86-64 CI machine.

# Our libraries are shared, so that the LibTorch plugin (apps/torch_plugin.cpp, loaded on first use)
# and the executable share one copy of each library's state (thread count, logger, registry).
set(BUILD_SHARED_LIBS ON)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

set(PHASEBENCH_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set(PHASEBENCH_SHARED_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" CACHE PATH "Read-only shared data")

add_subdirectory(core)
add_subdirectory(metrics)
add_subdirectory(render)
add_subdirectory(simulate)
add_subdirectory(methods)
add_subdirectory(reports)
add_subdirectory(benchmark)  # the harness library always; the Google Benchmark suites when enabled
add_subdirectory(apps)

if(PHASEBENCH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

