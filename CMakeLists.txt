cmake_minimum_required(VERSION 3.25)
project(pif VERSION 0.1.0 LANGUAGES CXX)

# pif: image-based relighting capture system (see README.md and docs/).
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PIF_CORE_ONLY "Build only the Eigen-only pif core (layering check)" OFF)
option(PIF_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(PIF_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(PIF_BENCHMARKS "Build Google Benchmark targets" ON)
option(PIF_SLOW_TESTS "Build the tests labelled slow (the sanitizer build leaves them out)" ON)
option(PIF_APPS "Build the pif command and its tests (the sanitizer build covers the libraries)" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(PifHelpers)

add_compile_options(-Wall -Wextra -Wno-unused-parameter)
if(PIF_SANITIZE OR PIF_FUZZ)
  # Eigen turns its malloc-is-aligned assumption off under ASan (__SANITIZE_ADDRESS__) and then frees
  # with its own offset scheme; Debian's libceres.a was built without ASan, so Eigen objects
  # allocated in Ceres and freed here (ceres::GradientChecker results) would be freed wrongly.
  # glibc's and ASan's malloc both return 16-byte aligned memory on x86-64, so keep the assumption.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()
if(PIF_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(PIF_FUZZ)
  # Coverage instrumentation for every library the fuzzers link; the fuzzers add -fsanitize=fuzzer.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
enable_testing()
find_package(GTest REQUIRED)

# Layer 1: the core, Eigen only.
add_subdirectory(pif ${CMAKE_BINARY_DIR}/lib/pif)  # build/pif is the CLI binary
if(PIF_CORE_ONLY)
  return()
endif()

find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs calib3d photo aruco videoio highgui)
# What the libraries and the pif command link. imgcodecs, videoio and highgui pull ~200 more
# shared libraries (GDAL, FFmpeg, GStreamer, Qt: 0.25 s and 60 MB at every start): images go
# through libpng/libjpeg-turbo/libtiff (pif/io/image_codec.h), video and the live window through
# plugins loaded when used; tests may link imgcodecs as an independent reference decoder.
set(PIF_OPENCV_LIBS opencv_core opencv_imgproc opencv_calib3d opencv_photo opencv_aruco)
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)
find_package(TIFF REQUIRED)
find_package(Ceres 2.1 REQUIRED)
find_package(OpenEXR 3.1 REQUIRED)
find_package(zstd REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(Threads REQUIRED)
if(PIF_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBCAMERA IMPORTED_TARGET libcamera)

# Layers 2..6, arrows pointing down.
add_subdirectory(pif/io ${CMAKE_BINARY_DIR}/lib/pif_io)
add_subdirectory(geometry)
add_subdirectory(dataset)
add_subdirectory(synth)
add_subdirectory(calibration)
add_subdirectory(tracker)
add_subdirectory(capture)
add_subdirectory(viewer)
add_subdirectory(eval)
if(PIF_APPS)
  add_subdirectory(apps)
endif()
add_subdirectory(tests)
if(PIF_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(PIF_FUZZ)
  add_subdirectory(fuzz)
endif()
