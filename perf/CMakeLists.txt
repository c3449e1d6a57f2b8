# The performance harness (Google Benchmark): a program to run by hand, see README.md. Only its
# smoke test is part of ctest, and that checks that it runs, not how fast.
find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(STATUS "cacti: Google Benchmark not found (Debian: libbenchmark-dev); perf/cacti_perf is not built")
  return()
endif()

add_executable(cacti_perf perf_cacti.cpp)
target_link_libraries(cacti_perf PRIVATE opencv_cacti benchmark::benchmark)
target_compile_options(cacti_perf PRIVATE ${CACTI_WARNINGS})

if(CACTI_BUILD_TESTS)
  add_test(NAME perf.smoke COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/smoke_test.sh $<TARGET_FILE:cacti_perf>)
  set_tests_properties(perf.smoke PROPERTIES LABELS perf TIMEOUT 120)
endif()
