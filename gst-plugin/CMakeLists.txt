# The GStreamer plugin "cacti" (libgstcacti.so): cactienc and cactidec. See doc/gstreamer.md.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(GST IMPORTED_TARGET gstreamer-1.0 gstreamer-base-1.0 gstreamer-video-1.0)
endif()
if(NOT GST_FOUND)
  message(STATUS "gst-plugin: GStreamer development files not found, the plugin is not built")
  return()
endif()
pkg_get_variable(GST_PLUGINS_DIR gstreamer-1.0 pluginsdir)

add_library(gstcacti MODULE gstcacti.cpp gstcactidec.cpp gstcactidec.h gstcactienc.cpp gstcactienc.h
                            gstcactimask.cpp gstcactimask.h gstcacticaps.cpp gstcacticaps.h)
target_link_libraries(gstcacti PRIVATE PkgConfig::GST opencv_cacti)
target_compile_definitions(gstcacti PRIVATE PACKAGE="cacti" VERSION="${PROJECT_VERSION}"
                                            GST_PACKAGE_NAME="cacti" GST_PACKAGE_ORIGIN="https://github.com/")
target_compile_options(gstcacti PRIVATE ${CACTI_WARNINGS})
# Load from the build tree with GST_PLUGIN_PATH=<build>/gst-plugin.
set_target_properties(gstcacti PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
install(TARGETS gstcacti LIBRARY DESTINATION ${GST_PLUGINS_DIR})

if(CACTI_BUILD_TESTS)
  add_subdirectory(tests)
endif()
