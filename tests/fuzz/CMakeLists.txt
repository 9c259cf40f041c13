# The libFuzzer targets (docs/fuzzing.md): one executable bin/fuzz_<name> per fuzz_<name>.cpp, linked
# with only the libraries it needs; its seed corpus is corpus/<name>/. `fuzz_targets` builds them all
# (make fuzz, make test: tests/fuzz/run.sh runs them).
add_custom_target(fuzz_targets)

function(uvswarm_fuzz_target name)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE ${ARGN})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
  add_dependencies(fuzz_targets fuzz_${name})
endfunction()

uvswarm_fuzz_target(scenario uvswarm_sim)
uvswarm_fuzz_target(family uvswarm_sim)
uvswarm_fuzz_target(ocam uvswarm_uvdar)
uvswarm_fuzz_target(led_layout uvswarm_uvdar)
uvswarm_fuzz_target(airframe uvswarm_flight)
uvswarm_fuzz_target(detector uvswarm_uvdar)
uvswarm_fuzz_target(blink_decoder uvswarm_uvdar)
uvswarm_fuzz_target(extraction uvswarm_lidar)

# The ROS 1 message conversions: only where ROS 1 is found (src/ros/detect.cmake) and built.
if(UVSWARM_ROS)
  uvswarm_fuzz_target(ros_convert uvswarm_sim uvswarm_ros_deps)
  target_include_directories(fuzz_ros_convert PRIVATE ${PROJECT_SOURCE_DIR}/src/ros)
endif()
