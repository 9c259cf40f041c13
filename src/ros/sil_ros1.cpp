// `uvswarm run --sil ros1`: the simulator as a ROS 1 node (docs/ros.md). Per UAV i it publishes
// /uav<i>/sensor_frame and subscribes /uav<i>/command; /clock follows the simulated time. Each
// tick waits for every UAV's command of that tick (lockstep), so the run is the in-process run.
#include "sil_ros1.hpp"

#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>

#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <condition_variable>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "bag_recorder.hpp"
#include "child_process.hpp"
#include "inline_queue.hpp"
#include "ros_messages.hpp"
#include "sil_convert.hpp"

namespace uvswarm::sil {

namespace {

using Clock = rosgraph_msgs::Clock_<ros1::Allocator<void>>;
using steady = std::chrono::steady_clock;

using Child = ros1::ChildProcess;  // roscore and the nodes this command started.

struct MasterUri {
  std::string host;
  int port = 11311;
};

MasterUri parse_uri(const std::string& uri) {
  // http://HOST:PORT[/]
  MasterUri m;
  std::string rest = uri;
  const std::string scheme = "http://";
  if (rest.rfind(scheme, 0) == 0) rest = rest.substr(scheme.size());
  while (!rest.empty() && rest.back() == '/') rest.pop_back();
  const auto colon = rest.rfind(':');
  m.host = rest.substr(0, colon);
  if (colon != std::string::npos) m.port = std::atoi(rest.substr(colon + 1).c_str());
  if (m.host.empty() || m.port <= 0 || m.port > 65535) throw std::runtime_error("ROS_MASTER_URI " + uri + ": expected http://HOST:PORT");
  return m;
}

bool is_loopback(const std::string& host) {
  return host == "localhost" || host == "127.0.0.1" || host.rfind("127.", 0) == 0 || host == "::1";
}

// Something listens on host:port (the master's XML-RPC port).
bool reachable(const MasterUri& m) {
  addrinfo hints{}, *res = nullptr;
  hints.ai_socktype = SOCK_STREAM;
  if (getaddrinfo(m.host.c_str(), std::to_string(m.port).c_str(), &hints, &res) != 0) return false;
  bool ok = false;
  for (addrinfo* a = res; a && !ok; a = a->ai_next) {
    const int fd = socket(a->ai_family, a->ai_socktype, a->ai_protocol);
    if (fd < 0) continue;
    ok = connect(fd, a->ai_addr, a->ai_addrlen) == 0;
    close(fd);
  }
  freeaddrinfo(res);
  return ok;
}

std::string xml_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '&') o += "&amp;";
    else if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '"') o += "&quot;";
    else o += c;
  }
  return o;
}

std::string seed_text(const Ros1Options& o) { return o.seed ? std::to_string(*o.seed) : std::string(); }

// Wall times on a log scale (bins 5 % wide from 1 us): quantiles within 5 %, in fixed memory.
class LatencyHistogram {
 public:
  void add(double s) {
    const double us = std::max(s * 1e6, 1.0);
    const auto k = std::min(static_cast<std::size_t>(std::log(us) / std::log(kRatio)), bins_.size() - 1);
    ++bins_[k];
    ++count_;
    sum_s_ += s;
    max_s_ = std::max(max_s_, s);
  }
  long count() const { return count_; }
  double mean_s() const { return count_ ? sum_s_ / static_cast<double>(count_) : 0.0; }
  double max_s() const { return max_s_; }
  double quantile_s(double q) const {  // The upper edge of the bin that holds it.
    const auto want = static_cast<long>(std::ceil(q * static_cast<double>(count_)));
    long seen = 0;
    for (std::size_t k = 0; k < bins_.size(); ++k)
      if ((seen += bins_[k]) >= want) return std::min(std::pow(kRatio, static_cast<double>(k + 1)) * 1e-6, max_s_);
    return max_s_;
  }

