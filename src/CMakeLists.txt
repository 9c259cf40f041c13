# One library per module (DESIGN §3); a module's truth-side models (used by sim only) are in a
# separate <module>_sim library. Dependencies point one way (as linked below):
#   geometry <- yaml <- {uvdar, flight};  geometry <- {swarm, lidar, world}
#   {swarm, uvdar, lidar, flight} <- agent <- sim <- cli
#   uvdar_sim (uvdar, world), lidar_sim (lidar), flight_sim (flight, world) <- sim
# agent's link closure holds no world, sim or *_sim library, and agent sources include nothing of
# them (tests/agent/onboard_test.cpp): the onboard software cannot reach the truth (DESIGN §2).

add_library(uvswarm_geometry uvswarm/geometry/shapes.cpp)
target_include_directories(uvswarm_geometry PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(uvswarm_geometry PUBLIC Eigen3::Eigen)

# The strict YAML reader (world/yaml_reader.hpp: InputError, MapReader) apart from the world's
# obstacles, so that uvdar and flight read their files without linking uvswarm_world.
add_library(uvswarm_yaml uvswarm/world/yaml_reader.cpp)
target_link_libraries(uvswarm_yaml PUBLIC uvswarm_geometry yaml-cpp)

# The world's truth: obstacles, the forest generator, and Rng (random.hpp, header only).
add_library(uvswarm_world uvswarm/world/world.cpp)
target_link_libraries(uvswarm_world PUBLIC uvswarm_geometry)

# UVDAR, onboard side: emitter models (LED layouts, blink codes), the camera model and rig, the
# onboard pipeline (detector, decoder, ranging, neighbor filter, pipeline). yaml for
# InputError/MapReader (layout files). No image library here.
add_library(uvswarm_uvdar
  uvswarm/uvdar/camera_model.cpp
  uvswarm/uvdar/camera_rig.cpp
  uvswarm/uvdar/detector.cpp
  uvswarm/uvdar/led_layout.cpp
  uvswarm/uvdar/blink.cpp
  uvswarm/uvdar/decoder.cpp
  uvswarm/uvdar/ranging.cpp
  uvswarm/uvdar/neighbor_filter.cpp
  uvswarm/uvdar/pipeline.cpp)
target_link_libraries(uvswarm_uvdar PUBLIC uvswarm_geometry uvswarm_yaml)
# Simulator side: the renderer (it draws the truth's blobs); world for Rng.
add_library(uvswarm_uvdar_sim uvswarm/uvdar/renderer.cpp)
target_link_libraries(uvswarm_uvdar_sim PUBLIC uvswarm_uvdar uvswarm_world)

add_library(uvswarm_swarm uvswarm/swarm/params.cpp uvswarm/swarm/model.cpp)
target_link_libraries(uvswarm_swarm PUBLIC uvswarm_geometry)

# 2D laser, onboard side: the scan type and the laser's attitude (scan.hpp) and the obstacle extraction
# (used by agent). Geometry only: nothing here can reach the world.
add_library(uvswarm_lidar uvswarm/lidar/scan.cpp uvswarm/lidar/extraction.cpp)
target_link_libraries(uvswarm_lidar PUBLIC uvswarm_geometry)
# Simulator side: the scanner model (it casts into plain geometry shapes the simulator hands it).
add_library(uvswarm_lidar_sim uvswarm/lidar/scanner.cpp)
target_link_libraries(uvswarm_lidar_sim PUBLIC uvswarm_lidar uvswarm_geometry)

# Flight stack (issue 4), onboard side: airframes, the rate controller and mixer, the SO(3)
# controller, the MPC tracker and its QP solver, the estimator; the sensor samples (sensors.hpp,
# header only). yaml: InputError/MapReader (airframe files).
add_library(uvswarm_flight
  uvswarm/flight/qp.cpp
  uvswarm/flight/mpc.cpp
  uvswarm/flight/airframe.cpp
  uvswarm/flight/autopilot.cpp
  uvswarm/flight/so3_controller.cpp
  uvswarm/flight/estimator.cpp)
target_link_libraries(uvswarm_flight PUBLIC uvswarm_geometry uvswarm_yaml)
# Simulator side: the truth's dynamics (Dynamics, RigidBodyState) and the sensor models
# (sensor_models.hpp: they sample the truth); world for Rng (sensor noise).
add_library(uvswarm_flight_sim uvswarm/flight/dynamics.cpp uvswarm/flight/sensor_models.cpp)
target_link_libraries(uvswarm_flight_sim PUBLIC uvswarm_flight uvswarm_world)

add_library(uvswarm_agent uvswarm/agent/approach_cap.cpp uvswarm/agent/collision_supervisor.cpp uvswarm/agent/neighbor_tracker.cpp uvswarm/agent/own_state_stage.cpp uvswarm/agent/neighbor_perception.cpp uvswarm/agent/obstacle_perception.cpp uvswarm/agent/mission.cpp uvswarm/agent/swarm_model_stage.cpp uvswarm/agent/command_shaping.cpp uvswarm/agent/onboard.cpp uvswarm/agent/flight_stack.cpp uvswarm/agent/health_monitor.cpp)
target_link_libraries(uvswarm_agent PUBLIC uvswarm_swarm uvswarm_uvdar uvswarm_lidar uvswarm_flight uvswarm_geometry)

add_library(uvswarm_sim
  uvswarm/sim/scenario_yaml.cpp
  uvswarm/sim/family.cpp
  uvswarm/sim/grid.cpp
  uvswarm/sim/metrics.cpp
  uvswarm/sim/perception.cpp
  uvswarm/sim/simulator.cpp
  uvswarm/sim/thread_pool.cpp
  uvswarm/sim/recorder.cpp
  uvswarm/sim/uv_sensor.cpp
  uvswarm/sim/uvdar_eval.cpp
  uvswarm/sim/lidar_sensor.cpp
  uvswarm/sim/lidar_eval.cpp
  uvswarm/sim/flight_sim.cpp)
target_link_libraries(uvswarm_sim PUBLIC uvswarm_agent uvswarm_uvdar_sim uvswarm_lidar_sim uvswarm_flight_sim uvswarm_world uvswarm_yaml nlohmann_json::nlohmann_json Threads::Threads)
target_include_directories(uvswarm_sim SYSTEM PRIVATE ${SPECTRA_INCLUDE_DIR})

add_executable(uvswarm cli/main.cpp cli/output_dir.cpp cli/figure_data.cpp cli/shard.cpp)
# OpenCV only here (reading image files for `uvdar-detect`), never in the libraries.
target_link_libraries(uvswarm PRIVATE uvswarm_sim uvswarm_uvdar CLI11::CLI11 opencv_core opencv_imgcodecs)
target_include_directories(uvswarm SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
set_target_properties(uvswarm PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# `uvswarm view`: the replay viewer's static HTTP server (cli/view.hpp), a library so test_cli can test
# it. The viewer's files are found in the source tree's viewer/ (UVSWARM_VIEWER_DIR overrides it).
add_library(uvswarm_cli_view cli/view.cpp)
target_link_libraries(uvswarm_cli_view PUBLIC uvswarm_yaml CLI11::CLI11 Threads::Threads)
target_compile_definitions(uvswarm_cli_view PRIVATE UVSWARM_VIEWER_DIR_DEFAULT="${PROJECT_SOURCE_DIR}/viewer")
target_link_libraries(uvswarm PRIVATE uvswarm_cli_view)
