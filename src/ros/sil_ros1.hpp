// Software-in-the-loop over ROS 1 (`uvswarm run --sil ros1`, docs/ros.md): the simulator's side.
// No ROS header here: the CLI includes this, and links uvswarm_sil_ros1 only when UVSWARM_ROS is on.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "uvswarm/sim/scenario.hpp"
#include "uvswarm/sim/simulator.hpp"

namespace uvswarm::ros1 {
class BagRecorder;
}

namespace uvswarm::sil {

struct Ros1Options {
  std::string scenario_path;             ///< The scenario file, as the nodes load it (absolute).
  std::optional<std::uint64_t> seed;     ///< --seed (none: the file's).
  std::vector<std::string> sets;         ///< --set overrides, in order.
  std::string out_dir;                   ///< Gets sil.launch and sil_logs/ (the nodes' and roscore's output).
  std::string node_executable;           ///< uvswarm_onboard_node.
  double answer_timeout_s = 30.0;        ///< Longest wait for one tick's commands, s.
  /// False: start no node, wait for nodes started elsewhere (DIR/sil.launch) for connect_timeout_s.
  bool start_nodes = true;
  double connect_timeout_s = 60.0;       ///< Longest wait for every node to connect, s.
  std::function<void()> poll;            ///< Called while waiting (may throw: Ctrl-C).
  /// --rosbag: at each of its samples (bag->sampled_tick()) the nodes answer with their agents'
  /// reports, written into it (none: no reports asked). Must outlive the link.
  ros1::BagRecorder* bag = nullptr;
};

/// Why the scenario cannot run under SIL (empty: it can). Not yet: the collision-avoidance
/// supervisor's radio.
std::string unsupported(const sim::Scenario& sc);

/// Writes `path`: a roslaunch file that starts the scenario's onboard nodes (on any machine of the
/// ROS network) with the parameters `start` gives them.
void write_launch(const sim::Scenario& sc, const Ros1Options& options, const std::string& path);

/// The link to the nodes; it also times itself.
class Ros1Link : public sim::AgentLink {
 public:
  /// Where the exchanges' wall time went (one line): serializing and sending the frames, waiting
  /// for the commands, per tick; each frame's latency (published to its command back: mean and
  /// quantiles) and the part of it the node spent converting and stepping the agent.
  virtual std::string timing() const = 0;
};

/// Connects to the ROS master of ROS_MASTER_URI, or starts a roscore there when none is reachable
/// and the URI is on loopback; starts one uvswarm_onboard_node per UAV (namespace /uavN), unless
/// !start_nodes, and waits until every topic is connected. Destroying the link stops every process it started. Throws
/// std::runtime_error on failure.
std::unique_ptr<Ros1Link> start(const sim::Scenario& sc, const Ros1Options& options);

}  // namespace uvswarm::sil
