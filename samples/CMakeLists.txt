find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)

set(cacti_samples cacti_demo cacti_reconstruct cacti_benchmark cacti_train_dictionary cacti_simulate cacti_mask_study cacti_pt_sweep cacti_design_mask cacti_calibrate cacti_calibration_trials)

file(RELATIVE_PATH cacti_bin_to_lib /prefix/${CMAKE_INSTALL_BINDIR} /prefix/${CMAKE_INSTALL_LIBDIR})
foreach(sample ${cacti_samples})
  add_executable(${sample} ${sample}.cpp)
  target_link_libraries(${sample} PRIVATE opencv_cacti)
  target_compile_options(${sample} PRIVATE ${CACTI_WARNINGS})
  # Installed, they find the library beside them in the prefix, whatever the prefix.
  set_target_properties(${sample} PROPERTIES INSTALL_RPATH "$ORIGIN/${cacti_bin_to_lib}")
  install(TARGETS ${sample} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endforeach()
