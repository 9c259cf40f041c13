# Is Debian's ROS 1 here? (scripts/install-deps.sh installs it; docs/ros.md.) Sets UVSWARM_ROS_FOUND
# and, when found, what src/ros/CMakeLists.txt uses. Only roscpp's and the message packages' CMake
# configs are used: gencpp's own config needs catkin, so its script is found directly.
# roscpp's config adds compile definitions (ROS_PACKAGE_NAME, ROSCONSOLE_BACKEND_LOG4CXX) to the
# directory it is found in: undo that here, so the core libraries compile without anything of ROS;
# src/ros/CMakeLists.txt sets them on its own targets.
get_directory_property(_uvswarm_defs_before COMPILE_DEFINITIONS)
find_package(roscpp QUIET)
find_package(std_msgs QUIET)
find_package(sensor_msgs QUIET)
find_package(geometry_msgs QUIET)
set_directory_properties(PROPERTIES COMPILE_DEFINITIONS "${_uvswarm_defs_before}")
# Debian's interpreter: genmsg and gencpp are in its dist-packages (the first python3 on PATH may be
# another one).
find_program(UVSWARM_ROS_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_file(UVSWARM_GENCPP_SCRIPT gen_cpp.py PATHS /usr/lib/gencpp NO_DEFAULT_PATH)
find_path(UVSWARM_GENCPP_TEMPLATES msg.h.template PATHS /usr/share/gencpp NO_DEFAULT_PATH)
# The .msg definitions of the nested types (ros-std-msgs, ros-geometry-msgs, ros-sensor-msgs).
find_path(UVSWARM_STD_MSGS_MSG_DIR Header.msg PATHS /usr/share/std_msgs/msg NO_DEFAULT_PATH)
find_path(UVSWARM_GEOMETRY_MSGS_MSG_DIR Pose.msg PATHS /usr/share/geometry_msgs/msg NO_DEFAULT_PATH)
find_path(UVSWARM_SENSOR_MSGS_MSG_DIR Image.msg PATHS /usr/share/sensor_msgs/msg NO_DEFAULT_PATH)
# (ros-nav-msgs, ros-visualization-msgs: the SIL's reports for a bag, uvswarm_msgs/Report.)
find_path(UVSWARM_NAV_MSGS_MSG_DIR Odometry.msg PATHS /usr/share/nav_msgs/msg NO_DEFAULT_PATH)
find_path(UVSWARM_VISUALIZATION_MSGS_MSG_DIR MarkerArray.msg PATHS /usr/share/visualization_msgs/msg NO_DEFAULT_PATH)
find_program(UVSWARM_ROSCORE roscore)
find_program(UVSWARM_ROSBAG rosbag)  # `rosbag info` in the bag test
find_program(UVSWARM_ROSLAUNCH roslaunch)  # the launch files' test
# rosbag's storage library (uvswarm run --rosbag), found directly: its CMake config pulls in Debian's
# pluginlib, which is ROS 2's and needs ament (not installed).
find_library(UVSWARM_ROSBAG_STORAGE_LIBRARY rosbag_storage)
find_path(UVSWARM_ROSBAG_INCLUDE_DIR rosbag/bag.h)
# rosbag/bag.h includes <pluginlib/class_loader.hpp>, and its template code reaches class_loader,
# ament_index_cpp, rcpputils, rcutils and tinyxml2 (ROS 2 layout: /usr/include/<pkg>/<pkg>/).
set(UVSWARM_ROSBAG_INCLUDE_DIRS ${UVSWARM_ROSBAG_INCLUDE_DIR})
set(UVSWARM_ROSBAG_LIBRARIES ${UVSWARM_ROSBAG_STORAGE_LIBRARY})
foreach(pkg pluginlib class_loader rcutils rcpputils ament_index_cpp)
  find_path(UVSWARM_${pkg}_INCLUDE_DIR ${pkg} PATHS /usr/include/${pkg} NO_DEFAULT_PATH)
  list(APPEND UVSWARM_ROSBAG_INCLUDE_DIRS ${UVSWARM_${pkg}_INCLUDE_DIR})
endforeach()
foreach(lib class_loader ament_index_cpp rcpputils rcutils tinyxml2 roslib console_bridge)
  find_library(UVSWARM_${lib}_LIBRARY ${lib})
  list(APPEND UVSWARM_ROSBAG_LIBRARIES ${UVSWARM_${lib}_LIBRARY})
endforeach()

set(UVSWARM_ROS_FOUND OFF)
set(UVSWARM_ROS_MISSING "")
foreach(v roscpp_FOUND std_msgs_FOUND sensor_msgs_FOUND geometry_msgs_FOUND UVSWARM_ROS_PYTHON
          UVSWARM_GENCPP_SCRIPT UVSWARM_GENCPP_TEMPLATES UVSWARM_STD_MSGS_MSG_DIR
          UVSWARM_GEOMETRY_MSGS_MSG_DIR UVSWARM_SENSOR_MSGS_MSG_DIR
          UVSWARM_NAV_MSGS_MSG_DIR UVSWARM_VISUALIZATION_MSGS_MSG_DIR UVSWARM_ROSCORE UVSWARM_ROSBAG UVSWARM_ROSLAUNCH
          UVSWARM_ROSBAG_STORAGE_LIBRARY UVSWARM_ROSBAG_INCLUDE_DIR)
  if(NOT ${v})
    list(APPEND UVSWARM_ROS_MISSING ${v})
  endif()
endforeach()
if(NOT UVSWARM_ROS_MISSING)
  execute_process(COMMAND ${UVSWARM_ROS_PYTHON} -c "import genmsg, gencpp" RESULT_VARIABLE _genmsg_rc
                  OUTPUT_QUIET ERROR_QUIET)
  if(_genmsg_rc EQUAL 0)
    set(UVSWARM_ROS_FOUND ON)
  else()
    list(APPEND UVSWARM_ROS_MISSING "genmsg/gencpp for ${UVSWARM_ROS_PYTHON}")
  endif()
endif()
