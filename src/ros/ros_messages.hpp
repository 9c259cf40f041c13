// The ROS 1 message types the uvswarm nodes and their tests use, in C++20.
//
// ROS 1's generated messages rebind their allocator as `ContainerAllocator::template rebind<T>::other`,
// a member std::allocator lost in C++20, so the library's typedefs (sensor_msgs::Image =
// Image_<std::allocator<void>>) do not compile here. Allocator<T> is std::allocator<T> with that
// member back; the messages below are the same types on the wire (name, MD5, serialization).
#pragma once

#include <memory>

#include <mrs_msgs/PoseWithCovarianceArrayStamped.h>
#include <mrs_msgs/ReferenceStamped.h>
#include <mrs_msgs/VelocityReferenceStamped.h>
#include <nav_msgs/Odometry.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/LaserScan.h>
#include <std_msgs/UInt64.h>
#include <uvdar_core/ImagePointsWithFloatStamped.h>
#include <uvswarm_msgs/Command.h>
#include <uvswarm_msgs/SensorFrame.h>
#include <visualization_msgs/MarkerArray.h>

namespace uvswarm::ros1 {

template <class T>
struct Allocator : std::allocator<T> {
  using value_type = T;
  template <class U>
  struct rebind {
    using other = Allocator<U>;
  };
  Allocator() noexcept = default;
  template <class U>
  Allocator(const Allocator<U>&) noexcept {}  // NOLINT: converting, as std::allocator's.
};
template <class T, class U>
bool operator==(const Allocator<T>&, const Allocator<U>&) noexcept { return true; }

using Image = sensor_msgs::Image_<Allocator<void>>;
using UInt64 = std_msgs::UInt64_<Allocator<void>>;
using ImagePoints = uvdar_core::ImagePointsWithFloatStamped_<Allocator<void>>;
using Point2D = uvdar_core::Point2DWithFloat_<Allocator<void>>;
using PoseArray = mrs_msgs::PoseWithCovarianceArrayStamped_<Allocator<void>>;
using PoseIdentified = mrs_msgs::PoseWithCovarianceIdentified_<Allocator<void>>;
using LaserScan = sensor_msgs::LaserScan_<Allocator<void>>;
using Odometry = nav_msgs::Odometry_<Allocator<void>>;
using VelocityReference = mrs_msgs::VelocityReferenceStamped_<Allocator<void>>;
using Reference = mrs_msgs::ReferenceStamped_<Allocator<void>>;
using Marker = visualization_msgs::Marker_<Allocator<void>>;
using MarkerArray = visualization_msgs::MarkerArray_<Allocator<void>>;
// Software-in-the-loop (sil_convert.hpp).
using SilFrame = uvswarm_msgs::SensorFrame_<Allocator<void>>;
using SilCommand = uvswarm_msgs::Command_<Allocator<void>>;
using SilReport = uvswarm_msgs::Report_<Allocator<void>>;  // --rosbag under SIL

}  // namespace uvswarm::ros1