 private:
  static constexpr double kRatio = 1.05;
  std::array<long, 400> bins_{};  // Up to 1.05^400 us: beyond any timeout.
  long count_ = 0;
  double sum_s_ = 0.0, max_s_ = 0.0;
};

class Link final : public Ros1Link {
 public:
  Link(const sim::Scenario& sc, const Ros1Options& o)
      : n_(sc.swarm.count), timeout_s_(o.answer_timeout_s), poll_(o.poll), bag_(o.bag) {
    namespace fs = std::filesystem;
    const std::string logs = o.out_dir + "/sil_logs";
    fs::create_directories(logs);
    const char* env_uri = std::getenv("ROS_MASTER_URI");
    const std::string uri = env_uri && *env_uri ? env_uri : "http://127.0.0.1:11311";
    const MasterUri m = parse_uri(uri);
    // A master on loopback: this process and the nodes it starts talk over 127.0.0.1 too (roscpp
    // would otherwise advertise the host name).
    if (is_loopback(m.host) && !std::getenv("ROS_IP") && !std::getenv("ROS_HOSTNAME")) setenv("ROS_IP", "127.0.0.1", 1);
    if (!reachable(m)) {
      if (!is_loopback(m.host))
        throw std::runtime_error("no ROS master at " + uri + " (ROS_MASTER_URI), and it is not on loopback: start roscore there");
      roscore_ = std::make_unique<Child>(std::vector<std::string>{"roscore", "-p", std::to_string(m.port)}, logs + "/roscore.log");
      const auto end = steady::now() + std::chrono::seconds(30);
      while (!reachable(m)) {
        if (o.poll) o.poll();
        if (!roscore_->running() || steady::now() > end)
          throw std::runtime_error("roscore did not come up on " + uri + " (" + roscore_->log_tail() + ")");
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
    }
    setenv("ROS_MASTER_URI", uri.c_str(), 1);  // For the nodes.
    ros::M_string remap{{"__master", uri}};
    ros::init(remap, "uvswarm_sim", ros::init_options::NoSigintHandler | ros::init_options::NoRosout);
    {
      const auto end = steady::now() + std::chrono::seconds(30);
      while (!ros::master::check()) {
        if (steady::now() > end) throw std::runtime_error("the ROS master at " + uri + " does not answer");
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
    }
    nh_ = std::make_unique<ros::NodeHandle>();
    // A roscore of ours: its rosout reads /use_sim_time once, as it starts, and would then take every
    // tick's /clock for nothing (two thread wake-ups each). Set it once rosout has read it: rosout
    // advertises /rosout_agg after its start-up (its node shows on the master before, with its services).
    if (roscore_) {
      const auto end = steady::now() + std::chrono::seconds(10);
      for (ros::master::V_TopicInfo topics; steady::now() < end; std::this_thread::sleep_for(std::chrono::milliseconds(20))) {
        if (ros::master::getTopics(topics) &&
            std::any_of(topics.begin(), topics.end(), [](const ros::master::TopicInfo& t) { return t.name == "/rosout_agg"; }))
          break;
        if (o.poll) o.poll();
      }
    }
    ros::param::set("/use_sim_time", true);
    clock_pub_ = nh_->advertise<Clock>("/clock", 10);
    frames_.resize(static_cast<std::size_t>(n_));
    answered_.assign(static_cast<std::size_t>(n_), -1);
    reports_.resize(static_cast<std::size_t>(n_));
    published_.resize(static_cast<std::size_t>(n_));
    for (int i = 0; i < n_; ++i) {
      const std::string ns = "/uav" + std::to_string(i);
      ros::param::set(ns + "/onboard/scenario", o.scenario_path);
      ros::param::set(ns + "/onboard/agent", i);
      ros::param::set(ns + "/onboard/seed", seed_text(o));
      ros::param::set(ns + "/onboard/set", o.sets);
      frame_pubs_.push_back(nh_->advertise<ros1::SilFrame>(ns + "/sensor_frame", 10));
      // Each command is taken in the thread that read it (one thread switch less per tick).
      ros::SubscribeOptions so;
      so.init<ros1::SilCommand>(ns + "/command", 10,
                                [this, i](const boost::shared_ptr<const ros1::SilCommand>& c) { on_command(i, *c); });
      so.transport_hints = ros::TransportHints().tcpNoDelay();
      so.callback_queue = &inline_queue_;
      command_subs_.push_back(nh_->subscribe(so));
    }
    for (int i = 0; o.start_nodes && i < n_; ++i)
      nodes_.push_back(std::make_unique<Child>(
          std::vector<std::string>{o.node_executable, "__ns:=/uav" + std::to_string(i), "__name:=onboard"},
          logs + "/uav" + std::to_string(i) + ".log"));
    // Frames published before a node's subscription is connected would be lost.
    const auto end = steady::now() + std::chrono::duration<double>(o.connect_timeout_s);
    for (;;) {
      bool all = true;
      for (int i = 0; i < n_; ++i)
        all = all && frame_pubs_[static_cast<std::size_t>(i)].getNumSubscribers() > 0 &&
              command_subs_[static_cast<std::size_t>(i)].getNumPublishers() > 0;
      if (all) break;
      check_nodes();
      if (o.poll) o.poll();
      if (steady::now() > end)
        throw std::runtime_error("the onboard nodes did not connect within " + std::to_string(static_cast<int>(o.connect_timeout_s)) +
                                 " s" + (o.start_nodes ? " (logs: " + logs + ")" : std::string(" (started elsewhere: sil.launch)")));
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }

  ~Link() override {
    command_subs_.clear();
    frame_pubs_.clear();
    clock_pub_.shutdown();
    nh_.reset();
    if (ros::isInitialized()) ros::shutdown();
    nodes_.clear();
    roscore_.reset();
  }

  void exchange(long tick, const std::vector<agent::SensorFrame>& frames, std::vector<agent::Command>& commands,
                std::vector<sim::AgentStatus>& status) override {
    const auto t0 = steady::now();
    const bool report = bag_ && bag_->sampled_tick() == tick;  // A bag sample: the agents report.
    {
      std::lock_guard<std::mutex> lock(mutex_);
      tick_ = tick;
      report_ = report;
      commands_ = &commands;
      status_ = &status;
      answers_ = 0;
    }
    for (int i = 0; i < n_; ++i) {
      const auto k = static_cast<std::size_t>(i);
      ros1::to_msg(frames[k], tick, frames_[k]);
      frames_[k].report = report;
      bytes_ += ros::serialization::serializationLength(frames_[k]);
      {
        std::lock_guard<std::mutex> lock(mutex_);  // The answer may come before publish returns.
        published_[k] = steady::now();
      }
      frame_pubs_[k].publish(frames_[k]);
    }
    const auto t1 = steady::now();
    {
      std::unique_lock<std::mutex> lock(mutex_);
      auto last_progress = t1;
      int before = answers_;
      while (answers_ < n_ && !error_) {
        if (answered_cv_.wait_for(lock, std::chrono::milliseconds(100)) == std::cv_status::no_timeout) continue;
        // 100 ms without the last answer: the nodes, Ctrl-C, the timeout.
        if (answers_ > before) {
          before = answers_;
          last_progress = steady::now();
        } else if (std::chrono::duration<double>(steady::now() - last_progress).count() > timeout_s_) {
          for (int i = 0; i < n_; ++i)
            if (answered_[static_cast<std::size_t>(i)] != tick)
              throw std::runtime_error("uav" + std::to_string(i) + "'s onboard node did not answer tick " + std::to_string(tick) +
                                       (nodes_.empty() ? std::string() : " (log: " + nodes_[static_cast<std::size_t>(i)]->log_tail() + ")"));
        }
        lock.unlock();
        check_nodes();
        if (poll_) poll_();
        if (!ros::ok()) throw std::runtime_error("ROS shut down");
        lock.lock();
      }
      if (error_) throw std::runtime_error(*error_);
    }
    if (report) bag_->on_reports(frames.front().t_s, reports_);
    // The tick's time once its exchange is done: the nodes take it in while the simulator steps the
    // world, not ahead of their frames.
    Clock clock;
    clock.clock = ros1::stamp_of(frames.front().t_s);
    clock_pub_.publish(clock);
    const auto t2 = steady::now();
    send_s_ += std::chrono::duration<double>(t1 - t0).count();
    wait_s_ += std::chrono::duration<double>(t2 - t1).count();
    ++ticks_;
    if (poll_) poll_();
  }

  std::string timing() const override {
    char buf[640];
    const double per = ticks_ ? 1e6 / static_cast<double>(ticks_) : 0.0;
    const double messages = std::max<double>(static_cast<double>(latency_.count()), 1.0);
    const double wall_s = send_s_ + wait_s_;
    std::snprintf(buf, sizeof buf,
                  "SIL: %ld ticks; per tick %.0f us sending %d frames (%.1f kB each, %.0f MB/s of wall time), %.0f us waiting "
                  "for the commands; per frame, published to its command back: mean %.0f us, p50 %.0f, p99 %.0f, max %.0f, "
                  "of which in the node %.0f us converting and %.0f us in the agent's step",
                  ticks_, send_s_ * per, n_, static_cast<double>(bytes_) / messages / 1e3,
                  wall_s > 0.0 ? static_cast<double>(bytes_) / wall_s / 1e6 : 0.0, wait_s_ * per, latency_.mean_s() * 1e6,
                  latency_.quantile_s(0.5) * 1e6, latency_.quantile_s(0.99) * 1e6, latency_.max_s() * 1e6,
                  node_convert_s_ / messages * 1e6, node_step_s_ / messages * 1e6);
    return buf;
  }

 private:
  // In roscpp's poll thread (inline_queue_), while exchange waits.
  void on_command(int i, const ros1::SilCommand& c) {
    std::lock_guard<std::mutex> lock(mutex_);
    // Not this tick's, or this UAV's second answer to it: ignored.
    if (static_cast<long>(c.tick) != tick_ || answered_[static_cast<std::size_t>(i)] == tick_) return;
    if (c.throttle.size() > static_cast<std::size_t>(flight::kMaxMotors)) {
      error_ = "uav" + std::to_string(i) + "'s command has " + std::to_string(c.throttle.size()) + " motors";
      answered_cv_.notify_one();
      return;
    }
    if (c.report.size() != (report_ ? 1u : 0u)) {
      error_ = "uav" + std::to_string(i) + "'s command of tick " + std::to_string(tick_) + " has " + std::to_string(c.report.size()) +
               " reports, not " + (report_ ? "the 1 the bag asked for" : "0");
      answered_cv_.notify_one();
      return;
    }
    if (report_) reports_[static_cast<std::size_t>(i)] = c.report.front();
    ros1::from_msg(c, (*commands_)[static_cast<std::size_t>(i)], (*status_)[static_cast<std::size_t>(i)]);
    answered_[static_cast<std::size_t>(i)] = tick_;
    if (++answers_ == n_) answered_cv_.notify_one();
    latency_.add(std::chrono::duration<double>(steady::now() - published_[static_cast<std::size_t>(i)]).count());
    node_convert_s_ += c.node_convert_s;
    node_step_s_ += c.node_step_s;
  }

  void check_nodes() {
    for (std::size_t i = 0; i < nodes_.size(); ++i)
      if (!nodes_[i]->running())
        throw std::runtime_error("uav" + std::to_string(i) + "'s onboard node exited (log: " + nodes_[i]->log_tail() + ")");
    if (roscore_ && !roscore_->running()) throw std::runtime_error("roscore exited (log: " + roscore_->log_tail() + ")");
  }

  int n_;
  double timeout_s_;
  std::function<void()> poll_;
  ros1::BagRecorder* bag_;
  std::unique_ptr<Child> roscore_;
  std::vector<std::unique_ptr<Child>> nodes_;
  ros1::InlineCallbackQueue inline_queue_;  // Outlives the subscriptions (declared before them).
  // What on_command (roscpp's poll thread) and exchange share.
  std::mutex mutex_;
  std::condition_variable answered_cv_;
  int answers_ = 0;                          // This tick's answers so far.
  std::unique_ptr<ros::NodeHandle> nh_;
  ros::Publisher clock_pub_;
  std::vector<ros::Publisher> frame_pubs_;
  std::vector<ros::Subscriber> command_subs_;
  std::vector<ros1::SilFrame> frames_;  // Reused: no allocation per tick once sized.
  std::vector<long> answered_;          // Per UAV: the last tick answered.
  long tick_ = -1;
  bool report_ = false;                   // This tick's frames ask for reports.
  std::vector<ros1::SilReport> reports_;  // This tick's, per UAV (when report_).
  std::vector<agent::Command>* commands_ = nullptr;
  std::vector<sim::AgentStatus>* status_ = nullptr;
  std::optional<std::string> error_;
  long ticks_ = 0;
  double send_s_ = 0.0, wait_s_ = 0.0;
  std::vector<steady::time_point> published_;  // Per UAV: when this tick's frame went out.
  LatencyHistogram latency_;
  std::uint64_t bytes_ = 0;                     // Frames serialized, all ticks.
  double node_convert_s_ = 0.0, node_step_s_ = 0.0;
};

}  // namespace

std::string unsupported(const sim::Scenario& sc) {
  if (sc.flight.collision_avoidance) return "flight.collision_avoidance (the supervisor's radio) is relayed in process only";
  return {};
}

void write_launch(const sim::Scenario& sc, const Ros1Options& o, const std::string& path) {
  std::ofstream f(path);
  // No double hyphen inside an XML comment.
  f << "<!-- The onboard nodes of scenario " << xml_escape(sc.name) << " (" << sc.swarm.count
    << " UAVs) for uvswarm's software-in-the-loop, one per namespace /uavN.\n"
       "     Start the simulator with the options sil ros1 and sil-external of uvswarm run (it then starts no node): docs/ros.md.\n"
       "     Needs ROS_PACKAGE_PATH to hold the directory of uvswarm_onboard_node (its package.xml names it uvswarm),\n"
       "     and ROS_MASTER_URI / ROS_IP set for the ROS network. -->\n"
       "<launch>\n"
       "  <param name=\"/use_sim_time\" value=\"true\"/>\n";
  for (int i = 0; i < sc.swarm.count; ++i) {
    f << "  <group ns=\"uav" << i << "\">\n"
      << "    <node pkg=\"uvswarm\" type=\"uvswarm_onboard_node\" name=\"onboard\" output=\"log\" required=\"true\">\n"
      << "      <param name=\"scenario\" value=\"" << xml_escape(o.scenario_path) << "\"/>\n"
      << "      <param name=\"agent\" value=\"" << i << "\"/>\n"
      << "      <param name=\"seed\" type=\"str\" value=\"" << xml_escape(seed_text(o)) << "\"/>\n"
      << "      <rosparam param=\"set\">[";
    for (std::size_t k = 0; k < o.sets.size(); ++k) {
      // A YAML list of single-quoted strings ('' is a quote).
      std::string q;
      for (char c : o.sets[k]) q += c == '\'' ? std::string("''") : std::string(1, c);
      f << (k ? ", " : "") << "'" << xml_escape(q) << "'";
    }
    f << "]</rosparam>\n"
      << "    </node>\n"
      << "  </group>\n";
  }
  f << "</launch>\n";
  f.close();
  if (!f) throw std::runtime_error(path + ": cannot write the file");
}

std::unique_ptr<Ros1Link> start(const sim::Scenario& sc, const Ros1Options& options) {
  return std::make_unique<Link>(sc, options);
}

}  // namespace uvswarm::sil
