# ROS 1 tests (src/ros): message sums, and the nodes against a roscore of their own on loopback.
add_executable(test_ros msg_md5_test.cpp)
target_link_libraries(test_ros PRIVATE uvswarm_ros_deps GTest::gtest GTest::gtest_main)
gtest_discover_tests(test_ros WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
