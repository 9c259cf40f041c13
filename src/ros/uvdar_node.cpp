// uvswarm_uvdar_node: the onboard UVDAR pipeline (uvdar::Pipeline, uvdar::NeighborFilter) as a ROS 1
// node with the topics and types of uvdar_core's nodes, so it can stand in for them (docs/ros.md).
// Conversion and timing only; detection, decoding, ranging and tracking are the library's.
//
//   in:  uvdar_bluefox/<camera>/image_raw   sensor_msgs/Image, mono8, the calibration's size
//        odometry                           nav_msgs/Odometry: the UAV's own pose in W (~use_odometry)
//   out: uvdar/points_seen_<camera>         uvdar_core/ImagePointsWithFloatStamped, value = peak [0..255]
//        uvdar/blinkers_seen_<camera>       the same type, value = decoded blink ID (-1: none yet)
//        uvdar/measuredPoses                mrs_msgs/PoseWithCovarianceArrayStamped, fixes in B
//        uvdar/filteredPoses                the same type, confirmed tracks in W (in B without odometry)
//        ~dropped_images                    std_msgs/UInt64 (latched): images dropped as bad input
//        ~dropped_odometry                  std_msgs/UInt64 (latched): odometry dropped as bad input
//
// Time is the images' stamps: fixes are taken at ~rate_hz of stamp time after a camera's frame,
// so the node gives the same output whether fed live, from a bag or faster than real time.
// Frames: fixes are the neighbors' centres in the observer's body frame B (FLU) named by
// ~body_frame. The track filter runs in the odometry's frame W, as uvdar_core's: each fix placed
// with the odometry at its stamp (p_W + R_WB p_B), so the filter's constant-velocity model sees
// the neighbor's motion, not the observer's. With ~use_odometry false it runs in B: right only for
// an observer that neither turns nor accelerates much between fixes.
#include <ros/ros.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <deque>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

#include "node_main.hpp"
#include "ros_messages.hpp"
#include "uvswarm/uvdar/camera_model.hpp"
#include "uvswarm/uvdar/camera_rig.hpp"
#include "uvswarm/uvdar/neighbor_filter.hpp"
#include "uvswarm/uvdar/pipeline.hpp"
#include "uvswarm/world/yaml_reader.hpp"

