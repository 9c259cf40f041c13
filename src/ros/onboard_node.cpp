// uvswarm_onboard_node: one UAV's whole onboard software (agent::Onboard) as a ROS 1 node, for
// software-in-the-loop (`uvswarm run --sil ros1`, docs/ros.md). Conversion and timing only.
//
//   in:  sensor_frame     uvswarm_msgs/SensorFrame: this UAV's sensors of one simulator tick
//   out: command          uvswarm_msgs/Command: the answer to that frame, stamped with its tick
//                         (with the agent's uvswarm_msgs/Report when the frame asks: --rosbag)
//        ~dropped_frames  std_msgs/UInt64 (latched): frames dropped as bad input
//        ~dropped_images  std_msgs/UInt64 (latched): UV images that could not be read (wrong encoding
//                         or size); that camera's frame counts as lost, and the tick is answered
//
// Lockstep: every frame is answered by exactly one command, in the frame's tick and time; nothing
// depends on the wall clock (the command carries the node's wall times only as diagnostics). Under
// /use_sim_time its ROS time is its last frame's time: it takes no /clock (docs/ros.md, "Speed"). The
// agent's configuration is resolved exactly as the simulator does (sim::agent_config) from
// ~scenario (a scenario file), ~agent (its index), ~seed (a string: a 64-bit seed; empty: the
// file's), the scenario keys of the sections dt, swarm, perception and flight as parameters of their
// own (~swarm/model/max_speed) and ~set (a list of "key=value" overrides, as `--set`, applied last).
#include <ros/ros.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <optional>
#include <string>
#include <vector>

#include "inline_queue.hpp"
#include "node_main.hpp"
#include "ros_messages.hpp"
#include "scenario_params.hpp"
#include "swarm_markers.hpp"
#include "sil_convert.hpp"
#include "uvswarm/agent/onboard.hpp"
#include "uvswarm/sim/scenario.hpp"
#include "uvswarm/sim/simulator.hpp"
#include "uvswarm/world/yaml_reader.hpp"

