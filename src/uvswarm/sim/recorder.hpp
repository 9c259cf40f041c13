// Run outputs: trajectories.csv, metrics.csv and summary.json (DESIGN §5).
#pragma once

#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "uvswarm/sim/simulator.hpp"

namespace uvswarm::sim {

/// Streams a run's CSV files into a directory as the run goes: trajectories.csv, metrics.csv,
/// neighbors.csv (what each agent's model saw of its neighbors, beside the truth) and, with UVDAR,
/// uv.csv (each camera's detected markers and the truth's blobs, at output.camera_rate).
/// Columns: docs/scenarios.md, "Run outputs".
class CsvRecorder : public RunObserver {
 public:
  /// Opens the files in `dir` (which must exist); throws std::runtime_error on I/O failure.
  CsvRecorder(const std::string& dir, const Scenario& scenario);
  ~CsvRecorder() override;
  void on_trajectory(const SimState& s) override;
  void on_sample(const Simulator& sim) override;
  void on_metrics(const MetricsRow& row) override;
  /// Flushes and closes; throws std::runtime_error if anything failed to write.
  void close();

 private:
  std::FILE* traj_ = nullptr;
  std::FILE* metrics_ = nullptr;
  std::FILE* neighbors_ = nullptr;
  std::FILE* uv_ = nullptr;      // Null without UVDAR or with output.camera_rate 0.
  std::string dir_;
  double camera_period_s_ = 0.0;
  double next_camera_t_s_ = 0.0;
};

/// Facts about the run that are not in RunSummary.
struct RunInfo {
  double wall_time_s = 0.0;
  int threads = 1;
};

/// The summary.json object (every field of DESIGN §5, and more).
nlohmann::ordered_json summary_json(const Scenario& s, const RunSummary& r, const RunInfo& info);

/// The world and the swarm's start and goals (world.json): what plots and the viewer need.
nlohmann::ordered_json world_json(const Scenario& s);

/// Flattens nested JSON objects into dotted keys ("collisions.uav_uav"), in document order.
void flatten_json(const nlohmann::ordered_json& j, const std::string& prefix,
                  std::vector<std::pair<std::string, nlohmann::ordered_json>>& out);

}  // namespace uvswarm::sim