namespace {

using namespace uvswarm;
using ros1::Image;
using ros1::ImagePoints;
using ros1::PoseArray;
using ros1::PoseIdentified;

constexpr double kUnknownRotationVariance_rad2 = 1e6;  // The poses carry no orientation estimate.
constexpr double kOdometryHistory_s = 2.0;  // Odometry kept for placing fixes (their stamps lag the newest).

// What the node is configured with (ROS parameters of its private namespace).
struct NodeConfig {
  std::vector<std::string> cameras{"left", "right", "back"};  // ~cameras: topic names, rig mount names.
  std::string rig = "three";                 // ~rig: camera mounts (uvdar/camera_rig.hpp).
  std::string calibration_file;              // ~calibration_file: OCamCalib calib_results.txt, every camera.
  std::vector<std::string> calibration_files;  // ~calibration_files: one per camera (overrides the above).
  bool own_body_mask = true;                 // ~own_body_mask: ignore pixels that see the own airframe.
  int own_id = -1;                           // ~own_id: this UAV's own blink ID (-1: none).
  int threshold = -1;                        // ~threshold: detector threshold, gray levels (-1: default).
  double rate_hz = 10.0;                     // ~rate_hz: fixes per second of stamp time.
  std::string body_frame = "fcu";            // ~body_frame: frame_id of the fixes.
  bool use_odometry = true;                  // ~use_odometry: filter in the odometry's frame W.
  double odometry_timeout_s = 0.5;           // ~odometry_timeout: longest age of the odometry placing a fix, s.
};

// A list parameter: a list of strings (launch files, rosparam), or one string "a,b" / "[a, b]"
// (roscpp passes a command-line _name:=[a,b] as a string). False when absent.
bool get_list(const ros::NodeHandle& pnh, const std::string& key, std::vector<std::string>& out) {
  if (!pnh.hasParam(key)) return false;
  if (pnh.getParam(key, out)) return true;
  std::string text;
  if (!pnh.getParam(key, text)) throw world::InputError("~" + key + ": expected a list of strings");
  out.clear();
  std::string item;
  for (const char ch : text + ",") {
    if (ch == ',' || ch == '[' || ch == ']' || ch == ' ') {
      if (!item.empty()) out.push_back(item);
      item.clear();
    } else {
      item.push_back(ch);
    }
  }
  return true;
}

NodeConfig read_config(const ros::NodeHandle& pnh) {
  NodeConfig c;
  get_list(pnh, "cameras", c.cameras);
  pnh.getParam("rig", c.rig);
  pnh.getParam("calibration_file", c.calibration_file);
  get_list(pnh, "calibration_files", c.calibration_files);
  pnh.getParam("own_body_mask", c.own_body_mask);
  pnh.getParam("own_id", c.own_id);
  pnh.getParam("threshold", c.threshold);
  pnh.getParam("rate_hz", c.rate_hz);
  pnh.getParam("body_frame", c.body_frame);
  pnh.getParam("use_odometry", c.use_odometry);
  pnh.getParam("odometry_timeout", c.odometry_timeout_s);
  if (c.cameras.empty()) throw world::InputError("~cameras: at least one camera");
  if (!c.calibration_files.empty() && c.calibration_files.size() != c.cameras.size())
    throw world::InputError("~calibration_files: " + std::to_string(c.calibration_files.size()) + " files for " +
                            std::to_string(c.cameras.size()) + " cameras");
  if (!(c.rate_hz > 0.0)) throw world::InputError("~rate_hz: must be > 0");
  if (!(c.odometry_timeout_s > 0.0)) throw world::InputError("~odometry_timeout: must be > 0");
  return c;
}

// The pipeline for the configured cameras: their mounts from the rig, one calibration for all.
uvdar::PipelineConfig pipeline_config(const NodeConfig& c) {
  uvdar::PipelineConfig p;
  std::vector<uvdar::CameraMount> rig;
  try {
    rig = uvdar::camera_rig(c.rig);
  } catch (const std::invalid_argument& e) {
    throw world::InputError(std::string("~rig: ") + e.what());
  }
  p.mounts.clear();
  for (const std::string& name : c.cameras) {
    bool found = false;
    for (const auto& m : rig)
      if (m.name == name) {
        p.mounts.push_back(m);
        found = true;
      }
    if (!found) throw world::InputError("~cameras: no camera '" + name + "' in rig '" + c.rig + "'");
  }
  if (!c.calibration_files.empty()) {
    // Pipeline takes one model for every camera: the files must agree on the image size at least.
    p.camera = uvdar::load_ocam_model(c.calibration_files.front());
    for (const std::string& f : c.calibration_files) {
      const uvdar::OcamModel m = uvdar::load_ocam_model(f);
      if (m.width_px != p.camera.width_px || m.height_px != p.camera.height_px)
        throw world::InputError(f + ":1:1: image size differs from " + c.calibration_files.front());
    }
  } else if (!c.calibration_file.empty()) {
    p.camera = uvdar::load_ocam_model(c.calibration_file);
  }
  if (!c.own_body_mask) p.own_airframe = uvdar::AirframeShape{0.0, 0.0, 0, 0.0, 0.0, 0.0};
  if (c.threshold >= 0) p.detector.threshold = c.threshold;
  p.own_id = c.own_id;
  return p;
}

// The 6x6 pose covariance (x, y, z, rot x, rot y, rot z; row-major) from a position covariance.
template <class M>
void fill_covariance(const M& cov_p, boost::array<double, 36>& out) {
  out.fill(0.0);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out[static_cast<std::size_t>(6 * r + c)] = cov_p(r, c);
  for (int k = 3; k < 6; ++k) out[static_cast<std::size_t>(7 * k)] = kUnknownRotationVariance_rad2;
}

PoseIdentified pose_of(int id, const geometry::Vec3& p_B, const geometry::Mat3& cov_B) {
  PoseIdentified pose;
  pose.id = static_cast<std::uint64_t>(id);
  pose.pose.position.x = p_B.x();
  pose.pose.position.y = p_B.y();
  pose.pose.position.z = p_B.z();
  pose.pose.orientation.w = 1.0;
  fill_covariance(cov_B, pose.covariance);
  return pose;
}

class UvdarNode {
 public:
  UvdarNode(ros::NodeHandle& nh, ros::NodeHandle& pnh, const NodeConfig& config)
      : config_(config), pipeline_(pipeline_config(config)), last_t_s_(config.cameras.size(), -1.0) {
    for (std::size_t c = 0; c < config_.cameras.size(); ++c) {
      const std::string& name = config_.cameras[c];
      points_pub_.push_back(nh.advertise<ImagePoints>("uvdar/points_seen_" + name, 10));
      blinkers_pub_.push_back(nh.advertise<ImagePoints>("uvdar/blinkers_seen_" + name, 10));
      image_sub_.push_back(nh.subscribe<Image>(
          "uvdar_bluefox/" + name + "/image_raw", 5,
          [this, c](const boost::shared_ptr<const Image>& msg) { on_image(static_cast<int>(c), *msg); }));
    }
    measured_pub_ = nh.advertise<PoseArray>("uvdar/measuredPoses", 10);
    filtered_pub_ = nh.advertise<PoseArray>("uvdar/filteredPoses", 10);
    dropped_pub_ = pnh.advertise<ros1::UInt64>("dropped_images", 1, /*latch=*/true);
    publish_count(dropped_pub_, dropped_);
    if (config_.use_odometry) {
      dropped_odometry_pub_ = pnh.advertise<ros1::UInt64>("dropped_odometry", 1, /*latch=*/true);
      publish_count(dropped_odometry_pub_, dropped_odometry_);
      odometry_sub_ = nh.subscribe<ros1::Odometry>("odometry", 100, [this](const boost::shared_ptr<const ros1::Odometry>& m) {
        on_odometry(*m);
      });
    }
    ROS_INFO("uvswarm_uvdar_node: %zu cameras, %dx%d px, fixes at %.1f Hz, tracks in %s", config_.cameras.size(),
             pipeline_.config().camera.width_px, pipeline_.config().camera.height_px, config_.rate_hz,
             config_.use_odometry ? "the odometry's frame" : "B (no odometry)");
  }

