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
uvswarm_module_tests(world uvswarm_world)
uvswarm_module_tests(uvdar uvswarm_uvdar opencv_core opencv_imgproc opencv_imgcodecs)  # OpenCV: reads the real JPEGs
if(TARGET test_uvdar)
  target_include_directories(test_uvdar SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
endif()
uvswarm_module_tests(swarm uvswarm_swarm)
uvswarm_module_tests(lidar uvswarm_lidar uvswarm_world)  # world: Rng for the scanner's noise
uvswarm_module_tests(flight uvswarm_flight)
uvswarm_module_tests(agent uvswarm_agent)
uvswarm_module_tests(sim uvswarm_sim)
uvswarm_module_tests(cli uvswarm_sim nlohmann_json::nlohmann_json)
if(TARGET test_cli)
  add_dependencies(test_cli uvswarm)
endif()
