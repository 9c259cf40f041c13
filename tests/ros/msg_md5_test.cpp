// The copies of mrs_msgs and uvdar_core (src/ros/msg) are the types MRS and UVDAR nodes speak:
// ROS 1 connects a publisher and a subscriber only when the type name and the MD5 of the definition
// agree. The expected sums are not taken from the generated headers: they were computed once by
// genmsg (Debian's python3-genmsg 0.5, genmsg.compute_md5 over a MsgContext) from the original
// definitions (src/ros/msg/README.md: where they come from) with
//   /usr/bin/python3 tools/ros/msg_md5.py DIR_WITH_THE_ORIGINALS
// and, for every type but Reference and PoseWithCovarianceIdentified, they equal the sums in ROS 1
// code generated elsewhere from the MRS packages themselves (genlisp/geneus/genjs output, found
// in public repositories; the two others are nested in ReferenceStamped and
// PoseWithCovarianceArrayStamped, whose sums include theirs). A changed field, type, order or name in a copy
// changes its sum and fails here.
#include <gtest/gtest.h>

#include <string>

#include <mrs_msgs/PoseWithCovarianceArrayStamped.h>
#include <mrs_msgs/PoseWithCovarianceIdentified.h>
#include <mrs_msgs/Reference.h>
#include <mrs_msgs/ReferenceStamped.h>
#include <mrs_msgs/VelocityReference.h>
#include <mrs_msgs/VelocityReferenceStamped.h>
#include <ros/message_traits.h>
#include <uvdar_core/ImagePointsWithFloatStamped.h>
#include <uvdar_core/Point2DWithFloat.h>

namespace {

template <class M>
void expect_type(const char* datatype, const char* md5) {
  EXPECT_EQ(std::string(ros::message_traits::DataType<M>::value()), datatype);
  EXPECT_EQ(std::string(ros::message_traits::MD5Sum<M>::value()), md5) << datatype;
}

TEST(RosMessages, MrsMsgsMatchTheOriginals) {
  expect_type<mrs_msgs::VelocityReferenceStamped>("mrs_msgs/VelocityReferenceStamped", "9dc32c82b2b9ffd6f16c8bf17c42baad");
  expect_type<mrs_msgs::VelocityReference>("mrs_msgs/VelocityReference", "2348b640862acc25f552bfe7973e0390");
  expect_type<mrs_msgs::ReferenceStamped>("mrs_msgs/ReferenceStamped", "3e37cd4d360107bbe8b9682f8ebc4650");
  expect_type<mrs_msgs::Reference>("mrs_msgs/Reference", "b7529b96025c54855f296c4413ac7578");
  expect_type<mrs_msgs::PoseWithCovarianceArrayStamped>("mrs_msgs/PoseWithCovarianceArrayStamped",
                                                        "3dc32bc5b82667712bb3f8fdf00477a4");
  expect_type<mrs_msgs::PoseWithCovarianceIdentified>("mrs_msgs/PoseWithCovarianceIdentified",
                                                      "dcebff621732fb590dbf67c491184e03");
}

TEST(RosMessages, UvdarCoreMatchesTheOriginals) {
  expect_type<uvdar_core::ImagePointsWithFloatStamped>("uvdar_core/ImagePointsWithFloatStamped",
                                                       "2f80394ba17236fe2f5a874f644ea3a5");
  expect_type<uvdar_core::Point2DWithFloat>("uvdar_core/Point2DWithFloat", "d0746f45a08a06584bdbb3bc2f191f38");
}

// The field types the nodes rely on (an id wider than 32 bits, a full 6x6 covariance).
TEST(RosMessages, FieldTypes) {
  static_assert(std::is_same_v<decltype(mrs_msgs::PoseWithCovarianceIdentified{}.id), uint64_t>);
  EXPECT_EQ(mrs_msgs::PoseWithCovarianceIdentified{}.covariance.size(), 36u);
  static_assert(std::is_same_v<decltype(uvdar_core::Point2DWithFloat{}.value), double>);
}

}  // namespace