 private:
  // Why an image cannot be used, or empty when it can.
  std::string check(int cam, const Image& img) const {
    const auto& model = pipeline_.config().camera;
    if (img.encoding != "mono8") return "encoding '" + std::string(img.encoding.c_str()) + "', expected mono8";
    if (static_cast<int>(img.width) != model.width_px || static_cast<int>(img.height) != model.height_px)
      return "size " + std::to_string(img.width) + "x" + std::to_string(img.height) + " px, the calibration's is " +
             std::to_string(model.width_px) + "x" + std::to_string(model.height_px);
    if (img.step < img.width || img.data.size() < static_cast<std::size_t>(img.step) * img.height)
      return "step " + std::to_string(img.step) + " and " + std::to_string(img.data.size()) + " bytes for " +
             std::to_string(img.width) + "x" + std::to_string(img.height) + " px";
    if (img.header.stamp.toSec() <= last_t_s_[static_cast<std::size_t>(cam)])
      return "stamp " + std::to_string(img.header.stamp.toSec()) + " s not after the previous frame's";
    return {};
  }

  void on_image(int cam, const Image& img) {
    const std::string& name = config_.cameras[static_cast<std::size_t>(cam)];
    if (const std::string why = check(cam, img); !why.empty()) {
      ++dropped_;
      ROS_WARN_THROTTLE(1.0, "uvswarm_uvdar_node: dropped an image of camera %s: %s (%llu dropped so far)",
                        name.c_str(), why.c_str(), static_cast<unsigned long long>(dropped_));
      publish_count(dropped_pub_, dropped_);
      return;
    }
    const double t_s = img.header.stamp.toSec();
    last_t_s_[static_cast<std::size_t>(cam)] = t_s;
    const uvdar::ImageView view{img.data.data(), static_cast<int>(img.width), static_cast<int>(img.height),
                                static_cast<int>(img.step)};
    pipeline_.push_image(cam, t_s, view);

    // What the detector saw and what the decoder follows, as uvdar_core's detector and blink processor.
    ImagePoints points;
    points.stamp = img.header.stamp;
    points.image_width = img.width;
    points.image_height = img.height;
    ImagePoints blinkers = points;
    for (const uvdar::Point& p : pipeline_.last_points(cam)) {
      ros1::Point2D q;
      q.x = p.x_px;
      q.y = p.y_px;
      q.value = p.peak;
      points.points.push_back(q);
    }
    for (const uvdar::MarkerTrack& t : pipeline_.decoder(cam).tracks()) {
      if (!t.seen) continue;
      ros1::Point2D q;
      q.x = t.x_px;
      q.y = t.y_px;
      q.value = t.id;
      blinkers.points.push_back(q);
    }
    points_pub_[static_cast<std::size_t>(cam)].publish(points);
    blinkers_pub_[static_cast<std::size_t>(cam)].publish(blinkers);

    if (t_s + 1e-9 >= next_fix_t_s_) {
      publish_poses(img.header.stamp);
      const double period = 1.0 / config_.rate_hz;
      next_fix_t_s_ = next_fix_t_s_ < 0.0 || next_fix_t_s_ + period <= t_s ? t_s + period : next_fix_t_s_ + period;
    }
  }

