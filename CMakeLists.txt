cmake_minimum_required(VERSION 3.16)
project(cacti VERSION 0.1.0 DESCRIPTION "Compressive high-speed video" LANGUAGES CXX)

include(GNUInstallDirs)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(CACTI_BUILD_TESTS "Build the tests" ON)
option(CACTI_BUILD_SAMPLES "Build the sample programs" ON)
option(CACTI_BUILD_PERF "Build the performance harness (perf/, needs Google Benchmark)" ON)
option(CACTI_BUILD_GST_PLUGIN "Build the GStreamer plugin (gst-plugin/)" ON)
option(CACTI_BUILD_PYTHON "Build the Python module (python/, needs pybind11 and the python3 on PATH)" ON)
set(CACTI_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined")
option(CACTI_BUILD_FUZZERS "Build the libFuzzer targets (fuzz/); needs clang" OFF)

set(CACTI_WARNINGS -Wall -Wextra)
if(CACTI_SANITIZE)
  add_compile_options(-fsanitize=${CACTI_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${CACTI_SANITIZE})
endif()

if(CACTI_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "CACTI_BUILD_FUZZERS needs clang (libFuzzer), but the C++ compiler is "
                        "${CMAKE_CXX_COMPILER_ID}; configure with CXX=clang++ in a fresh build folder")
  endif()
  # Coverage instrumentation for everything, the library included, or the fuzzers would be blind
  # inside it; only the fuzz targets themselves link libFuzzer's main().
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

if(CACTI_BUILD_TESTS)
  enable_testing()
endif()

add_subdirectory(modules/cacti)
if(CACTI_BUILD_SAMPLES)
  add_subdirectory(samples)
endif()
if(CACTI_BUILD_PERF)
  add_subdirectory(perf)
endif()
if(CACTI_BUILD_GST_PLUGIN)
  add_subdirectory(gst-plugin)
endif()
# Not under the sanitizers: the Python interpreter is not instrumented, so it cannot load a
# sanitized extension.
if(CACTI_BUILD_PYTHON AND NOT CACTI_SANITIZE)
  add_subdirectory(python)
endif()
# After the plugin: the install test needs to know whether it is built.
if(CACTI_BUILD_TESTS)
  add_subdirectory(test)
endif()
if(CACTI_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

# cpack -G DEB: one package with the library, its headers and CMake/pkg-config files, the samples
# and the plugin. Its dependencies are what dpkg-shlibdeps finds the installed binaries link.
# Configure with -DCMAKE_INSTALL_PREFIX=/usr for a package whose plugin lands in GStreamer's
# system directory (lib/<multiarch>/gstreamer-1.0).
set(CPACK_PACKAGE_NAME cacti)
set(CPACK_PACKAGE_VENDOR "cacti")
set(CPACK_PACKAGE_CONTACT "cacti developers <cacti@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}: the cv::cacti module, samples and GStreamer plugin")
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_PACKAGING_INSTALL_PREFIX ${CMAKE_INSTALL_PREFIX})
include(CPack)
