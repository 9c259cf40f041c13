find_package(benchmark REQUIRED)
add_executable(bench_uvswarm bench_swarm.cpp bench_uvdar.cpp bench_flight_stack.cpp bench_flight.cpp bench_lidar.cpp)
target_link_libraries(bench_uvswarm PRIVATE uvswarm_sim uvswarm_flight uvswarm_flight_sim benchmark::benchmark benchmark::benchmark_main)
set_target_properties(bench_uvswarm PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
