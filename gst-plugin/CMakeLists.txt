# The GStreamer plugin "cacti" (libgstcacti.so): cactienc, cactidec, cactisrc, cacticamera and
# cacticapturelog.
# See doc/gstreamer.md and doc/camera.md.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(GST IMPORTED_TARGET gstreamer-1.0 gstreamer-base-1.0 gstreamer-video-1.0)
endif()
if(NOT GST_FOUND)
  message(STATUS "gst-plugin: GStreamer development files not found, the plugin is not built")
  return()
endif()
pkg_get_variable(GST_PLUGINS_DIR gstreamer-1.0 pluginsdir)
# Where `cmake --install` puts the plugin: relative paths are inside the install prefix. The
# default suits any prefix; GStreamer finds a plugin outside its system directory
# (${GST_PLUGINS_DIR}) through GST_PLUGIN_PATH. The .deb built with prefix /usr lands in the
# system directory.
set(CACTI_GST_PLUGIN_DIR ${CMAKE_INSTALL_LIBDIR}/gstreamer-1.0 CACHE STRING
    "Install directory of the GStreamer plugin (relative: inside the install prefix)")
# The camera source needs Aravis 0.8 and libgpiod 1.x (scripts/install-deps.sh installs both).
pkg_check_modules(CAMERA IMPORTED_TARGET aravis-0.8 libgpiod<2)
if(NOT CAMERA_FOUND)
  message(FATAL_ERROR "gst-plugin: cactisrc needs aravis-0.8 and libgpiod 1.x; run scripts/install-deps.sh, "
                      "or configure with -DCACTI_BUILD_GST_PLUGIN=OFF")
endif()

# The camera's parts (capture backends, triggers, the capture meta), in a static library so that
# the tests can drive them with fakes behind the same interfaces.
add_library(gstcacti_camera STATIC
            gstcacticapture.h gstcacticapturemeta.cpp gstcacticapturemeta.h
            gstcactiaravis.cpp gstcactiaravis.h gstcactiv4l2.cpp gstcactiv4l2.h
            gstcactitrigger.cpp gstcactitrigger.h gstcactigpio.cpp)
set_target_properties(gstcacti_camera PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(gstcacti_camera PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gstcacti_camera PUBLIC PkgConfig::GST PkgConfig::CAMERA)
target_compile_options(gstcacti_camera PRIVATE ${CACTI_WARNINGS})

add_library(gstcacti MODULE gstcacti.cpp gstcactidec.cpp gstcactidec.h gstcactienc.cpp gstcactienc.h
                            gstcactimask.cpp gstcactimask.h gstcacticaps.cpp gstcacticaps.h
                            gstcactipool.cpp gstcactipool.h
                            gstcactisrc.cpp gstcactisrc.h gstcacticamera.cpp gstcacticamera.h
                            gstcacticapturelog.cpp gstcacticapturelog.h)
target_link_libraries(gstcacti PRIVATE PkgConfig::GST gstcacti_camera opencv_cacti)
target_compile_definitions(gstcacti PRIVATE PACKAGE="cacti" VERSION="${PROJECT_VERSION}"
                                            GST_PACKAGE_NAME="cacti" GST_PACKAGE_ORIGIN="Unknown package origin")
target_compile_options(gstcacti PRIVATE ${CACTI_WARNINGS})
# Load from the build tree with GST_PLUGIN_PATH=<build>/gst-plugin.
set_target_properties(gstcacti PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
# Installed, the plugin finds libopencv_cacti in the prefix's library directory.
if(IS_ABSOLUTE "${CACTI_GST_PLUGIN_DIR}")
  set(cacti_plugin_rpath "${CMAKE_INSTALL_FULL_LIBDIR}")
else()
  file(RELATIVE_PATH cacti_plugin_to_lib /prefix/${CACTI_GST_PLUGIN_DIR} /prefix/${CMAKE_INSTALL_LIBDIR})
  string(REGEX REPLACE "/$" "" cacti_plugin_to_lib "${cacti_plugin_to_lib}")
  set(cacti_plugin_rpath "$ORIGIN/${cacti_plugin_to_lib}")
endif()
set_target_properties(gstcacti PROPERTIES INSTALL_RPATH "${cacti_plugin_rpath}")
install(TARGETS gstcacti LIBRARY DESTINATION ${CACTI_GST_PLUGIN_DIR})

if(CACTI_BUILD_TESTS)
  add_subdirectory(tests)
endif()
