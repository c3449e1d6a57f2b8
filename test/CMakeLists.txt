# End-to-end tests of the sample programs (the module's unit tests live in modules/cacti/test).
# The drop40 case runs only where the benchmark scene sits beside the checkout (../shared/data).
set(cacti_bin_dir ${CMAKE_BINARY_DIR}/samples)
get_filename_component(cacti_shared_data ${CMAKE_SOURCE_DIR}/../shared/data ABSOLUTE)
foreach(case demo reconstruct-scene reconstruct-coded help bad-input benchmark mask-study pt-sweep drop40 design-mask calibrate calibration-trials simulate simulate-bad-input strict-options not-applicable one-line-errors params-file network open-count)
  add_test(NAME cli.${case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_tests.sh ${case} ${cacti_bin_dir} ${cacti_shared_data})
  set_tests_properties(cli.${case} PROPERTIES LABELS cli SKIP_RETURN_CODE 77 TIMEOUT 300)
endforeach()

# The installed package as another project uses it (test/install_test.sh). Not in sanitizer builds:
# a consumer built without the sanitizers cannot load a sanitized library, nor gst-inspect-1.0 a
# sanitized plugin; the Release run covers it.
if(NOT CACTI_SANITIZE AND CACTI_BUILD_SAMPLES AND TARGET gstcacti)
  add_test(NAME install.package COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
  set_tests_properties(install.package PROPERTIES LABELS install TIMEOUT 600)
endif()