namespace {

using namespace uvswarm;
using Clock = std::chrono::steady_clock;

// The scenario's sections an onboard node takes from its private parameters (the world is the
// simulator's, or the real one).
constexpr const char* kScenarioSections[] = {"dt", "swarm", "perception", "flight"};

agent::AgentConfig resolve_config(const ros::NodeHandle& pnh) {
  std::string path, seed_text;
  int index = -1;
  std::vector<std::string> sets;
  if (!pnh.getParam("scenario", path) || path.empty()) throw world::InputError("~scenario: a scenario file is required");
  if (!pnh.getParam("agent", index)) throw world::InputError("~agent: the agent's index is required");
  pnh.getParam("seed", seed_text);
  if (pnh.hasParam("set") && !pnh.getParam("set", sets)) throw world::InputError("~set: expected a list of strings");
  // The scenario keys as parameters of their own (~swarm/model/max_speed), before ~set's overrides.
  std::vector<std::string> keyed = ros1::scenario_sets(pnh, kScenarioSections);
  sets.insert(sets.begin(), keyed.begin(), keyed.end());
  std::optional<std::uint64_t> seed;
  if (!seed_text.empty()) {
    std::size_t used = 0;
    try {
      seed = std::stoull(seed_text, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != seed_text.size()) throw world::InputError("~seed: " + seed_text + ": not an unsigned integer");
  }
  sim::Scenario sc;
  try {
    sc = sim::load_scenario(path, sets, seed);
  } catch (const world::InputError& e) {
    throw ros1::as_parameter_error(e);
  }
  if (index < 0 || index >= sc.swarm.count)
    throw world::InputError("~agent: " + std::to_string(index) + ": the scenario has " + std::to_string(sc.swarm.count) + " UAVs");
  return sim::agent_config(sc, index);
}

class OnboardNode {
 public:
  OnboardNode(ros::NodeHandle& nh, ros::NodeHandle& pnh, agent::AgentConfig config, int agent)
      : agent_(agent), onboard_(std::move(config)) {
    command_pub_ = nh.advertise<ros1::SilCommand>("command", 10);
    dropped_pub_ = pnh.advertise<ros1::UInt64>("dropped_frames", 1, /*latch=*/true);
    dropped_images_pub_ = pnh.advertise<ros1::UInt64>("dropped_images", 1, /*latch=*/true);
    publish(dropped_pub_, dropped_);
    publish(dropped_images_pub_, dropped_images_);
    // No Nagle (one message each way per tick), and the frame handled in the thread that read it
    // (one thread switch less per tick).
    ros::SubscribeOptions so;
    so.init<ros1::SilFrame>("sensor_frame", 10, [this](const boost::shared_ptr<const ros1::SilFrame>& m) { on_frame(*m); });
    so.transport_hints = ros::TransportHints().tcpNoDelay();
    so.callback_queue = &inline_queue_;
    frame_sub_ = nh.subscribe(so);
  }

 private:
  void on_frame(const ros1::SilFrame& m) {
    const char* bad = nullptr;
    if (!std::isfinite(m.t_s)) bad = "a non-finite time";
    else if (last_tick_ && m.tick <= *last_tick_) bad = "a tick not after the previous frame's";
    else if (m.t_s < last_t_s_) bad = "a time before the previous frame's";
    if (bad) {
      ++dropped_;
      ROS_WARN_THROTTLE(1.0, "uvswarm_onboard_node: dropped the frame of tick %llu: %s (%llu dropped so far)",
                        static_cast<unsigned long long>(m.tick), bad, static_cast<unsigned long long>(dropped_));
      publish(dropped_pub_, dropped_);
      return;
    }
    last_tick_ = m.tick;
    last_t_s_ = m.t_s;
    if (ros::Time::isSimTime()) ros::Time::setNow(ros1::stamp_of(m.t_s));  // For its logs' stamps and throttles.
    const auto t0 = Clock::now();
    ros1::from_msg(m, frame_);
    for (std::size_t c = 0; c < m.uv.size(); ++c)
      if (const char* why = m.uv[c].fresh ? ros1::image_problem(m.uv[c].image) : nullptr) {
        frame_.uv[c].fresh = false;
        ++dropped_images_;
        ROS_WARN_THROTTLE(1.0, "uvswarm_onboard_node: tick %llu: UV camera %zu's image has %s; the frame counts as lost (%llu so far)",
                          static_cast<unsigned long long>(m.tick), c, why, static_cast<unsigned long long>(dropped_images_));
        publish(dropped_images_pub_, dropped_images_);
      }
    const auto t1 = Clock::now();
    const agent::Command& c = onboard_.step(frame_);
    const auto t2 = Clock::now();
    ros1::to_msg(c, sim::status_of(onboard_), static_cast<long>(m.tick), m.t_s, command_);
    command_.report.resize(m.report ? 1 : 0);  // What the agent used, for the simulator's bag.
    if (m.report) ros1::agent_report(onboard_, agent_, m.t_s, command_.report.front());
    command_.node_convert_s = std::chrono::duration<double>(t1 - t0).count();
    command_.node_step_s = std::chrono::duration<double>(t2 - t1).count();
    command_pub_.publish(command_);
  }

  static void publish(ros::Publisher& pub, std::uint64_t count) {
    ros1::UInt64 msg;
    msg.data = count;
    pub.publish(msg);
  }

  ros1::InlineCallbackQueue inline_queue_;  // Before frame_sub_: outlives it.
  int agent_;                               // Its index in the scenario (names its frames: uavN/fcu).
  agent::Onboard onboard_;
  agent::SensorFrame frame_;  // Kept between frames: its containers keep their capacity.
  ros1::SilCommand command_;
  std::optional<std::uint64_t> last_tick_;
  double last_t_s_ = -1e300;
  std::uint64_t dropped_ = 0, dropped_images_ = 0;
  ros::Publisher command_pub_, dropped_pub_, dropped_images_pub_;
  ros::Subscriber frame_sub_;
};

}  // namespace

int main(int argc, char** argv) {
  // No /clock: under /use_sim_time roscpp would subscribe it, and each tick's clock message would wake
  // two of the node's threads (receiving, then the internal queue's) for nothing the agent uses. The
  // frames carry the time; roscpp's own subscription goes to a topic nobody publishes.
  std::vector<char*> args(argv, argv + argc);
  char no_clock[] = "/clock:=unused_clock";
  args.push_back(no_clock);
  int args_n = static_cast<int>(args.size());
  return uvswarm::ros1::node_main(args_n, args.data(), "uvswarm_onboard_node", [](ros::NodeHandle& nh, ros::NodeHandle& pnh) {
    agent::AgentConfig config = resolve_config(pnh);
    OnboardNode node(nh, pnh, std::move(config), pnh.param("agent", -1));
    ros::spin();
  });
}