  // The own pose, for placing fixes in W. Bad odometry is dropped, counted and logged.
  void on_odometry(const ros1::Odometry& m) {
    const double t_s = m.header.stamp.toSec();
    const auto& p = m.pose.pose.position;
    const auto& q = m.pose.pose.orientation;
    const std::string frame(m.header.frame_id.c_str());
    std::string why;
    if (!std::isfinite(p.x + p.y + p.z + q.x + q.y + q.z + q.w)) why = "a pose that is not finite";
    else if (q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w < 1e-12) why = "a zero quaternion";
    else if (!odometry_.empty() && t_s <= odometry_.back().t_s) why = "a stamp not after the previous one's";
    else if (!odometry_frame_.empty() && frame != odometry_frame_) why = "frame '" + frame + "', the odometry's is '" + odometry_frame_ + "'";
    if (!why.empty()) {
      ++dropped_odometry_;
      ROS_WARN_THROTTLE(1.0, "uvswarm_uvdar_node: dropped an odometry message at %.3f s: %s (%llu dropped so far)", t_s, why.c_str(),
                        static_cast<unsigned long long>(dropped_odometry_));
      publish_count(dropped_odometry_pub_, dropped_odometry_);
      return;
    }
    if (odometry_frame_.empty()) odometry_frame_ = frame;
    const Eigen::Quaterniond q_WB(q.w, q.x, q.y, q.z);
    odometry_.push_back({t_s, geometry::Vec3(p.x, p.y, p.z), q_WB.normalized().toRotationMatrix()});
    while (odometry_.front().t_s < t_s - kOdometryHistory_s) odometry_.pop_front();
  }

  struct OwnPose {
    double t_s;           // stamp, s
    geometry::Vec3 p_W;   // position of B in W, m
    geometry::Mat3 R_WB;  // attitude of B in W
  };

