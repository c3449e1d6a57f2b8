find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)

foreach(sample cacti_demo cacti_reconstruct)
  add_executable(${sample} ${sample}.cpp)
  target_link_libraries(${sample} PRIVATE opencv_cacti)
  target_compile_options(${sample} PRIVATE ${CACTI_WARNINGS})
  install(TARGETS ${sample} RUNTIME DESTINATION bin)
endforeach()
