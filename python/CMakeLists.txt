# The Python module cacti: the compiled part cacti/_cacti (pybind11) beside cacti/*.py, in
# <build>/python, so that PYTHONPATH=<build>/python imports it from the build tree. See
# python/README.md.
# The python3 on PATH is the one the module is for (a virtual environment's, pyenv's or Debian's).
# Under pip (scikit-build-core) the building interpreter is given.
if(NOT Python3_EXECUTABLE)
  find_program(CACTI_PYTHON3 python3 REQUIRED)
  set(Python3_EXECUTABLE ${CACTI_PYTHON3})
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)
pybind11_add_module(_cacti src/cacti_python.cpp)
target_link_libraries(_cacti PRIVATE opencv_cacti)
target_compile_options(_cacti PRIVATE ${CACTI_WARNINGS})
set(cacti_python_dir ${CMAKE_BINARY_DIR}/python/cacti)
set_target_properties(_cacti PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${cacti_python_dir})
# The .py files are copied on every build (copy_if_different), not only when the extension relinks.
file(GLOB cacti_python_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cacti/*.py)
add_custom_target(cacti_python_files ALL
                  COMMAND ${CMAKE_COMMAND} -E make_directory ${cacti_python_dir}
                  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${cacti_python_sources} ${cacti_python_dir}
                  DEPENDS ${cacti_python_sources})

if(SKBUILD)
  # A wheel: the extension and the library it links side by side in the package, found through
  # the extension's RPATH; wheel.packages in pyproject.toml adds the .py files.
  set_target_properties(_cacti PROPERTIES INSTALL_RPATH "$ORIGIN")
  install(TARGETS _cacti opencv_cacti LIBRARY DESTINATION cacti)
endif()

if(CACTI_BUILD_TESTS)
  # The reference the round-trip tests compare with: the same solves in C++.
  add_executable(cacti_python_reference tests/reference.cpp)
  target_link_libraries(cacti_python_reference PRIVATE opencv_cacti)
  target_compile_options(cacti_python_reference PRIVATE ${CACTI_WARNINGS})
  add_test(NAME python.pytest
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_cacti.py)
  set_tests_properties(python.pytest PROPERTIES LABELS python TIMEOUT 600
                       ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;CACTI_PYTHON_REFERENCE=$<TARGET_FILE:cacti_python_reference>;CACTI_TEST_MODELS=${PROJECT_SOURCE_DIR}/modules/cacti/test/models")
  # cacti-batch on a real LocalCluster, against cacti_reconstruct's frames, and on a recording that
  # cactienc and cacticapturelog make.
  if(TARGET cacti_reconstruct AND TARGET gstcacti)
    # A case that outlives faulthandler_timeout prints every thread's stack, so that a hang names
    # its test before ctest's timeout stops the run without one.
    add_test(NAME python.batch
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider -o faulthandler_timeout=240
                     ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_batch.py)
    set_tests_properties(python.batch PROPERTIES LABELS python TIMEOUT 600
                         ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;CACTI_RECONSTRUCT=$<TARGET_FILE:cacti_reconstruct>;GST_PLUGIN_PATH=${CMAKE_BINARY_DIR}/gst-plugin")
  endif()
endif()
