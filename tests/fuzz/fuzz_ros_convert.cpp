// The ROS 1 message conversions of the software-in-the-loop (src/ros/sil_convert.hpp) on arbitrary
// messages (tests/fuzz/corpus/ros_convert/): a uvswarm_msgs/SensorFrame whose every field, container
// size and image header come from the input, through the onboard node's checks (image_problem) into
// the agent's frame, whose image views the detector then reads to the last byte; and a
// uvswarm_msgs/Command through the SIL's check (at most kMaxMotors motors) and back, bit-exact.
// The message is built field by field, not deserialized: ROS's own deserializer is not ours to test.
#include <fuzzer/FuzzedDataProvider.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "sil_convert.hpp"
#include "uvswarm/uvdar/detector.hpp"

namespace {

double any_double(FuzzedDataProvider& fdp) { return fdp.ConsumeFloatingPoint<double>(); }

template <class M>
void fill_vec3(FuzzedDataProvider& fdp, M& m) {
  m.x = any_double(fdp);
  m.y = any_double(fdp);
  m.z = any_double(fdp);
}

void fill_image(FuzzedDataProvider& fdp, uvswarm::ros1::Image& img) {
  const int kind = fdp.ConsumeIntegralInRange(0, 3);
  img.encoding = kind == 0 ? "mono8" : kind == 1 ? "8UC1" : kind == 2 ? "rgb8" : fdp.ConsumeRandomLengthString(16);
  // Mostly small sizes, so that the bytes can match; sometimes any uint32.
  const bool any = fdp.ConsumeIntegralInRange(0, 7) == 0;
  img.width = any ? fdp.ConsumeIntegral<std::uint32_t>() : fdp.ConsumeIntegralInRange<std::uint32_t>(0, 64);
  img.height = any ? fdp.ConsumeIntegral<std::uint32_t>() : fdp.ConsumeIntegralInRange<std::uint32_t>(0, 64);
  img.step = any ? fdp.ConsumeIntegral<std::uint32_t>() : img.width + fdp.ConsumeIntegralInRange<std::uint32_t>(0, 8);
  img.is_bigendian = fdp.ConsumeIntegral<std::uint8_t>();
  const std::vector<std::uint8_t> bytes = fdp.ConsumeBytes<std::uint8_t>(fdp.ConsumeIntegralInRange<std::size_t>(0, 6000));
  img.data.assign(bytes.begin(), bytes.end());
}

void check_frame(FuzzedDataProvider& fdp) {
  uvswarm::ros1::SilFrame m;
  m.tick = fdp.ConsumeIntegral<std::uint64_t>();
  m.t_s = any_double(fdp);
  fill_vec3(fdp, m.own_p_W);
  fill_vec3(fdp, m.own_v_W);
  m.own_yaw_rad = any_double(fdp);
  for (double& v : m.own_R_HB) v = any_double(fdp);
  m.neighbors_updated = fdp.ConsumeBool();
  m.neighbors.resize(fdp.ConsumeIntegralInRange(0, 20));
  for (auto& d : m.neighbors) {
    d.id = fdp.ConsumeIntegral<std::int32_t>();
    fill_vec3(fdp, d.p_H);
    d.t_s = any_double(fdp);
  }
  m.obstacles_updated = fdp.ConsumeBool();
  m.circles.resize(fdp.ConsumeIntegralInRange(0, 20));
  for (auto& c : m.circles) {
    fill_vec3(fdp, c.c_H);
    c.radius_m = any_double(fdp);
  }
  m.lines.resize(fdp.ConsumeIntegralInRange(0, 20));
  for (auto& l : m.lines) {
    fill_vec3(fdp, l.n_H);
    fill_vec3(fdp, l.p_nearest_H);
  }
  m.uv.resize(fdp.ConsumeIntegralInRange(0, 4));
  for (auto& u : m.uv) {
    u.fresh = fdp.ConsumeBool();
    u.t_s = any_double(fdp);
    fill_image(fdp, u.image);
    u.points.resize(fdp.ConsumeIntegralInRange(0, 20));
    for (auto& p : u.points) {
      p.x_px = any_double(fdp);
      p.y_px = any_double(fdp);
      p.peak = fdp.ConsumeIntegral<std::int32_t>();
      p.sum = any_double(fdp);
    }
  }
  m.scan.fresh = fdp.ConsumeBool();
  m.scan.t_s = any_double(fdp);
  m.scan.angle_min_rad = any_double(fdp);
  m.scan.angle_increment_rad = any_double(fdp);
  m.scan.range_min_m = any_double(fdp);
  m.scan.range_max_m = any_double(fdp);
  m.scan.ranges_m.resize(fdp.ConsumeIntegralInRange(0, 400));
  for (float& r : m.scan.ranges_m) r = fdp.ConsumeFloatingPoint<float>();
  m.flight.t_s = any_double(fdp);
  fill_vec3(fdp, m.flight.imu_accel_B);
  m.flight.gnss_fresh = fdp.ConsumeBool();
  m.flight.range_fresh = fdp.ConsumeBool();
  m.flight.range_m = any_double(fdp);

  // The onboard node's side (onboard_node.cpp): convert, then a fresh image with a problem is lost.
  uvswarm::agent::SensorFrame frame;
  uvswarm::ros1::from_msg(m, frame);
  for (std::size_t c = 0; c < m.uv.size(); ++c)
    if (m.uv[c].fresh && uvswarm::ros1::image_problem(m.uv[c].image) != nullptr) frame.uv[c].fresh = false;
  // Every view the conversion made can be read whole: the detector touches each of its rows.
  uvswarm::uvdar::Detector detector;
  for (const auto& u : frame.uv)
    if (u.image.data != nullptr) (void)detector.detect(u.image);
  if (frame.neighbors.size() != m.neighbors.size() || frame.uv.size() != m.uv.size()) __builtin_trap();
}

void check_command(FuzzedDataProvider& fdp) {
  uvswarm::ros1::SilCommand m;
  m.tick = fdp.ConsumeIntegral<std::uint64_t>();
  fill_vec3(fdp, m.v_ref_W);
  fill_vec3(fdp, m.p_ref_W);
  m.yaw_ref_rad = any_double(fdp);
  m.throttle.resize(fdp.ConsumeIntegralInRange(0, 12));
  for (double& u : m.throttle) u = any_double(fdp);
  m.status.estimate_valid = fdp.ConsumeBool();
  m.status.took_off = fdp.ConsumeBool();
  m.status.takeoff_done_s = any_double(fdp);
  m.status.mpc_solves = fdp.ConsumeIntegral<decltype(m.status.mpc_solves)>();
  // The SIL's side (sil_ros1.cpp): more motors than an airframe has is an error, not converted.
  if (m.throttle.size() > static_cast<std::size_t>(uvswarm::flight::kMaxMotors)) return;
  uvswarm::agent::Command c;
  uvswarm::sim::AgentStatus st;
  uvswarm::ros1::from_msg(m, c, st);
  uvswarm::ros1::SilCommand back;
  uvswarm::ros1::to_msg(c, st, static_cast<long>(m.tick), 0.0, back);
  // A round trip keeps every double bit for bit (NaN payloads included).
  if (back.throttle.size() != m.throttle.size() ||
      (!m.throttle.empty() && std::memcmp(back.throttle.data(), m.throttle.data(), m.throttle.size() * sizeof(double)) != 0) ||
      std::memcmp(&back.yaw_ref_rad, &m.yaw_ref_rad, sizeof(double)) != 0 || back.status.mpc_solves != m.status.mpc_solves)
    __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider fdp(data, size);
  if (fdp.ConsumeBool())
    check_frame(fdp);
  else
    check_command(fdp);
  return 0;
}
