// The `uvswarm` command (DESIGN §5): run one scenario, or sweep a grid of settings; detect UVDAR
// markers in image files.
#include <CLI/CLI.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>

#include <sched.h>
#include <unistd.h>

#include <csignal>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <mutex>
#include <numbers>
#include <thread>

#include "figure_data.hpp"
#include "output_dir.hpp"
#include "progress.hpp"
#include "shard.hpp"
#include "view.hpp"
#include "uvswarm/sim/family.hpp"
#include "uvswarm/sim/lidar_eval.hpp"
#include "uvswarm/sim/recorder.hpp"
#include "uvswarm/sim/scenario.hpp"
#include "uvswarm/sim/simulator.hpp"
#include "uvswarm/sim/uvdar_eval.hpp"
#include "uvswarm/uvdar/detector.hpp"
#include "uvswarm/world/yaml_reader.hpp"
#ifdef UVSWARM_SIL_ROS1
#include "sil_ros1.hpp"  // src/ros: linked only when UVSWARM_ROS is on.
#endif
#ifdef UVSWARM_ROSBAG
#include "bag_recorder.hpp"  // Likewise.
#endif

namespace uvswarm::cli {
namespace {

constexpr int kExitOk = 0, kExitFailure = 1, kExitBadInput = 2, kExitInterrupted = 130;

// Ctrl-C (or SIGTERM) stops a run at its next progress point; the staging directory is removed on
// the way out, so nothing half-written is left.
std::atomic<bool> g_interrupted{false};
extern "C" void on_signal(int) { g_interrupted = true; }
struct Interrupted {};

// The CPUs this process may run on (a batch job's allocation, taskset), else the machine's.
int default_threads() {
  cpu_set_t cpus;
  if (sched_getaffinity(0, sizeof cpus, &cpus) == 0 && CPU_COUNT(&cpus) > 0) return CPU_COUNT(&cpus);
  return std::max(1u, std::thread::hardware_concurrency());
}

// Hands every output to each observer, in order.
class TeeObserver : public sim::RunObserver {
 public:
  explicit TeeObserver(std::vector<sim::RunObserver*> to) : to_(std::move(to)) {}
  void on_trajectory(const sim::SimState& s) override { for (auto* o : to_) o->on_trajectory(s); }
  void on_sample(const sim::Simulator& sim) override { for (auto* o : to_) o->on_sample(sim); }
  void on_metrics(const sim::MetricsRow& r) override { for (auto* o : to_) o->on_metrics(r); }
  void on_progress(double f) override { for (auto* o : to_) o->on_progress(f); }

 private:
  std::vector<sim::RunObserver*> to_;
};

// Progress of a single run, drawn on the terminal.
class ProgressObserver : public sim::RunObserver {
 public:
  ProgressObserver(sim::RunObserver* inner, ProgressBar& bar, double duration_s)
      : inner_(inner), bar_(bar), duration_s_(duration_s), start_(std::chrono::steady_clock::now()) {}
  void on_trajectory(const sim::SimState& s) override { if (inner_) inner_->on_trajectory(s); }
  void on_sample(const sim::Simulator& sim) override { if (inner_) inner_->on_sample(sim); }
  void on_metrics(const sim::MetricsRow& r) override { if (inner_) inner_->on_metrics(r); }
  void on_progress(double f) override {
    if (g_interrupted) throw Interrupted{};
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    char detail[96];
    std::snprintf(detail, sizeof detail, "t = %.0f/%.0f s, %.1fx real time", f * duration_s_, duration_s_,
                  wall > 0 ? f * duration_s_ / wall : 0.0);
    bar_.update(f, detail);
  }

