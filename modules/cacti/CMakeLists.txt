# cv::cacti, an opencv_contrib-style module.
#
# Two modes:
#  - inside an OpenCV source build (OPENCV_EXTRA_MODULES_PATH=<this repo>/modules), the usual
#    ocv_define_module, with OpenCV's own test and perf frameworks;
#  - standalone (the default here), a plain library against an installed OpenCV (Debian's 4.6),
#    tested with GoogleTest directly, since Debian ships no opencv_ts.

# dnn runs DnnDenoiser's networks.
set(CACTI_DEPS opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio opencv_quality opencv_dnn)
include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_dictionaries.cmake)
cacti_embed_dictionaries(cacti_embedded_sources)

# What the library needs in both modes: its compile flags, Ceres for the calibration fit,
# libmatio for the benchmark's .mat scenes and Eigen for DeSCI. The link signature follows the mode's own
# (ocv_target_link_libraries inside OpenCV's build).
macro(cacti_configure_library target)
  # sqrt must not set errno, or GCC will not vectorise the TV and norm loops. Nothing here reads errno.
  target_compile_options(${target} PRIVATE -fno-math-errno)
  # Ceres fits the mask geometry in calibration. It stays private: no public header includes it,
  # and without it the calibration fit still exists and says that it needs Ceres.
  find_package(Ceres QUIET)
  find_package(PkgConfig REQUIRED)
  # libmatio reads the video-SCI benchmark's MATLAB files (Scene::loadMat), level 5 and, through
  # HDF5, 7.3.
  pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
  # Eigen's symmetric eigensolver shrinks DeSCI's patch groups. Header-only, and private too.
  find_package(Eigen3 3.3 REQUIRED NO_MODULE)
  set(cacti_private_libs PkgConfig::MATIO Eigen3::Eigen)
  if(Ceres_FOUND)
    list(APPEND cacti_private_libs Ceres::ceres)
    target_compile_definitions(${target} PRIVATE CACTI_HAVE_CERES)
    message(STATUS "cacti: calibration fit with Ceres ${Ceres_VERSION}")
  else()
    message(STATUS "cacti: Ceres not found; fitMaskGeometry() will throw StsNotImplemented")
  endif()
  if(DEFINED OPENCV_INITIAL_PASS)
    ocv_target_link_libraries(${target} PRIVATE ${cacti_private_libs})
  else()
    target_link_libraries(${target} PRIVATE ${cacti_private_libs})
  endif()
endmacro()

if(DEFINED OPENCV_INITIAL_PASS)
  set(the_description "Coded aperture compressive temporal imaging (compressive high-speed video)")
  ocv_define_module(cacti ${CACTI_DEPS} WRAP python)
  target_sources(${the_module} PRIVATE ${cacti_embedded_sources})
  cacti_configure_library(${the_module})
  return()
endif()

find_package(OpenCV 4.5 REQUIRED COMPONENTS core imgproc imgcodecs videoio quality dnn)

