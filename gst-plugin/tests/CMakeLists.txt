# GStreamer tests of the plugin: GstHarness unit tests and gst-inspect/gst-launch smoke tests.
pkg_check_modules(GST_CHECK IMPORTED_TARGET gstreamer-check-1.0)
# Each test has its own registry file, so that tests running in parallel do not share one.
set(gst_env
    GST_PLUGIN_PATH_1_0=$<TARGET_FILE_DIR:gstcacti>
    GST_PLUGIN_SYSTEM_PATH_1_0=
    # In-process scanning: the plugin scanner is not instrumented and cannot load a sanitized plugin.
    GST_REGISTRY_FORK=no)
if(GST_CHECK_FOUND)
  add_executable(test_gst_cactidec test_cactidec.cpp)
  target_link_libraries(test_gst_cactidec PRIVATE PkgConfig::GST PkgConfig::GST_CHECK gstcacti_camera opencv_cacti)
  add_dependencies(test_gst_cactidec gstcacti)
  # pnp-dnn's test network (modules/cacti/test/models).
  target_compile_definitions(test_gst_cactidec PRIVATE CACTI_TEST_MODELS="${PROJECT_SOURCE_DIR}/modules/cacti/test/models")
  foreach(case caps-downstream caps-upstream timestamps values calibration missing-mask size-mismatch latency qos
               eos-flush caps-change corrupt-file unsupported-format properties-playing metadata live
               reverse-sweep meta-bit-depth meta-frames-mismatch calibration-measured
               ready-latched timestamps-exact timestamps-no-duration short-buffer
               lambda-negative lambda-each-solver network pool-downstream pool-own residual-none stop-interrupts
               live-latency live-stop)
    add_test(NAME gst.cactidec.${case} COMMAND test_gst_cactidec ${case})
    # The test program ends with gst_deinit(), which frees GStreamer's global allocations, so
    # LeakSanitizer stays on (checked: no report under -DCACTI_SANITIZE=address,undefined).
    set_tests_properties(gst.cactidec.${case} PROPERTIES LABELS gst TIMEOUT 120
                         ENVIRONMENT "${gst_env};GST_REGISTRY_1_0=${CMAKE_CURRENT_BINARY_DIR}/registry-${case}.bin")
  endforeach()
  add_executable(test_gst_cactienc test_cactienc.cpp)
  target_link_libraries(test_gst_cactienc PRIVATE PkgConfig::GST PkgConfig::GST_CHECK opencv_cacti)
  add_dependencies(test_gst_cactienc gstcacti)
  foreach(case timestamps matches-sense sensor-effects-design effects description-size round-trip discont latency
               eos-warning bad-mask-file short-buffer mask-size-once seek-phase pool)
    add_test(NAME gst.cactienc.${case} COMMAND test_gst_cactienc ${case})
    set_tests_properties(gst.cactienc.${case} PROPERTIES LABELS gst TIMEOUT 120
                         ENVIRONMENT "${gst_env};GST_REGISTRY_1_0=${CMAKE_CURRENT_BINARY_DIR}/registry-enc-${case}.bin")
  endforeach()
  # Whole pipelines need the system's plugins too (videotestsrc, fakesink).
  foreach(case unsupported-format live live-latency live-stop)
    set_property(TEST gst.cactidec.${case} APPEND PROPERTY ENVIRONMENT "GST_PLUGIN_SYSTEM_PATH_1_0=${GST_PLUGINS_DIR}")
  endforeach()
  # These two measure a live pipeline against its own reported latency and its own iteration time;
  # a test beside them on the same two cores would be the one measured.
  set_tests_properties(gst.cactidec.live-latency gst.cactidec.live-stop PROPERTIES RUN_SERIAL TRUE)
  # Under the sanitizers, the first in-process scan of the system's plugins into a fresh registry
  # (GST_REGISTRY_FORK=no) leaves one 16 KB g_malloc that LeakSanitizer calls leaked; a second run
  # on the same registry reports nothing (checked with unsupported-format). Leak checking is off
  # for these tests only: memory errors are still checked, and every other gst test, which
  # scans only this plugin, keeps leak checking.
  if(CACTI_SANITIZE)
    foreach(case unsupported-format live live-latency live-stop)
      set_property(TEST gst.cactidec.${case} APPEND PROPERTY ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
    endforeach()
  endif()
  # The V4L2 capture backend against a fake device behind its system-call seam (no V4L2 device here).
  # opencv_cacti only for gst_test_utils.hpp's image helpers.
  add_executable(test_gst_v4l2 test_v4l2.cpp)
  target_link_libraries(test_gst_v4l2 PRIVATE PkgConfig::GST PkgConfig::GST_CHECK gstcacti_camera opencv_cacti)
  set(v4l2_cases open-missing open-denied not-capture formats format-unsupported size-adjusted crop streaming
                 streaming-16bit sequence short-read vanish timeout unlock controls controls-missing
                 software-trigger buffers)
  foreach(case ${v4l2_cases})
    add_test(NAME gst.v4l2.${case} COMMAND test_gst_v4l2 ${case})
    set_tests_properties(gst.v4l2.${case} PROPERTIES LABELS gst TIMEOUT 120
                         ENVIRONMENT "${gst_env};GST_REGISTRY_1_0=${CMAKE_CURRENT_BINARY_DIR}/registry-v4l2-${case}.bin")
  endforeach()
  # The GPIO trigger against a fake line, and libgpiod's real open of a chip that is not there.
  add_executable(test_gst_trigger test_trigger.cpp)
  target_link_libraries(test_gst_trigger PRIVATE PkgConfig::GST PkgConfig::GST_CHECK gstcacti_camera opencv_cacti)
  set(trigger_cases missing-chip pulses active-low busy-line missing-line set-failure release width-zero)
  foreach(case ${trigger_cases})
    add_test(NAME gst.trigger.${case} COMMAND test_gst_trigger ${case})
    set_tests_properties(gst.trigger.${case} PROPERTIES LABELS gst TIMEOUT 120
                         ENVIRONMENT "${gst_env};GST_REGISTRY_1_0=${CMAKE_CURRENT_BINARY_DIR}/registry-trigger-${case}.bin")
  endforeach()
  # cactisrc and cacticamera against Aravis's fake GigE Vision camera. The fake cameras of two tests
  # would both listen on 127.0.0.1's GVCP port, so these run one at a time.
  add_executable(test_gst_cactisrc test_cactisrc.cpp)
  target_link_libraries(test_gst_cactisrc PRIVATE PkgConfig::GST PkgConfig::GST_CHECK gstcacti_camera opencv_cacti)
  add_dependencies(test_gst_cactisrc gstcacti)
  foreach(case one-frame-per-trigger timestamps-bidirectional timestamps-flyback timestamps-free-running
               format-and-region end-to-end
               camera-bin camera-stopped errors gpio-unlock)
    add_test(NAME gst.cactisrc.${case}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_without_net_raw.sh $<TARGET_FILE:test_gst_cactisrc> ${case})
    set_tests_properties(gst.cactisrc.${case} PROPERTIES LABELS gst TIMEOUT 180 RESOURCE_LOCK fake_gv_camera
                         ENVIRONMENT "${gst_env};GST_REGISTRY_1_0=${CMAKE_CURRENT_BINARY_DIR}/registry-src-${case}.bin")
  endforeach()
  # Whole pipelines need the system's plugins (queue, fakesink); under the sanitizers, leak checking
  # is off for them, for the one-time scan of the system's plugins described below.
  foreach(case end-to-end camera-bin camera-stopped gpio-unlock)
    set_property(TEST gst.cactisrc.${case} APPEND PROPERTY ENVIRONMENT "GST_PLUGIN_SYSTEM_PATH_1_0=${GST_PLUGINS_DIR}")
    if(CACTI_SANITIZE)
      set_property(TEST gst.cactisrc.${case} APPEND PROPERTY ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
    endif()
  endforeach()
  # cactisrc as an element with its V4L2 backend behind a fake device and its GPIO trigger behind a
  # fake line: nothing shared between tests, so they may run in parallel. Only this plugin is
  # scanned (no system plugins are needed), which keeps LeakSanitizer on under CACTI_SANITIZE: the
  # first in-process scan of the system's plugins into a fresh registry is what it reports.
  add_executable(test_gst_cactisrc_v4l2 test_cactisrc_v4l2.cpp)
  target_link_libraries(test_gst_cactisrc_v4l2 PRIVATE PkgConfig::GST PkgConfig::GST_CHECK gstcacti_camera opencv_cacti)
  add_dependencies(test_gst_cactisrc_v4l2 gstcacti)
  foreach(case negotiation short-read vanish gpio-per-frame bidirectional-direction missing-device busy-gpio-line
               no-exposure)
    add_test(NAME gst.cactisrc-v4l2.${case} COMMAND test_gst_cactisrc_v4l2 ${case})
    set_tests_properties(gst.cactisrc-v4l2.${case} PROPERTIES LABELS gst TIMEOUT 120
                         ENVIRONMENT "${gst_env};GST_REGISTRY_1_0=${CMAKE_CURRENT_BINARY_DIR}/registry-srcv4l2-${case}.bin")
  endforeach()
else()
  message(STATUS "gst-plugin: gstreamer-check-1.0 not found, the GstHarness tests are not built")
endif()

# The sanitized plugin cannot load into the uninstrumented gst-inspect/gst-launch: skipped there.
if(CACTI_SANITIZE)
  set(gst_sanitized 1)
else()
  set(gst_sanitized 0)
endif()
foreach(case inspect launch round-trip camera camera-bin camera-recording)
  add_test(NAME gst.smoke.${case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/smoke.sh ${case} ${gst_sanitized})
  set_tests_properties(gst.smoke.${case} PROPERTIES LABELS gst SKIP_RETURN_CODE 77 TIMEOUT 120
                       ENVIRONMENT "${gst_env};GST_REGISTRY_1_0=${CMAKE_CURRENT_BINARY_DIR}/registry-${case}.bin")
endforeach()
set_tests_properties(gst.smoke.camera gst.smoke.camera-bin gst.smoke.camera-recording PROPERTIES
                     RESOURCE_LOCK fake_gv_camera)
