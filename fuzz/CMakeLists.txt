# libFuzzer targets for cacti's text readers; see README.md. Enabled by CACTI_BUILD_FUZZERS, which
# has already checked for clang and instrumented the library for coverage.
set(cacti_fuzzers mask_yaml calibration_yaml simulation_yaml scene_folder solver_parameters)
foreach(name IN LISTS cacti_fuzzers)
  add_executable(fuzz_${name} fuzz_${name}.cpp fuzz_common.hpp)
  target_link_libraries(fuzz_${name} PRIVATE opencv_cacti)
  target_compile_options(fuzz_${name} PRIVATE ${CACTI_WARNINGS})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endforeach()