file(GLOB cacti_sources CONFIGURE_DEPENDS src/*.cpp)
file(GLOB cacti_headers CONFIGURE_DEPENDS include/opencv2/*.hpp include/opencv2/cacti/*.hpp)
add_library(opencv_cacti SHARED ${cacti_sources} ${cacti_headers} ${cacti_embedded_sources})
target_include_directories(opencv_cacti
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include/opencv4>
  PRIVATE src)
target_link_libraries(opencv_cacti PUBLIC ${CACTI_DEPS})
# CVAPI_EXPORTS makes CV_EXPORTS mean "visible"; everything else stays hidden.
target_compile_definitions(opencv_cacti PRIVATE CVAPI_EXPORTS)
set_target_properties(opencv_cacti PROPERTIES
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
# A wheel cannot hold symbolic links: there the library is one file, libopencv_cacti.so.
if(NOT SKBUILD)
  set_target_properties(opencv_cacti PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
endif()
cacti_configure_library(opencv_cacti)
target_compile_options(opencv_cacti PRIVATE ${CACTI_WARNINGS})

# (In a wheel, python/CMakeLists.txt installs the library into the package instead.)
if(NOT SKBUILD)
  # The installed package: the library and headers (beside OpenCV's own, under include/opencv4),
  # cactiConfig.cmake with the imported target cacti::opencv_cacti, and cacti.pc. Both files find
  # their prefix relative to where they are, so an installed tree can be moved.
  install(TARGETS opencv_cacti EXPORT cactiTargets
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/opencv4)
  install(DIRECTORY include/opencv2 DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/opencv4)
  set(cacti_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/cacti)
  install(EXPORT cactiTargets NAMESPACE cacti:: DESTINATION ${cacti_cmake_dir})
  include(CMakePackageConfigHelpers)
  string(REPLACE "opencv_" "" cacti_opencv_components "${CACTI_DEPS}")
  configure_package_config_file(cmake/cactiConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/cactiConfig.cmake
                                INSTALL_DESTINATION ${cacti_cmake_dir})
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/cactiConfigVersion.cmake
                                   COMPATIBILITY SameMinorVersion)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/cactiConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/cactiConfigVersion.cmake
          DESTINATION ${cacti_cmake_dir})
  file(RELATIVE_PATH cacti_pc_to_prefix /prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig /prefix)
  string(REGEX REPLACE "/$" "" cacti_pc_to_prefix "${cacti_pc_to_prefix}")
  configure_file(cmake/cacti.pc.in ${CMAKE_CURRENT_BINARY_DIR}/cacti.pc @ONLY)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/cacti.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
endif()

if(CACTI_BUILD_TESTS)
  find_package(GTest REQUIRED)
  file(GLOB cacti_tests CONFIGURE_DEPENDS test/*.cpp)
  add_executable(opencv_test_cacti ${cacti_tests})
  # The .mat tests write their files with libmatio itself.
  target_link_libraries(opencv_test_cacti PRIVATE opencv_cacti GTest::gtest GTest::gtest_main PkgConfig::MATIO)
  target_compile_options(opencv_test_cacti PRIVATE ${CACTI_WARNINGS})
  # The small networks DnnDenoiser's tests load (test/models/make_test_models.py writes them).
  target_compile_definitions(opencv_test_cacti PRIVATE CACTI_TEST_MODELS="${CMAKE_CURRENT_SOURCE_DIR}/test/models")
  if(Ceres_FOUND)
    # The tests check the fit with Ceres, and its clear refusal without.
    target_compile_definitions(opencv_test_cacti PRIVATE CACTI_HAVE_CERES)
  endif()
  include(GoogleTest)
  gtest_discover_tests(opencv_test_cacti DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
  # The networks in test/models are what their script writes, byte for byte.
  find_package(Python3 COMPONENTS Interpreter REQUIRED)
  add_test(NAME unit.test-models-regenerate
           COMMAND bash -c "d=$(mktemp -d) && \"$0\" \"$1/make_test_models.py\" \"$d\" && for f in \"$1\"/*.onnx; do cmp \"$f\" \"$d/$(basename \"$f\")\" || exit 1; done; rm -rf \"$d\""
                   ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test/models)
  set_tests_properties(unit.test-models-regenerate PROPERTIES LABELS unit)
  # The stability suite: every registered solver on the hard cases of doc/stability.md.
  add_executable(opencv_test_cacti_stability test/stability/test_stability.cpp)
  target_link_libraries(opencv_test_cacti_stability PRIVATE opencv_cacti GTest::gtest GTest::gtest_main)
  target_compile_options(opencv_test_cacti_stability PRIVATE ${CACTI_WARNINGS})
  target_compile_definitions(opencv_test_cacti_stability PRIVATE CACTI_TEST_MODELS="${CMAKE_CURRENT_SOURCE_DIR}/test/models")
  gtest_discover_tests(opencv_test_cacti_stability DISCOVERY_TIMEOUT 60 TEST_PREFIX "stab."
                       PROPERTIES LABELS stability)
endif()
