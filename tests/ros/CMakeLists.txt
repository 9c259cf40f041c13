# ROS 1 tests (src/ros): message sums, and the nodes against a roscore of their own on loopback.
add_executable(test_ros msg_md5_test.cpp)
target_link_libraries(test_ros PRIVATE uvswarm_ros_deps GTest::gtest GTest::gtest_main)
gtest_discover_tests(test_ros WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# The process helper (src/ros/child_process.hpp): no roscore, only /bin/sh.
add_executable(test_ros_child child_process_test.cpp)
target_link_libraries(test_ros_child PRIVATE uvswarm_ros_child GTest::gtest GTest::gtest_main)
gtest_discover_tests(test_ros_child WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60)

# The nodes as processes: each test suite starts roscore (-p a free port, ROS_IP 127.0.0.1) and the
# node, and stops both. Reads the real images with OpenCV; renders a blinking neighbor with uvdar_sim.
add_executable(test_ros_nodes uvdar_node_test.cpp)
target_link_libraries(test_ros_nodes PRIVATE uvswarm_ros_deps uvswarm_ros_child uvswarm_uvdar_sim opencv_core opencv_imgcodecs GTest::gtest GTest::gtest_main)
target_include_directories(test_ros_nodes PRIVATE ${PROJECT_SOURCE_DIR}/src/ros)
target_include_directories(test_ros_nodes SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(test_ros_nodes PRIVATE
  UVSWARM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  UVSWARM_ROSCORE="${UVSWARM_ROSCORE}"
  UVSWARM_UVDAR_NODE="$<TARGET_FILE:uvswarm_uvdar_node>")
add_dependencies(test_ros_nodes uvswarm_uvdar_node)
gtest_discover_tests(test_ros_nodes WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 120 RUN_SERIAL FALSE)

# uvswarm_swarm_node as a process, against a roscore of the test's own (the scans: tests/agent's fixture).
add_executable(test_ros_swarm_node swarm_node_test.cpp)
target_link_libraries(test_ros_swarm_node PRIVATE uvswarm_ros_deps uvswarm_ros_child uvswarm_lidar GTest::gtest GTest::gtest_main)
target_compile_definitions(test_ros_swarm_node PRIVATE
  UVSWARM_ROSCORE="${UVSWARM_ROSCORE}"
  UVSWARM_SWARM_NODE="$<TARGET_FILE:uvswarm_swarm_node>")
add_dependencies(test_ros_swarm_node uvswarm_swarm_node)
gtest_discover_tests(test_ros_swarm_node WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

# launch/: roslaunch parses the files, finds each node in build/bin, and starts them against a roscore.
add_executable(test_ros_launch launch_test.cpp)
target_link_libraries(test_ros_launch PRIVATE uvswarm_ros_deps uvswarm_ros_child yaml-cpp GTest::gtest GTest::gtest_main)
target_compile_definitions(test_ros_launch PRIVATE
  UVSWARM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  UVSWARM_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
  UVSWARM_ROSCORE="${UVSWARM_ROSCORE}"
  UVSWARM_ROSLAUNCH="${UVSWARM_ROSLAUNCH}")
add_dependencies(test_ros_launch uvswarm_uvdar_node uvswarm_swarm_node)
gtest_discover_tests(test_ros_launch WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 180)

# Software-in-the-loop: the messages' round trip, and `uvswarm run --sil ros1` against the in-process
# run (uvswarm starts 4 uvswarm_onboard_node processes, and a roscore on a free loopback port).
add_executable(test_ros_sil sil_test.cpp)
target_link_libraries(test_ros_sil PRIVATE uvswarm_sim uvswarm_ros_deps uvswarm_ros_child nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
target_include_directories(test_ros_sil PRIVATE ${PROJECT_SOURCE_DIR}/src/ros)
target_compile_definitions(test_ros_sil PRIVATE
  UVSWARM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  UVSWARM_ROSCORE="${UVSWARM_ROSCORE}"
  UVSWARM_CLI="$<TARGET_FILE:uvswarm>"
  UVSWARM_ONBOARD_NODE="$<TARGET_FILE:uvswarm_onboard_node>")
add_dependencies(test_ros_sil uvswarm uvswarm_onboard_node)
gtest_discover_tests(test_ros_sil WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# `uvswarm run --rosbag`: rosbag info's topics and counts, and the bag read back (no roscore
# needed); under --sil ros1 (uvswarm starts a roscore on a free loopback port and the nodes).
add_executable(test_ros_bag bag_test.cpp)
target_link_libraries(test_ros_bag PRIVATE uvswarm_rosbag_deps uvswarm_ros_child yaml-cpp GTest::gtest GTest::gtest_main)
target_include_directories(test_ros_bag PRIVATE ${PROJECT_SOURCE_DIR}/src/ros)
target_compile_definitions(test_ros_bag PRIVATE
  UVSWARM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  UVSWARM_ROSBAG="${UVSWARM_ROSBAG}"
  UVSWARM_CLI="$<TARGET_FILE:uvswarm>")
add_dependencies(test_ros_bag uvswarm)
gtest_discover_tests(test_ros_bag WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

# The nodes' shared main (src/ros/node_main.hpp): each node started before any roscore.
add_executable(test_ros_node_main node_main_test.cpp)
target_link_libraries(test_ros_node_main PRIVATE uvswarm_ros_deps uvswarm_ros_child GTest::gtest GTest::gtest_main)
target_include_directories(test_ros_node_main PRIVATE ${PROJECT_SOURCE_DIR}/src/ros)
target_compile_definitions(test_ros_node_main PRIVATE
  UVSWARM_ROSCORE="${UVSWARM_ROSCORE}"
  UVSWARM_SWARM_NODE="$<TARGET_FILE:uvswarm_swarm_node>"
  UVSWARM_ONBOARD_NODE="$<TARGET_FILE:uvswarm_onboard_node>"
  UVSWARM_UVDAR_NODE="$<TARGET_FILE:uvswarm_uvdar_node>")
add_dependencies(test_ros_node_main uvswarm_swarm_node uvswarm_onboard_node uvswarm_uvdar_node)
gtest_discover_tests(test_ros_node_main WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