  // As the onboard software places its fixes (agent::OwnStateStage::own_at): the latest pose at or
  // before t_s, if it is at most ~odometry_timeout older; otherwise none.
  const OwnPose* pose_at(double t_s) const {
    for (auto it = odometry_.rbegin(); it != odometry_.rend(); ++it)
      if (it->t_s <= t_s + 1e-9) return t_s - it->t_s <= config_.odometry_timeout_s ? &*it : nullptr;
    return nullptr;
  }

  // Fixes of every decoded neighbor (in B), then the tracks they update (in W, or in B without odometry).
  void publish_poses(const ros::Time& stamp) {
    PoseArray measured;
    measured.header.stamp = stamp;
    measured.header.frame_id.assign(config_.body_frame.c_str());
    PoseArray filtered = measured;
    if (config_.use_odometry) filtered.header.frame_id.assign(odometry_frame_.c_str());
    for (const uvdar::NeighborFix& fx : pipeline_.measure()) {
      measured.poses.push_back(pose_of(fx.id, fx.fix.p_B, fx.fix.cov_B));
      const geometry::Vec3 bearing_B = fx.fix.markers == 1 ? fx.fix.p_B : geometry::Vec3::Zero();
      if (!config_.use_odometry) {
        filter_.update(fx.id, fx.fix.p_B, fx.fix.cov_B, fx.t_s, fx.fix.markers >= 3, bearing_B);
        continue;
      }
      const OwnPose* own = pose_at(fx.t_s);
      if (!own) {
        ++fixes_without_odometry_;
        ROS_WARN_THROTTLE(1.0, "uvswarm_uvdar_node: no odometry at most %.2f s before the fix at %.3f s: it updates no track (%llu so far)",
                          config_.odometry_timeout_s, fx.t_s, static_cast<unsigned long long>(fixes_without_odometry_));
        continue;
      }
      const geometry::Mat3& R = own->R_WB;
      filter_.update(fx.id, own->p_W + R * fx.fix.p_B, R * fx.fix.cov_B * R.transpose(), fx.t_s, fx.fix.markers >= 3,
                     R * bearing_B);
    }
    filter_.prune(stamp.toSec());
    for (const uvdar::NeighborTrack& t : filter_.tracks())
      if (filter_.is_confirmed(t)) filtered.poses.push_back(pose_of(t.id, t.p_W, t.P.topLeftCorner<3, 3>()));
    measured_pub_.publish(measured);
    filtered_pub_.publish(filtered);
  }

  static void publish_count(ros::Publisher& pub, std::uint64_t count) {
    ros1::UInt64 m;
    m.data = count;
    pub.publish(m);
  }

  NodeConfig config_;
  uvdar::Pipeline pipeline_;
  uvdar::NeighborFilter filter_;
  std::vector<double> last_t_s_;  // Stamp of each camera's latest accepted frame, s (-1: none).
  double next_fix_t_s_ = -1.0;    // Stamp time of the next fixes, s (-1: at the first frame).
  std::uint64_t dropped_ = 0;     // Images dropped as bad input, all cameras.
  std::deque<OwnPose> odometry_;  // The last kOdometryHistory_s of good odometry, oldest first.
  std::string odometry_frame_;    // W: the first good odometry's frame (empty: none yet).
  std::uint64_t dropped_odometry_ = 0, fixes_without_odometry_ = 0;
  std::vector<ros::Publisher> points_pub_, blinkers_pub_;
  std::vector<ros::Subscriber> image_sub_;
  ros::Subscriber odometry_sub_;
  ros::Publisher measured_pub_, filtered_pub_, dropped_pub_, dropped_odometry_pub_;
};

}  // namespace

int main(int argc, char** argv) {
  return uvswarm::ros1::node_main(argc, argv, "uvswarm_uvdar_node", [](ros::NodeHandle& nh, ros::NodeHandle& pnh) {
    const NodeConfig config = read_config(pnh);
    UvdarNode node(nh, pnh, config);
    ros::spin();
  });
}