 private:
  sim::RunObserver* inner_;
  ProgressBar& bar_;
  double duration_s_;
  std::chrono::steady_clock::time_point start_;
};

// The process's resident memory (/proc/self/statm), MiB; NaN where it cannot be read.
double resident_MiB() {
  std::ifstream f("/proc/self/statm");
  long size_pages = 0, resident_pages = 0;
  f >> size_pages >> resident_pages;
  if (!f) return std::numeric_limits<double>::quiet_NaN();
  return static_cast<double>(resident_pages) * static_cast<double>(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

// run --resources: the memory and wall time of the run every kPeriod_s of simulated time, for
// soak runs (DIR/resources.csv). Not deterministic, unlike every other output.
class ResourceObserver : public sim::RunObserver {
 public:
  static constexpr double kPeriod_s = 10.0;
  ResourceObserver() : start_(std::chrono::steady_clock::now()) {}
  void on_metrics(const sim::MetricsRow& r) override {
    if (r.t_s + 1e-9 < next_t_s_) return;
    next_t_s_ += kPeriod_s;
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    char line[96];
    std::snprintf(line, sizeof line, "%.2f,%.3f,%.3f\n", r.t_s, wall, resident_MiB());
    csv_ += line;
  }
  void write(const std::string& path) const;

 private:
  std::chrono::steady_clock::time_point start_;
  double next_t_s_ = 0.0;
  std::string csv_ = "t_s,wall_s,rss_MiB\n";
};

nlohmann::ordered_json simulate(const sim::Scenario& s, int threads, sim::RunObserver* obs, sim::AgentLink* link = nullptr) {
  const auto t0 = std::chrono::steady_clock::now();
  sim::Simulator simulator(s, threads, link);
  const sim::RunSummary r = simulator.run(obs);
  sim::RunInfo info;
  info.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  info.threads = threads;
  return sim::summary_json(s, r, info);
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
  f.close();
  if (!f) throw std::runtime_error(path + ": cannot write the file");
}

void ResourceObserver::write(const std::string& path) const { write_text(path, csv_); }

void print_summary(const nlohmann::ordered_json& j, const std::string& dir) {
  // A number with its unit, or "none" (null: no obstacle in range, goal not reached).
  const auto num = [&](const char* k, const char* unit = "") -> std::string {
    const auto& v = j[k];
    if (v.is_null()) return "none";
    char buf[48];
    std::snprintf(buf, sizeof buf, "%.2f%s", v.get<double>(), unit);
    return buf;
  };
  std::printf("%s (seed %llu, %d UAVs, neighbors %s, obstacles %s, flight %s)\n", j["scenario"].get<std::string>().c_str(),
              static_cast<unsigned long long>(j["seed"].get<std::uint64_t>()), j["agents"].get<int>(),
              j["perception"]["neighbors"].get<std::string>().c_str(),
              j["perception"]["obstacles"].get<std::string>().c_str(), j["flight"].get<std::string>().c_str());
  std::printf("  collisions: %d UAV-UAV, %d UAV-obstacle, %d UAV-ground\n", j["collisions"]["uav_uav"].get<int>(),
              j["collisions"]["uav_obstacle"].get<int>(), j["collisions"]["uav_ground"].get<int>());
  std::printf("  min UAV distance %s, mean %s, min obstacle distance %s\n", num("min_uav_distance_m", " m").c_str(),
              num("mean_uav_distance_m", " m").c_str(), num("min_obstacle_distance_m", " m").c_str());
  std::printf("  goals reached %.0f %%, time to goal %s, order %s, deviation energy %s\n",
              100.0 * j["goal_reached_fraction"].get<double>(), num("time_to_goal_s", " s").c_str(), num("order").c_str(),
              num("deviation_energy").c_str());
  std::printf("  %.1f s simulated in %.2f s: %.1fx real time\n", j["sim_time_s"].get<double>(),
              j["wall_time_s"].get<double>(), j["realtime_factor"].is_null() ? 0.0 : j["realtime_factor"].get<double>());
  std::printf("results: %s/ (summary.json, metrics.csv, trajectories.csv, neighbors.csv, world.json)\n", dir.c_str());
  std::printf("replay:  uvswarm view %s   (3D in the browser; figures: make figures)\n", dir.c_str());
}

int cmd_run(const std::string& scenario, std::string out, std::optional<std::uint64_t> seed,
            const std::vector<std::string>& sets, bool quiet, int threads, const std::string& sil, bool sil_external,
            const std::string& rosbag, bool resources) {
  const sim::Scenario s = sim::load_scenario(scenario, sets, seed);
  if (!quiet)
    for (const std::string& w : s.warnings) std::fprintf(stderr, "%s: warning: %s\n", scenario.c_str(), w.c_str());
  if (sil_external && sil.empty()) throw world::InputError("--sil-external: only with --sil ros1");
#ifndef UVSWARM_ROSBAG
  if (!rosbag.empty())
    throw world::InputError("--rosbag: this uvswarm was built without ROS 1: run scripts/install-deps.sh (Debian's "
                            "ROS 1 packages), then rebuild (cmake -DUVSWARM_ROS=ON)");
#endif
#ifndef UVSWARM_SIL_ROS1
  if (!sil.empty())
    throw world::InputError("--sil ros1: this uvswarm was built without ROS 1: run scripts/install-deps.sh (Debian's "
                            "ROS 1 packages), then rebuild (cmake -DUVSWARM_ROS=ON)");
#endif
  if (out.empty()) out = "results/" + s.name;
  StagedDir dir(out);
  sim::CsvRecorder recorder(dir.path(), s);
  std::vector<sim::RunObserver*> outputs{&recorder};
#ifdef UVSWARM_ROSBAG
  std::unique_ptr<ros1::BagRecorder> bag;
  if (!rosbag.empty()) {
    bag = std::make_unique<ros1::BagRecorder>(rosbag, s);
    outputs.push_back(bag.get());
  }
#endif
  ResourceObserver resource_log;
  if (resources) outputs.push_back(&resource_log);
  TeeObserver tee(outputs);
  ProgressBar bar(s.name, quiet);
  ProgressObserver progress(&tee, bar, s.duration_s);
  nlohmann::ordered_json summary;
  if (sil.empty()) {
    summary = simulate(s, threads, &progress);
  } else {
#ifdef UVSWARM_SIL_ROS1
    // Software-in-the-loop: every agent in its own uvswarm_onboard_node process, over ROS 1.
    if (const std::string why = sil::unsupported(s); !why.empty()) throw world::InputError("--sil ros1: " + why);
    sil::Ros1Options o;
    o.scenario_path = std::filesystem::absolute(scenario).string();
    o.seed = seed;
    o.sets = sets;
    o.out_dir = dir.path();
    o.node_executable = (std::filesystem::read_symlink("/proc/self/exe").parent_path() / "uvswarm_onboard_node").string();
    o.poll = [] {
      if (g_interrupted) throw Interrupted{};
    };
    o.start_nodes = !sil_external;
#ifdef UVSWARM_ROSBAG
    o.bag = bag.get();  // The nodes report what their agents used at its samples.
#endif
    if (sil_external) o.connect_timeout_s = 600.0;
    sil::write_launch(s, o, dir.path() + "/sil.launch");
    if (sil_external)
      std::fprintf(stderr, "waiting up to 600 s for %d onboard nodes: start them with roslaunch %s/sil.launch\n",
                   s.swarm.count, dir.path().c_str());
    std::unique_ptr<sil::Ros1Link> link = sil::start(s, o);
    summary = simulate(s, threads, &progress, link.get());
    if (!quiet) std::fprintf(stderr, "%s\n", link->timing().c_str());
    link.reset();  // Stops the nodes (and a roscore it started) before the directory is committed.
#endif
  }
  bar.finish();
  recorder.close();
#ifdef UVSWARM_ROSBAG
  if (bag) bag->close();
#endif
  write_text(dir.path() + "/summary.json", summary.dump(2) + "\n");
  write_text(dir.path() + "/world.json", sim::world_json(s).dump(1) + "\n");
  if (resources) resource_log.write(dir.path() + "/resources.csv");
  dir.commit();
  if (!quiet) print_summary(summary, out);
  if (!quiet && !rosbag.empty()) std::printf("rosbag:  %s   (rosbag info / rosbag play; docs/ros.md)\n", rosbag.c_str());
  return kExitOk;
}

// "A..B" or "A,B,C" or "A".
std::vector<std::uint64_t> parse_seeds(const std::string& text) {
  std::vector<std::uint64_t> seeds;
  const auto to_u64 = [&](const std::string& t) {
    std::size_t used = 0;
    unsigned long long v = 0;
    try { v = std::stoull(t, &used); } catch (const std::exception&) { used = 0; }
    if (used != t.size() || t.empty() || t[0] == '-')
      throw world::InputError("--seeds " + text + ": expected A..B, A,B,C or A (non-negative integers)");
    return static_cast<std::uint64_t>(v);
  };
  const auto dots = text.find("..");
  if (dots != std::string::npos) {
    const auto a = to_u64(text.substr(0, dots)), b = to_u64(text.substr(dots + 2));
    if (b < a || b - a > 100000) throw world::InputError("--seeds " + text + ": the range is empty or too long");
    for (auto v = a; v <= b; ++v) seeds.push_back(v);
  } else {
    std::stringstream ss(text);
    for (std::string part; std::getline(ss, part, ',');) seeds.push_back(to_u64(part));
  }
  if (seeds.empty()) throw world::InputError("--seeds " + text + ": no seed given");
  return seeds;
}

struct GridAxis {
  std::string key;
  std::vector<std::string> values;
};

GridAxis parse_grid(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw world::InputError("--grid " + text + ": expected key=v1,v2,... e.g. --grid perception.neighbors.sigma_r=0,0.5");
  GridAxis axis{text.substr(0, eq), {}};
  std::stringstream ss(text.substr(eq + 1));
  for (std::string v; std::getline(ss, v, ',');) {
    if (v.empty()) throw world::InputError("--grid " + text + ": empty value");
    axis.values.push_back(v);
  }
  return axis;
}

// Writes DIR/shard.json when the run is a shard (shard.hpp).
void write_shard_record(const std::string& dir, const std::string& command, const nlohmann::ordered_json& identity,
                        const Shard& shard, std::size_t runs, const std::vector<std::string>& header,
                        const std::vector<TableRow>& rows, const std::vector<std::size_t>& kept) {
  if (!shard.on) return;
  write_text(dir + "/shard.json", shard_record(command, identity, shard, runs, header, rows, kept).dump(1) + "\n");
}

int cmd_sweep(const std::string& scenario, std::string out, const std::vector<std::string>& grids,
              const std::string& seeds_text, const std::vector<std::string>& sets, bool quiet, int jobs,
              const Shard& shard) {
  std::vector<GridAxis> axes;
  for (const auto& g : grids) axes.push_back(parse_grid(g));
  const std::vector<std::uint64_t> seeds = parse_seeds(seeds_text);

  // The cartesian product, grid-major and seed-minor; every run is validated before any runs.
  struct Job {
    std::vector<std::string> values;
    std::uint64_t seed;
    sim::Scenario scenario;
  };
  std::vector<Job> jobs_list;
  std::vector<std::size_t> idx(axes.size(), 0);
  for (bool more = true; more;) {
    std::vector<std::string> overrides = sets, values;
    for (std::size_t a = 0; a < axes.size(); ++a) {
      values.push_back(axes[a].values[idx[a]]);
      overrides.push_back(axes[a].key + "=" + values.back());
    }
    for (std::uint64_t seed : seeds) jobs_list.push_back({values, seed, sim::load_scenario(scenario, overrides, seed)});
    more = false;
    for (std::size_t a = axes.size(); a-- > 0;) {
      if (++idx[a] < axes[a].values.size()) { more = true; break; }
      idx[a] = 0;
    }
  }
  check_shard_size(shard, jobs_list.size(), "runs of this sweep");
  std::vector<std::size_t> mine;  // This shard's runs (all of them unsharded).
  for (std::size_t k = 0; k < jobs_list.size(); ++k)
    if (shard.has(k)) mine.push_back(k);
  if (out.empty()) out = "results/sweep-" + jobs_list.front().scenario.name;
  StagedDir dir(out);

  std::vector<nlohmann::ordered_json> results(jobs_list.size());
  std::atomic<std::size_t> next{0}, done{0};
  ProgressBar bar("sweep", quiet);
  std::mutex bar_mutex;
  const auto worker = [&] {
    for (std::size_t w; !g_interrupted && (w = next++) < mine.size();) {
      const std::size_t k = mine[w];
      results[k] = simulate(jobs_list[k].scenario, 1, nullptr);
      const std::size_t d = ++done;
      std::lock_guard<std::mutex> lock(bar_mutex);
      bar.update(static_cast<double>(d) / mine.size(), std::to_string(d) + "/" + std::to_string(mine.size()) + " runs");
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < std::max(1, std::min<int>(jobs, static_cast<int>(mine.size()))); ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  if (g_interrupted) throw Interrupted{};
  bar.finish();

  // sweep.csv: the grid keys, seed, then the summary fields.
  std::vector<std::string> header;
  for (const auto& a : axes) header.push_back(a.key);
  header.push_back("seed");
  std::vector<TableRow> rows;
  for (std::size_t k : mine) {
    TableRow row{k, {}, summary_cells(results[k]), results[k]["min_uav_distance_m"]};
    for (const auto& v : jobs_list[k].values) row.lead.push_back(csv_cell(v));
    row.lead.push_back(std::to_string(jobs_list[k].seed));
    rows.push_back(std::move(row));
  }
  write_text(dir.path() + "/sweep.csv", table_csv(header, rows));
  const nlohmann::ordered_json identity = {{"scenario", scenario}, {"scenario_fnv1a64", file_digest(scenario)},
                                           {"grid", grids}, {"seeds", seeds_text}, {"set", sets}};
  write_shard_record(dir.path(), "sweep", identity, shard, jobs_list.size(), header, rows, {});
  dir.commit();
  if (!quiet && shard.on) {
    std::printf("shard %s: %zu of %zu runs -> %s/sweep.csv (join the shards: uvswarm merge DIR... --out DIR)\n",
                shard.label().c_str(), mine.size(), jobs_list.size(), out.c_str());
  } else if (!quiet) {
    // One line per grid point: the collisions and the spread of the minimum distance over seeds.
    std::printf("%zu runs -> %s/sweep.csv\n", jobs_list.size(), out.c_str());
    for (std::size_t k = 0; k < jobs_list.size(); k += seeds.size()) {
      int coll = 0;
      double min_d = 1e300, sum_d = 0, goals = 0;
      for (std::size_t s = 0; s < seeds.size(); ++s) {
        const auto& r = results[k + s];
        coll += r["collisions"]["uav_uav"].get<int>() + r["collisions"]["uav_obstacle"].get<int>() +
                r["collisions"]["uav_ground"].get<int>();
        const double d = r["min_uav_distance_m"].is_null() ? 0.0 : r["min_uav_distance_m"].get<double>();
        min_d = std::min(min_d, d);
        sum_d += d;
        goals += r["goal_reached_fraction"].get<double>();
      }
      std::string label;
      for (std::size_t a = 0; a < axes.size(); ++a) label += axes[a].key + "=" + jobs_list[k].values[a] + " ";
      std::printf("  %s: collisions %d, min_uav_distance_m mean %.2f (worst %.2f), goals %.0f %%\n",
                  label.empty() ? "(no grid)" : label.c_str(), coll, sum_d / seeds.size(), min_d,
                  100.0 * goals / seeds.size());
    }
  }
  return kExitOk;
}

// `campaign`: N scenarios drawn from a family file, each run once (sim/family.hpp). Writes
// DIR/campaign.csv, DIR/draws/NNN.yaml and DIR/runs/NNN/ for the 3 draws with the smallest
// minimum distance. A shard runs its own draws and writes their files and its own 3 closest.
constexpr int kMaxDrawAttempts = 50;

int cmd_campaign(const std::string& family_path, std::string out, int n_draws, std::uint64_t seed,
                 const std::vector<std::string>& sets, bool quiet, int jobs, const Shard& shard) {
  sim::Family family = sim::load_family(family_path);
  // Every draw is built and validated before anything runs, in every shard alike; a draw that
  // cannot be built is redrawn.
  struct Job {
    sim::Draw draw;
    int attempts = 0;
  };
  std::vector<Job> jobs_list;
  std::map<std::string, int> redraw_reasons;
  int redraws = 0;
  for (int k = 0; k < n_draws; ++k) {
    for (int attempt = 0;; ++attempt) {
      std::string why;
      try {
        jobs_list.push_back({sim::draw_scenario(family, seed, k, attempt, sets), attempt + 1});
        break;
      } catch (const sim::PlacementError&) {
        why = "the start region cannot hold the swarm";
      } catch (const sim::DrawFailure& e) {
        why = e.what();
      }
      if (shard.has(static_cast<std::size_t>(k))) ++redraws, ++redraw_reasons[why];
      if (attempt + 1 >= kMaxDrawAttempts)
        throw world::InputError(family.file + ":1:1: draw " + std::to_string(k) + " could not be built in " +
                                std::to_string(kMaxDrawAttempts) + " attempts (the last: " + why +
                                "): widen the family's ranges");
    }
  }
  check_shard_size(shard, jobs_list.size(), "draws");
  std::vector<std::size_t> mine;  // This shard's draws (all of them unsharded).
  for (std::size_t k = 0; k < jobs_list.size(); ++k)
    if (shard.has(k)) mine.push_back(k);
  if (out.empty()) out = "results/campaign-" + family.name;
  StagedDir dir(out);
  std::filesystem::create_directories(dir.path() + "/draws");
  char name[24];
  for (std::size_t k : mine) {
    std::snprintf(name, sizeof name, "%03zu", k);
    write_text(dir.path() + "/draws/" + name + ".yaml", jobs_list[k].draw.yaml);
  }

  std::vector<nlohmann::ordered_json> results(jobs_list.size());
  std::atomic<std::size_t> next{0}, done{0};
  ProgressBar bar("campaign", quiet);
  std::mutex bar_mutex;
  const auto run_parallel = [&](const std::vector<std::size_t>& which, const auto& body) {
    next = 0;
    const auto worker = [&] {
      for (std::size_t w; !g_interrupted && (w = next++) < which.size();) body(which[w]);
    };
    std::vector<std::thread> pool;
    for (int t = 0; t < std::max(1, std::min<int>(jobs, static_cast<int>(which.size()))); ++t) pool.emplace_back(worker);
    for (auto& t : pool) t.join();
    if (g_interrupted) throw Interrupted{};
  };
  run_parallel(mine, [&](std::size_t k) {
    results[k] = simulate(jobs_list[k].draw.scenario, 1, nullptr);
    const std::size_t d = ++done;
    std::lock_guard<std::mutex> lock(bar_mutex);
    bar.update(static_cast<double>(d) / static_cast<double>(mine.size() + kKeptRuns),
               std::to_string(d) + "/" + std::to_string(mine.size()) + " draws");
  });

  // campaign.csv: draw, attempts, seed, the drawn values, then every summary field (seed aside).
  std::vector<std::string> header = {"draw", "attempts", "seed"};
  for (const auto& [key, v] : jobs_list.front().draw.values) header.push_back("draw." + key);
  std::vector<TableRow> rows;
  for (std::size_t k : mine) {
    const sim::Draw& d = jobs_list[k].draw;
    TableRow row{k, {std::to_string(k), std::to_string(jobs_list[k].attempts), std::to_string(d.scenario.seed)},
                 summary_cells(results[k]), results[k]["min_uav_distance_m"]};
    for (const auto& [key, v] : d.values) row.lead.push_back(sim::format_drawn(v));
    rows.push_back(std::move(row));
  }

  // The closest draws again, recorded (runs are deterministic: the same summary comes out).
  const std::vector<std::size_t> order = closest_rows(rows);
  run_parallel(order, [&](std::size_t k) {
    char run_name[24];
    std::snprintf(run_name, sizeof run_name, "%03zu", k);
    const std::string run_dir = dir.path() + "/runs/" + run_name;
    std::filesystem::create_directories(run_dir);
    const sim::Scenario& sc = jobs_list[k].draw.scenario;
    sim::CsvRecorder recorder(run_dir, sc);
    auto summary = simulate(sc, 1, &recorder);
    recorder.close();
    write_text(run_dir + "/summary.json", summary.dump(2) + "\n");
    write_text(run_dir + "/world.json", sim::world_json(sc).dump(1) + "\n");
    std::lock_guard<std::mutex> lock(bar_mutex);
    const std::size_t d = ++done;
    bar.update(static_cast<double>(d) / static_cast<double>(mine.size() + order.size()),
               "recording the closest draws");
  });
  bar.finish();

  write_text(dir.path() + "/campaign.csv", table_csv(header, rows));
  const nlohmann::ordered_json identity = {{"family", family_path}, {"family_fnv1a64", file_digest(family_path)},
                                           {"draws", n_draws}, {"seed", seed}, {"set", sets}};
  write_shard_record(dir.path(), "campaign", identity, shard, jobs_list.size(), header, rows, order);
  dir.commit();

  if (!quiet) {
    int contacts_uav = 0, contacts_obs = 0, contacts_ground = 0, draws_with_contact = 0, all_goals = 0, above_15 = 0, above_10 = 0;
    std::vector<double> mins;
    for (std::size_t k : mine) {
      const auto& r = results[k];
      const int cu = r["collisions"]["uav_uav"].get<int>(), co = r["collisions"]["uav_obstacle"].get<int>(),
                cg = r["collisions"]["uav_ground"].get<int>();
      contacts_uav += cu, contacts_obs += co, contacts_ground += cg;
      draws_with_contact += (cu + co + cg) > 0;
      all_goals += r["goal_reached_fraction"].get<double>() >= 1.0;
      const double d = r["min_uav_distance_m"].is_null() ? std::numeric_limits<double>::infinity()
                                                         : r["min_uav_distance_m"].get<double>();
      mins.push_back(d);
      above_15 += d >= 1.5, above_10 += d >= 1.0;
    }
    std::sort(mins.begin(), mins.end());
    const auto pct = [&](double q) { return mins[static_cast<std::size_t>(std::floor(q * (mins.size() - 1)))]; };
    const auto n = static_cast<double>(mine.size());
    const auto min_distance = [&](std::size_t k) {
      const auto& v = results[k]["min_uav_distance_m"];
      return v.is_null() ? std::numeric_limits<double>::infinity() : v.get<double>();
    };
    if (shard.on) std::printf("shard %s of ", shard.label().c_str());
    std::printf("%s: %zu draws (%d redrawn", family.name.c_str(), mine.size(), redraws);
    for (const auto& [why, c] : redraw_reasons) std::printf("; %d: %s", c, why.c_str());
    std::printf(") -> %s/campaign.csv\n", out.c_str());
    std::printf("  contacts: %d UAV-UAV, %d UAV-obstacle, %d UAV-ground (%d draws with a contact)\n", contacts_uav,
                contacts_obs, contacts_ground, draws_with_contact);
    std::printf("  min UAV distance: lowest %.2f m, 5th percentile %.2f m, median %.2f m; >= 1.5 m in %.0f %%, "
                ">= 1.0 m in %.0f %% of the draws\n",
                mins.front(), pct(0.05), pct(0.5), 100.0 * above_15 / n, 100.0 * above_10 / n);
    std::printf("  every goal reached in %.0f %% of the draws\n", 100.0 * all_goals / n);
    std::printf("  closest draws, recorded:");
    for (std::size_t k : order) std::printf(" %s/runs/%03zu (%.2f m)", out.c_str(), k, min_distance(k));
    std::printf("\n  replay one: uvswarm view %s/runs/%03zu   rerun one: uvswarm run %s/draws/%03zu.yaml\n",
                out.c_str(), order.front(), out.c_str(), order.front());
    if (shard.on) std::printf("  join the shards: uvswarm merge DIR... --out DIR\n");
  }
  return kExitOk;
}

// Reads an image file as 8-bit grayscale; InputError "PATH:1:1: cannot read the image" otherwise.
cv::Mat read_gray(const std::string& path) {
  cv::Mat img;
  std::ifstream probe(path, std::ios::binary);  // imread would log its own warning for a missing file.
  if (probe) img = cv::imread(path, cv::IMREAD_GRAYSCALE);
  if (img.empty() || img.type() != CV_8UC1) {
    std::string msg = path;
    msg.append(":1:1: cannot read the image");
    throw world::InputError(msg);
  }
  return img;
}

uvdar::ImageView view_of(const cv::Mat& m) {
  return uvdar::ImageView{m.data, m.cols, m.rows, static_cast<int>(m.step[0])};
}

// `uvdar-detect`: one JSON line per image, {"file": ..., "points": [[x, y], ...]} (x = column,
// y = row, pixels). Images are processed in order; an unreadable one stops the command (exit 2)
// and prints nothing for it.
int cmd_uvdar_detect(const std::vector<std::string>& images, int threshold, const std::string& mask_path) {
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  uvdar::DetectorParams params;
  params.threshold = threshold;
  uvdar::Detector detector(params);
  cv::Mat mask;
  if (!mask_path.empty()) mask = read_gray(mask_path);
  for (const std::string& path : images) {
    const cv::Mat img = read_gray(path);
    uvdar::ImageView mask_view{};
    if (!mask.empty()) {
      if (mask.cols != img.cols || mask.rows != img.rows) {
        std::string msg = mask_path;
        msg.append(":1:1: the mask is ").append(std::to_string(mask.cols)).append("x").append(std::to_string(mask.rows));
        msg.append(" px, the image ").append(path).append(" is ").append(std::to_string(img.cols)).append("x");
        msg.append(std::to_string(img.rows)).append(" px");
        throw world::InputError(msg);
      }
      mask_view = view_of(mask);
    }
    const auto points = detector.detect(view_of(img), mask.empty() ? nullptr : &mask_view);
    std::string line = "{\"file\": ";
    line.append(nlohmann::json(path).dump()).append(", \"points\": [");
    char buf[64];
    for (std::size_t i = 0; i < points.size(); ++i) {
      std::snprintf(buf, sizeof buf, "%s[%.3f, %.3f]", i ? ", " : "", points[i].x_px, points[i].y_px);
      line.append(buf);
    }
    line.append("]}\n");
    std::fputs(line.c_str(), stdout);
  }
  std::fflush(stdout);
  return kExitOk;
}

// `uvdar-eval`: the UVDAR benchmark (sim/uvdar_eval.hpp) -> DIR/uvdar_eval.json, and a short
// table on stdout.
int cmd_uvdar_eval(const std::string& out_arg, std::uint64_t seed, int episodes, const std::string& elevation,
                   const std::string& scenario, const std::vector<std::string>& sets, bool quiet) {
  const std::string out = out_arg.empty() ? "results/uvdar_eval" : out_arg;
  if (std::filesystem::exists(out) && !std::filesystem::is_directory(out))
    throw world::InputError("--out " + out + ": exists and is not a directory");
  sim::UvdarEvalOptions opt;
  if (!scenario.empty()) {
    // Only the onboard ranging and neighbor-filter settings are taken from the scenario.
    const sim::Scenario sc = sim::load_scenario(scenario, sets);
    opt.ranging = sc.neighbors.uvdar.ranging;
    opt.ranging.target_tilt_sigma_rad = sc.neighbors.uvdar.target_tilt_sigma_rad.value_or(0.0);  // Its targets are upright.
    opt.filter.decisive_reset = sc.neighbors.uvdar.decisive_reset;
  } else if (!sets.empty()) {
    throw world::InputError("--set needs --scenario (the settings are a scenario's)");
  }
  if (!elevation.empty()) {
    // LO,HI in degrees, -80 <= LO <= HI <= 80 (the lens' view ends near the poles).
    const auto comma = elevation.find(',');
    double lo = 0.0, hi = 0.0;
    std::size_t n_lo = 0, n_hi = 0;
    bool ok = comma != std::string::npos;
    try {
      if (ok) {
        lo = std::stod(elevation.substr(0, comma), &n_lo);
        hi = std::stod(elevation.substr(comma + 1), &n_hi);
        ok = n_lo == comma && n_hi == elevation.size() - comma - 1;
      }
    } catch (const std::exception&) {
      ok = false;
    }
    if (!ok || !(lo >= -80.0 && lo <= hi && hi <= 80.0))
      throw world::InputError("--elevation-deg " + elevation + ": give LO,HI in degrees with -80 <= LO <= HI <= 80");
    opt.elevation_min_rad = lo * std::numbers::pi / 180.0;
    opt.elevation_max_rad = hi * std::numbers::pi / 180.0;
  }
  StagedDir staged(out);
  opt.seed = seed;
  opt.episodes_per_speed = episodes;
  if (!quiet) std::fprintf(stderr, "uvdar-eval: %d episodes x 4 speeds x %d targets x %d frames, seed %llu ...\n",
                           episodes, opt.targets, opt.frames, static_cast<unsigned long long>(seed));
  const nlohmann::json j = sim::run_uvdar_eval(opt);
  {
    std::ofstream f(staged.path() + "/uvdar_eval.json");
    f << j.dump(2) << "\n";
    if (!f) throw std::runtime_error("cannot write " + staged.path() + "/uvdar_eval.json");
  }
  staged.commit();
  if (!quiet) {
    auto num = [](const nlohmann::json& v) { return v.is_number() ? v.get<double>() : std::nan(""); };
    const auto& o = j["overall"];
    std::printf("overall: rmse distance %.3f m, azimuth %.4f rad, elevation %.4f rad, position %.3f m; recall %.3f, "
                "precision %.3f, id accuracy %.4f, decode rate %.3f\n",
                num(o["rmse_distance_m"]), num(o["rmse_azimuth_rad"]), num(o["rmse_elevation_rad"]),
                num(o["rmse_position_m"]), num(o["detection_recall"]), num(o["detection_precision"]),
                num(o["id_accuracy"]), num(o["id_decode_rate"]));
    for (const char* b : {"2-5", "5-10", "10-15"}) {
      const auto& m = j["bins"][b];
      std::printf("%6s m: rmse distance %.3f m, azimuth %.4f rad, id accuracy %.4f\n", b, num(m["rmse_distance_m"]),
                  num(m["rmse_azimuth_rad"]), num(m["id_accuracy"]));
    }
    std::printf("id accuracy by speed (px/frame):");
    for (const auto& [k, v] : j["id_accuracy_by_speed"].items()) std::printf(" %s: %.4f", k.c_str(), num(v));
    std::printf("\ncrlb_ratio_distance %.3f; us per frame: detection %.1f, decoding %.1f, ranging+tracking %.1f, plain read %.1f\n",
                num(j["crlb_ratio_distance"]), num(j["us_per_frame"]["detection"]), num(j["us_per_frame"]["decoding"]),
                num(j["us_per_frame"]["ranging_tracking"]), num(j["us_per_frame"]["plain_read"]));
    std::printf("%s/uvdar_eval.json\n", out.c_str());
  }
  return kExitOk;
}

// `lidar-eval`: the lidar extraction benchmark (sim/lidar_eval.hpp) -> DIR/lidar_eval.json, and a
// short summary on stdout.
int cmd_lidar_eval(const std::string& out_arg, std::uint64_t seed, int layouts, bool quiet) {
  const std::string out = out_arg.empty() ? "results/lidar_eval" : out_arg;
  if (std::filesystem::exists(out) && !std::filesystem::is_directory(out))
    throw world::InputError("--out " + out + ": exists and is not a directory");
  StagedDir staged(out);
  sim::LidarEvalOptions opt;
  opt.seed = seed;
  opt.layouts = layouts;
  if (!quiet) std::fprintf(stderr, "lidar-eval: %d layouts x %d scans, seed %llu ...\n", layouts, opt.poses,
                           static_cast<unsigned long long>(seed));
  const nlohmann::json j = sim::run_lidar_eval(opt);
  {
    std::ofstream f(staged.path() + "/lidar_eval.json");
    f << j.dump(2) << "\n";
    if (!f) throw std::runtime_error("cannot write " + staged.path() + "/lidar_eval.json");
  }
  staged.commit();
  if (!quiet) {
    auto num = [](const nlohmann::json& v) { return v.is_number() ? v.get<double>() : std::nan(""); };
    std::printf("circles: precision %.4f, recall %.4f, mean centre error %.4f m (L/sqrt(3) rule: %.4f m)\n",
                num(j["circle_precision"]), num(j["circle_recall"]), num(j["mean_center_error_m"]),
                num(j["chord_rule_circles"]["mean_center_error_m"]));
    std::printf("lines: precision %.4f, recall %.4f; us per scan: extraction %.1f (CPU %.1f), scanner %.1f\n",
                num(j["line_precision"]), num(j["line_recall"]), num(j["us_per_scan"]["extraction"]),
                num(j["us_per_scan"]["extraction_cpu"]), num(j["us_per_scan"]["scanner"]));
    std::printf("%s/lidar_eval.json\n", out.c_str());
  }
  return kExitOk;
}

}  // namespace
}  // namespace uvswarm::cli

int main(int argc, char** argv) {
  using namespace uvswarm::cli;
  CLI::App app{"uvswarm: decentralized UAV swarms without communication, localizing each other with UV vision.\n"
               "Docs: README.md, docs/scenarios.md (scenario keys), docs/ARCHITECTURE.md."};
  app.require_subcommand(1);
  app.footer(
      "\nExamples:\n"
      "  uvswarm run scenarios/forest_9.yaml --out results/forest_9\n"
      "  uvswarm run scenarios/open_4.yaml --seed 3 --set perception.neighbors.model=noisy \\\n"
      "      --set perception.neighbors.sigma_r=0.3 --set perception.neighbors.sigma_azimuth=0.05\n"
      "  uvswarm sweep scenarios/forest_9.yaml --grid perception.neighbors.sigma_r=0,0.5,1,2 --seeds 1..5\n"
      "  uvswarm campaign scenarios/families/forest.yaml --draws 40 --out results/campaign-forest\n"
      "  uvswarm sweep scenarios/open_4.yaml --seeds 1..40 --shard 0/4 --out s/0   # ... 3/4, then:\n"
      "  uvswarm merge s/0 s/1 s/2 s/3 --out results/sweep-open_4\n"
      "  uvswarm uvdar-detect image_01.jpg image_02.jpg --threshold 40\n"
      "  uvswarm uvdar-eval --out results/uvdar_eval --seed 1\n"
      "  uvswarm lidar-eval --out results/lidar_eval --seed 1\n"
      "  uvswarm view results/forest_9      # replay in the browser: open the printed address\n"
      "Exit status: 0 when the run completed (collisions are results), 2 on bad input\n"
      "(one line: file:line:col: message), 1 when the output could not be written.");
  app.set_version_flag("--version", "uvswarm 0.1");

  std::string scenario, out, seed_text, seeds_text;
  std::vector<std::string> sets, grids;
  bool quiet = false;
  int threads = default_threads(), jobs = default_threads();
  std::string sil;  // run --sil: "ros1", or empty (in process).
  bool sil_external = false;
  std::string rosbag;  // run --rosbag FILE.bag
  bool resources = false;  // run --resources

  auto* run = app.add_subcommand("run", "Run one scenario; write DIR/summary.json, metrics.csv, trajectories.csv.");
  run->add_option("scenario", scenario, "Scenario YAML file (see scenarios/ and docs/scenarios.md)")->required();
  run->footer("\nWrites summary.json, metrics.csv, trajectories.csv and world.json; shows a progress bar on a\n"
              "terminal. Any scalar of the scenario can be set with --set dotted.key=value.");
  run->add_option("--out", out, "Output directory (default: results/<scenario name>); replaced whole on success");
  run->add_option("--seed", seed_text, "Seed of every random stream (overrides the file's 'seed')");
  run->add_option("--set", sets, "Override a scenario key, e.g. --set perception.neighbors.model=noisy (repeatable)");
  run->add_flag("--quiet,-q", quiet, "Print nothing but errors");
  run->add_option("--threads", threads, "Worker threads (results are identical for any count)")->check(CLI::Range(1, 256));
  run->add_option("--sil", sil, "Software-in-the-loop: every UAV's onboard software in its own ROS 1 node "
                                "(uvswarm_onboard_node), in lockstep; writes DIR/sil.launch (docs/ros.md)")
      ->check(CLI::IsMember({"ros1"}));
  run->add_flag("--sil-external", sil_external, "With --sil: start no onboard node, wait for nodes started elsewhere "
                                                "(roslaunch DIR/sil.launch, e.g. on other machines)");
  run->add_flag("--resources", resources, "Also write DIR/resources.csv: the process's resident memory (RSS) and "
                                          "wall time every 10 s of simulated time, for long runs (not deterministic)");
  run->add_option("--rosbag", rosbag, "Also record the run as a ROS 1 bag: /tf and each UAV's true and estimated "
                                      "odometry (docs/ros.md)");

  auto* sweep = app.add_subcommand("sweep", "Run the cartesian product of --grid values and --seeds, in parallel; "
                                            "write DIR/sweep.csv (one row per run).");
  sweep->add_option("scenario", scenario, "Scenario YAML file")->required();
  sweep->add_option("--grid", grids, "key=v1,v2,... (repeatable; the product is run)");
  sweep->add_option("--seeds", seeds_text, "Seeds: A..B, A,B,C or A")->required();
  sweep->add_option("--set", sets, "Override a scenario key for every run (repeatable)");
  sweep->add_option("--out", out, "Output directory (default: results/sweep-<scenario name>)");
  sweep->add_option("--jobs", jobs, "Runs in parallel")->check(CLI::Range(1, 256));
  sweep->add_flag("--quiet,-q", quiet, "Print nothing but errors");
  std::string shard_text;
  sweep->add_option("--shard", shard_text, "Run only part I of N (0 <= I < N): the runs k with k % N == I; writes "
                                           "DIR/shard.json too, for `uvswarm merge`");

  std::string family_path, campaign_seed = "1";
  int draws = 40;
  auto* campaign = app.add_subcommand("campaign", "Draw N scenarios from a family file (ranges instead of values), run "
                                                  "each; write DIR/campaign.csv and DIR/draws/NNN.yaml.");
  campaign->add_option("family", family_path, "Family YAML file (see scenarios/families/ and docs/scenarios.md)")->required();
  campaign->add_option("--draws", draws, "How many scenarios to draw (default 40)")->check(CLI::Range(1, 100000));
  campaign->add_option("--seed", campaign_seed, "Seed of the draws (default 1): the same seed draws the same scenarios");
  campaign->add_option("--set", sets, "Override a scenario key of every draw, e.g. --set flight.model=kinematic (repeatable)");
  campaign->add_option("--out", out, "Output directory (default: results/campaign-<family name>); replaced whole on success");
  campaign->add_option("--jobs", jobs, "Runs in parallel")->check(CLI::Range(1, 256));
  campaign->add_flag("--quiet,-q", quiet, "Print nothing but errors");
  campaign->add_option("--shard", shard_text, "Run only part I of N (0 <= I < N): the draws k with k % N == I; "
                                              "writes their files, its own 3 closest runs and DIR/shard.json");
  campaign->footer("\nWrites campaign.csv (one row per draw: draw, attempts, seed, the drawn values as draw.*, then every\n"
                   "summary field), draws/NNN.yaml (each drawn scenario, runnable with `uvswarm run`) and runs/NNN/\n"
                   "(the full run directories of the 3 draws with the smallest minimum distance, for `uvswarm view`).\n"
                   "A draw that cannot be built (its start region cannot hold the swarm, ...) is drawn again and\n"
                   "counted. A bad family file: exit 2 with one line file:line:col: message, no directory written.");

  std::vector<std::string> merge_dirs;
  auto* merge = app.add_subcommand("merge", "Join the --shard I/N outputs of one sweep or campaign into what the "
                                            "unsharded run writes (sweep.csv; campaign.csv, draws/, runs/).");
  merge->add_option("dirs", merge_dirs, "The shards' output directories, all N of them, in any order")->required();
  merge->add_option("--out", out, "Output directory; replaced whole on success")->required();
  merge->add_flag("--quiet,-q", quiet, "Print nothing but errors");
  merge->footer("\nRefuses (exit 2, one line, nothing written) directories that are not shards, shards of different\n"
                "sweeps or campaigns (scenario or family file, grid, seeds, --set, draws), a shard given twice, a\n"
                "missing or unfinished shard. Tools: tools/slurm/ (Slurm job arrays; README).");

  std::vector<std::string> images;
  std::string mask_path;
  int threshold = uvswarm::uvdar::DetectorParams{}.threshold;
  auto* detect = app.add_subcommand("uvdar-detect", "Detect UVDAR markers (bright UV points) in image files; "
                                                    "print one JSON line per image.");
  detect->add_option("images", images, "Image files (any format OpenCV reads; converted to 8-bit grayscale)")
      ->required();
  detect->add_option("--threshold", threshold,
                     "Minimum marker intensity [gray levels]; the ring around it must be darker by threshold/2")
      ->check(CLI::Range(1, 255));
  detect->add_option("--mask", mask_path, "Mask image of the same size: pixels that are 0 are ignored");
  detect->footer("\nOutput, one line per image: {\"file\": \"...\", \"points\": [[x, y], ...]} with x = column,\n"
                 "y = row, in pixels (sub-pixel centroids; (0, 0) is the centre of the top-left pixel).\n"
                 "An unreadable image: exit 2 with \"PATH:1:1: cannot read the image\".");

  std::string eval_seed = "1";
  int eval_episodes = 6;
  auto* eval = app.add_subcommand("uvdar-eval", "The UVDAR accuracy benchmark: rendered frames of moving targets through "
                                                "the onboard pipeline; write DIR/uvdar_eval.json.");
  eval->add_option("--out", out, "Output directory (default: results/uvdar_eval); replaced whole on success");
  eval->add_option("--seed", eval_seed, "Seed (default 1)");
  eval->add_option("--episodes", eval_episodes, "Episodes per image speed (default 6: >= 11,000 target-frames)")
      ->check(CLI::Range(1, 1000));
  std::string eval_elevation;
  eval->add_option("--elevation-deg", eval_elevation,
                   "Targets' elevation band LO,HI, degrees (default -20,20; e.g. -50,-30: neighbors seen from above)");
  std::string eval_scenario;
  eval->add_option("--scenario", eval_scenario,
                   "Take the onboard ranging and neighbor-filter settings (perception.neighbors.uvdar.yaw_grid, "
                   "border_margin, outlier, unexplained_missing, misfit_to_bearing, refine_yaw, target_tilt_sigma, decisive_reset) from this scenario");
  eval->add_option("--set", sets, "Override a key of --scenario, e.g. --set perception.neighbors.uvdar.yaw_grid=144 (repeatable)");
  eval->add_flag("--quiet,-q", quiet, "Print nothing but errors");
  eval->footer("\nOne static observer with the default camera pair; episodes of 10 targets 2-15 m away, random\n"
               "relative yaw, moving so that their markers' image speed is 0.3, 1.5, 3 or 6 px/frame. Fields of\n"
               "uvdar_eval.json: docs/uvdar.md.");

  std::string lidar_seed = "1";
  int lidar_layouts = uvswarm::sim::LidarEvalOptions{}.layouts;
  auto* lidar_eval = app.add_subcommand("lidar-eval", "The lidar extraction benchmark: scans of random forests and wall "
                                                      "layouts through the onboard extraction; write DIR/lidar_eval.json.");
  lidar_eval->add_option("--out", out, "Output directory (default: results/lidar_eval); replaced whole on success");
  lidar_eval->add_option("--seed", lidar_seed, "Seed (default 1)");
  lidar_eval->add_option("--layouts", lidar_layouts, "Random layouts, 20 scans each (default 60)")->check(CLI::Range(1, 100000));
  lidar_eval->add_flag("--quiet,-q", quiet, "Print nothing but errors");
  lidar_eval->footer("\nHalf the layouts are walls only, half forests of trunks with walls; scans from random poses\n"
                     "(tilt up to 0.05 rad) with the RPLiDAR A3 model. Fields of lidar_eval.json: docs/lidar.md.");

  FigureDataOptions figure_data;  // `figure-data` (figure_data.hpp)
  add_figure_data_command(app, figure_data);

  view::ViewOptions view_options;  // `view` (view.hpp)
  view::add_view_command(app, view_options);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : kExitBadInput;
  }

  // A signal ignored by the parent stays ignored (a shell's background job ignores SIGINT).
  for (int sig : {SIGINT, SIGTERM})
    if (std::signal(sig, on_signal) == SIG_IGN) std::signal(sig, SIG_IGN);
  try {
    if (*run) {
      std::optional<std::uint64_t> seed;
      if (!seed_text.empty()) {
        const auto seeds = parse_seeds(seed_text);
        if (seeds.size() != 1) throw uvswarm::world::InputError("--seed " + seed_text + ": give one seed");
        seed = seeds.front();
      }
      return cmd_run(scenario, out, seed, sets, quiet, threads, sil, sil_external, rosbag, resources);
    }
    if (*campaign) {
      const auto seeds = parse_seeds(campaign_seed);
      if (seeds.size() != 1) throw uvswarm::world::InputError("--seed " + campaign_seed + ": give one seed");
      return cmd_campaign(family_path, out, draws, seeds.front(), sets, quiet, jobs, parse_shard(shard_text));
    }
    if (*merge) return cmd_merge(merge_dirs, out, quiet);
    if (*detect) return cmd_uvdar_detect(images, threshold, mask_path);
    if (*view_options.command) return view::cmd_view(view_options.dir, view_options.port, g_interrupted);
    if (*figure_data.command) return run_figure_data_command(figure_data);
    if (*lidar_eval) {
      const auto seeds = parse_seeds(lidar_seed);
      if (seeds.size() != 1) throw uvswarm::world::InputError("--seed " + lidar_seed + ": give one seed");
      return cmd_lidar_eval(out, seeds.front(), lidar_layouts, quiet);
    }
    if (*eval) {
      const auto seeds = parse_seeds(eval_seed);
      if (seeds.size() != 1) throw uvswarm::world::InputError("--seed " + eval_seed + ": give one seed");
      return cmd_uvdar_eval(out, seeds.front(), eval_episodes, eval_elevation, eval_scenario, sets, quiet);
    }
    return cmd_sweep(scenario, out, grids, seeds_text, sets, quiet, jobs, parse_shard(shard_text));
  } catch (const Interrupted&) {
    std::fprintf(stderr, "\nuvswarm: interrupted; no results written\n");
    return kExitInterrupted;
  } catch (const uvswarm::world::InputError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "uvswarm: %s\n", e.what());
    return kExitFailure;
  }
}
