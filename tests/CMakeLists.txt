find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per module, from the files of tests/<module>/ (the tree mirrors src/).
function(uvswarm_module_tests module)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_test.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(test_${module} ${sources})
  target_link_libraries(test_${module} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main)
  target_compile_definitions(test_${module} PRIVATE
    UVSWARM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    UVSWARM_CLI="$<TARGET_FILE:uvswarm>")
  gtest_discover_tests(test_${module} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 600)
endfunction()

uvswarm_module_tests(geometry uvswarm_geometry)
uvswarm_module_tests(world uvswarm_world uvswarm_yaml)
uvswarm_module_tests(uvdar uvswarm_uvdar uvswarm_uvdar_sim opencv_core opencv_imgproc opencv_imgcodecs)  # OpenCV: reads the real JPEGs
if(TARGET test_uvdar)
  target_include_directories(test_uvdar SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
endif()
uvswarm_module_tests(swarm uvswarm_swarm)
uvswarm_module_tests(lidar uvswarm_lidar uvswarm_lidar_sim uvswarm_world)  # world: Rng for the scanner's noise
uvswarm_module_tests(flight uvswarm_flight uvswarm_flight_sim)
uvswarm_module_tests(agent uvswarm_agent)
uvswarm_module_tests(sim uvswarm_sim)
uvswarm_module_tests(cli uvswarm_sim nlohmann_json::nlohmann_json uvswarm_cli_view)
if(TARGET test_cli)
  add_dependencies(test_cli uvswarm)
endif()

# ROS 1 (src/ros): its own CMakeLists (ROS libraries, a roscore per test run).
if(UVSWARM_ROS)
  add_subdirectory(ros)
endif()

# tools/report/report.py --quick (the figures and RESULTS.md of `make figures`) into a temporary
# directory, its numbers checked against the run files: tests/tools/report_test.py. Skipped (77) when
# Debian's /usr/bin/python3 lacks matplotlib.
if(EXISTS /usr/bin/python3)
  add_test(NAME tools.report_quick COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/report_test.py
           $<TARGET_FILE:uvswarm>)
  # 43 s in Release; the sanitizers slow every run about sevenfold.
  if(UVSWARM_SANITIZE)
    set(_report_timeout_s 1200)
  else()
    set(_report_timeout_s 300)
  endif()
  set_tests_properties(tools.report_quick PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT ${_report_timeout_s}
                       WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  # tools/min_distance_by_phase.py (docs/flight.md: wall_6's minima in flight and at touch-down).
  add_test(NAME tools.min_distance_by_phase
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/min_distance_by_phase_test.py)
  # tools/decode_by_region.py (docs/flight.md: where the blink decoder loses close neighbors).
  add_test(NAME tools.decode_by_region
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/decode_by_region_test.py)
  # tools/neighbor_errors.py (docs/uvdar.md: the per-neighbor error and ID confusion in the loop).
  add_test(NAME tools.neighbor_errors
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/neighbor_errors_test.py)
endif()

# tools/slurm/ on a real single-node Slurm (munged, slurmctld, slurmd on loopback, started and stopped
# by the test): a 4-shard sweep through sbatch, merged, equal to the unsharded sweep. About 25 s;
# skipped (77) without Slurm's or munge's binaries. `make test-slurm` runs it alone.
add_test(NAME tools.slurm COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/slurm_test.sh $<TARGET_FILE:uvswarm>)
set_tests_properties(tools.slurm PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 LABELS slurm)

# The replay viewer in a browser (not GoogleTest: a Node.js script).
add_subdirectory(viewer)
