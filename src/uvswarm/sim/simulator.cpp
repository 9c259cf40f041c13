#include "uvswarm/sim/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <string>

#include "uvswarm/geometry/check.hpp"
#include "uvswarm/sim/metrics.hpp"

namespace uvswarm::sim {

namespace {

constexpr double kCloseRange_m = 3.0;  // Pairs nearer than this are checked every tick.
constexpr int kMinParallelAgents = 32;  // Below this, a tick runs on the caller's thread.
constexpr double kAirborne_m = 0.1;     // Full flight: above this height (truth) a UAV flies; at rest it sits at 0.
constexpr double kOnGround_m = 0.02;    // At or below this height (truth) a UAV touches the ground.
constexpr double kMinProgress_m = 1.0;  // Less progress toward the goals than this leaves the path ratio undefined.

long period_ticks(double rate_hz, double dt_s) {
  return std::max(1L, std::lround(1.0 / (rate_hz * dt_s)));
}

std::uint64_t pair_key(int a, int b) {
  return (static_cast<std::uint64_t>(std::min(a, b)) << 32) | static_cast<std::uint32_t>(std::max(a, b));
}

}  // namespace

agent::AgentConfig agent_config(const Scenario& sc, int i) {
  agent::AgentConfig c = sc.swarm.agent;
  if (sc.flight.model == FlightModel::kFull) {
    c.mission.takeoff_altitude_m = sc.swarm.start.positions_W[static_cast<std::size_t>(i)].z();
    c.radio_id = i;
    if (sc.flight.land && sc.flight.landing_pad_spacing_m > 0.0) {
      c.mission.landing_pad_offset_W = agent::landing_pad_offset(i, sc.flight.landing_pad_spacing_m);
      c.mission.landing_pad_radius_m = 0.5 * sc.flight.landing_pad_spacing_m;
    }
  }
  return c;
}

AgentStatus status_of(const agent::Onboard& a) {
  AgentStatus s;
  if (const agent::FlightStack* st = a.flight_stack()) {
    s.estimate = st->flight_estimate();
    s.takeoff_done_s = st->takeoff_done_s();
    s.landed_s = st->landed_s();
    s.landing = st->landing() || st->landed_s().has_value();
    s.mpc = st->mpc_stats();
    s.frame_jump_m = st->largest_frame_shift_m();
    s.frame_jump_t_s = st->largest_frame_shift_t_s();
  }
  s.avoidance_manoeuvres = a.avoidance_manoeuvres();
  s.lidar = a.lidar_counts();
  s.failsafe = a.failsafe();
  s.failsafe_t_s = a.failsafe_t_s();
  s.cameras_doubts = a.cameras_doubts();
  return s;
}

Simulator::Simulator(const Scenario& sc, int threads, AgentLink* link)
    : sc_(sc),
      pool_(std::max(1, threads)),
      obstacles_(sc.world, std::max(sc.obstacles.range_m, 1.0)),
      neighbor_period_ticks_(period_ticks(sc.neighbors.rate_hz, sc.dt_s)),
      obstacle_period_ticks_(period_ticks(sc.obstacles.rate_hz, sc.dt_s)) {
  const int n = sc.swarm.count;
  UVSWARM_CHECK(static_cast<int>(sc.swarm.start.positions_W.size()) == n, "one start position per UAV");
  UVSWARM_CHECK(sc.dt_s > 0.0 && sc.neighbors.rate_hz > 0.0 && sc.obstacles.rate_hz > 0.0, "validated rates");
  state_.p_W = sc.swarm.start.positions_W;
  state_.v_W.assign(n, Vec3::Zero());
  state_.yaw_rad.assign(n, sc.swarm.start.yaw_rad);
  state_.R_HB.assign(n, Mat3::Identity());
  agents_.reserve(n);
  if (sc.flight.model == FlightModel::kFull) {
    // Every UAV rests on the ground below its start position and climbs to its start altitude.
    flight_ = std::make_unique<FlightSim>(sc);
    for (int i = 0; i < n; ++i) {
      agents_.emplace_back(agent_config(sc, i));
      state_.p_W[i] = flight_->body(i).p_W;
    }
    estimate_error_.assign(n, {});
  } else {
    for (int i = 0; i < n; ++i) agents_.emplace_back(agent_config(sc, i));
  }
  if (link) {
    UVSWARM_CHECK(!sc.flight.collision_avoidance, "the supervisor's radio is relayed in process only");
    link_ = link;
    remote_commands_.resize(n);
    remote_status_.resize(n);
  }
  frames_.resize(n);
  for (auto& f : frames_) {
    f.neighbors.reserve(64);
    f.circles.reserve(64);
    f.lines.reserve(8);
  }
  commands_.resize(n);
  for (int i = 0; i < n; ++i) neighbor_rng_.emplace_back(sc.seed, static_cast<std::uint64_t>(i), world::kStreamNeighborNoise);
  pending_.resize(n);
  scratch_.resize(n);
  for (auto& s : scratch_) s.reserve(64);
  goals_reached_.assign(n, 0);
  in_obstacle_contact_.assign(n, 0);
  on_ground_.assign(n, 1);  // Until first seen above kAirborne_m: a start in the air is no touch.
  ground_touches_.assign(n, 0);
  nonfinite_.assign(n, 0);
  smoothness_.resize(n);
  for (int i = 0; i < n; ++i) {
    Smoothness& m = smoothness_[i];
    m.p_prev_W = m.leg_start_W = state_.p_W[i];
    m.v_prev_W = state_.v_W[i];
  }
  lattice_spacing_m_ = sc.output.lattice_spacing_m > 0.0 ? sc.output.lattice_spacing_m
                                                         : swarm::pair_equilibrium_spacing_m(sc.swarm.agent.model);
  if (sc.neighbors.model == NeighborModel::kUvdar || sc.neighbors.model == NeighborModel::kUvdarPoints) {
    uv_obstacles_ = std::make_unique<ObstacleIndex>(sc.world, sc.neighbors.uvdar.max_range_m + 1.0);
    uv_ = std::make_unique<UvSensorSim>(sc, *uv_obstacles_);
    // Each agent decides right after its frames are rendered, so they can go to per-thread scratch;
    // a link sends them all at once, so they must last the tick.
    uv_->keep_images(link_ != nullptr);
    for (auto& f : frames_) {
      f.uv.resize(static_cast<std::size_t>(uv_->cameras()));
      for (auto& cam : f.uv) cam.points.reserve(256);  // uvdar-points: no frame allocates.
    }
  }
  if (sc.obstacles.model == ObstacleModel::kLidar) {
    lidar_ = std::make_unique<LidarSensorSim>(sc, obstacles_);
    for (auto& f : frames_) lidar_->init_frame(f);
  }
  summary_.min_uav_distance_m = std::numeric_limits<double>::infinity();
  summary_.min_obstacle_distance_m = std::numeric_limits<double>::infinity();
  summary_.lattice_spacing_m = lattice_spacing_m_;
}

void Simulator::sense_and_decide(int begin, int end, bool neighbor_tick, bool obstacle_tick) {
  const double t = state_.t_s;
  for (int i = begin; i < end; ++i) {
    agent::SensorFrame& frame = frames_[i];
    frame.clear_outputs();
    frame.t_s = t;
    if (!radio_inbox_.empty()) frame.radio.assign(radio_inbox_.begin(), radio_inbox_.end());
    if (flight_) {
      // Full flight: the flight controller's sensors; the onboard estimator makes the own state.
      flight_->sense(i, state_.tick, t, frame.flight);
    } else {
      // Ideal self-localization at the kinematic level.
      frame.own.p_W = state_.p_W[i];
      frame.own.v_W = state_.v_W[i];
      frame.own.yaw_rad = state_.yaw_rad[i];
    }

    if (uv_) {
      const UvTruth truth{t, &state_.p_W, &state_.v_W, &state_.yaw_rad, sc_.neighbors.uvdar.body_fixed ? &state_.R_HB : nullptr};
      uv_->sense(i, truth, uv_grid_, frame);
    } else if (neighbor_tick) {
      auto& measured = scratch_[i];
      measured.clear();
      synthesize_neighbors(sc_.neighbors, i, t, state_.p_W, state_.yaw_rad, perception_grid_, neighbor_rng_[i], measured);
      if (sc_.neighbors.latency_s <= 0.0) {
        frame.neighbors.assign(measured.begin(), measured.end());
        frame.neighbors_updated = true;
      } else {
        for (const auto& d : measured) pending_[i].push_back({t + sc_.neighbors.latency_s, d});
      }
    }
    if (!pending_[i].empty() && pending_[i].front().deliver_t_s <= t + 1e-9) {
      auto& q = pending_[i];
      std::size_t k = 0;
      for (; k < q.size() && q[k].deliver_t_s <= t + 1e-9; ++k) frame.neighbors.push_back(q[k].det);
      q.erase(q.begin(), q.begin() + static_cast<long>(k));
      frame.neighbors_updated = true;
    }
    if (obstacle_tick && lidar_) {
      lidar_->sense(i, t, state_.p_W, state_.yaw_rad, sc_.obstacles.lidar.body_fixed ? state_.R_HB[i] : Mat3::Identity(), lidar_grid_, frame);
    } else if (obstacle_tick) {
      synthesize_obstacles(sc_.obstacles, obstacles_, state_.p_W[i], state_.yaw_rad[i], sc_.swarm.body_radius_m, frame);
      frame.obstacles_updated = true;
    }

    if (link_) continue;  // The agents answer in step(), all at once.
    const agent::Command& cmd = agents_[i].step(frame);
    if (uv_ && !uv_->keeps_images())
      for (auto& f : frame.uv) f.image = {};  // Scratch: the thread's next agent renders there.
    accept_command(i, cmd, flight_ ? &agents_[i].flight_stack()->flight_estimate() : nullptr);
  }
}

void Simulator::accept_command(int i, agent::Command cmd, const flight::FlightEstimate* estimate) {
  if (!cmd.v_ref_W.allFinite() || !std::isfinite(cmd.yaw_ref_rad)) {
    // A numerical fault in the onboard software: hover, and count it.
    ++nonfinite_[i];
    cmd.v_ref_W.setZero();
    cmd.yaw_ref_rad = state_.yaw_rad[i];
  }
  if (flight_ && !cmd.throttle.allFinite()) {
    // The same fault in the flight stack: hold the hover throttle, and count it.
    ++nonfinite_[i];
    cmd.throttle.setConstant(sc_.flight.airframe.motor_count, flight::Airframe(sc_.flight.airframe).hover_throttle());
  }
  commands_[i] = cmd;
  if (flight_) {
    // The estimate this command was made from, against the truth at the same time.
    const flight::FlightEstimate& e = *estimate;
    if (e.valid) {
      EstimateError& err = estimate_error_[i];
      const Vec3 dp = e.p_W - state_.p_W[i];
      err.p2 += dp.squaredNorm();
      err.h2 += dp.head<2>().squaredNorm();
      err.z2 += dp.z() * dp.z();
      err.v2 += (e.v_W - state_.v_W[i]).squaredNorm();
      Vec3 bias = flight_->gnss_state(i).bias_W;
      if (sc_.flight.range_finder) bias.z() = 0.0;
      err.c2 += (dp - bias).squaredNorm();
      ++err.n;
    }
  }
}

void Simulator::fly(int begin, int end) {
  // Kinematic flight: first-order velocity tracking with acceleration and speed limits.
  const FlightParams& f = sc_.flight;
  const double dt = sc_.dt_s;
  if (flight_) {
    // Full flight: the rigid body under the agent's motor commands; SimState follows it.
    for (int i = begin; i < end; ++i) {
      flight_->fly(i, commands_[i].throttle, state_.t_s, dt, state_.p_W[i], state_.v_W[i], state_.yaw_rad[i], state_.R_HB[i]);
    }
    return;
  }
  for (int i = begin; i < end; ++i) {
    Vec3& v = state_.v_W[i];
    Vec3& p = state_.p_W[i];
    Vec3 a = (commands_[i].v_ref_W - v) / f.time_constant_s;
    const double a_norm = a.norm();
    if (a_norm > f.max_accel_mps2) a *= f.max_accel_mps2 / a_norm;
    v += a * dt;
    const double speed = v.norm();
    if (speed > f.max_speed_mps) v *= f.max_speed_mps / speed;
    p += v * dt;
    if (p.z() < 0.0) {  // The ground.
      p.z() = 0.0;
      v.z() = std::max(0.0, v.z());
    }
    state_.yaw_rad[i] = commands_[i].yaw_ref_rad;
  }
}

void Simulator::check_contacts() {
  const int n = sc_.swarm.count;
  const double contact_m = 2.0 * sc_.swarm.body_radius_m;
  const auto& p = state_.p_W;
  contact_grid_.build(p, std::max(kCloseRange_m, contact_m));
  uav_contacts_next_.clear();
  for (int i = 0; i < n; ++i) {
    contact_grid_.for_each_within(p[i], std::max(kCloseRange_m, contact_m), [&](int j) {
      if (j <= i) return;
      const double d = (p[i] - p[j]).norm();
      summary_.min_uav_distance_m = std::min(summary_.min_uav_distance_m, d);
      if (d < contact_m) uav_contacts_next_.push_back(pair_key(i, j));
    });
    const double d_obs = obstacles_.nearest_distance(p[i]);
    summary_.min_obstacle_distance_m = std::min(summary_.min_obstacle_distance_m, d_obs);
    const bool in_contact = d_obs < sc_.swarm.body_radius_m;
    if (in_contact && !in_obstacle_contact_[i]) ++summary_.collisions_uav_obstacle;
    in_obstacle_contact_[i] = in_contact;
    // The ground: a touch from flight (a landing is one; the summary takes it off).
    if (!on_ground_[i] && p[i].z() <= kOnGround_m) {
      on_ground_[i] = 1;
      ++ground_touches_[i];
    } else if (on_ground_[i] && p[i].z() > kAirborne_m) {
      on_ground_[i] = 0;
    }
  }
  std::sort(uav_contacts_next_.begin(), uav_contacts_next_.end());
  for (std::uint64_t key : uav_contacts_next_)
    if (!std::binary_search(uav_contacts_.begin(), uav_contacts_.end(), key)) ++summary_.collisions_uav_uav;
  std::swap(uav_contacts_, uav_contacts_next_);

  // Goal progress, from the truth.
  const auto& goals = sc_.swarm.goals_W;
  for (int i = 0; i < n; ++i) {
    int& k = goals_reached_[i];
    if (k < static_cast<int>(goals.size()) && (p[i] - goals[k]).norm() <= sc_.swarm.goal_radius_m) ++k;
  }
}

void Simulator::track_smoothness() {
  const auto& goals = sc_.swarm.goals_W;
  const int n_goals = static_cast<int>(goals.size());
  for (std::size_t i = 0; i < smoothness_.size(); ++i) {
    Smoothness& m = smoothness_[i];
    const Vec3& p = state_.p_W[i];
    const Vec3& v = state_.v_W[i];
    // Horizontal acceleration, on ticks flown throughout (kinematic flight never rests on the ground).
    if (!flight_ || (m.p_prev_W.z() > kAirborne_m && p.z() > kAirborne_m)) {
      m.accel_integral_mps += (v - m.v_prev_W).head<2>().norm();
      m.airborne_s += sc_.dt_s;
    }
    // Path and progress until the final goal; a leg ends where its goal was reached.
    if (m.legs_closed < n_goals) {
      m.path_m += (p - m.p_prev_W).head<2>().norm();
      for (; m.legs_closed < goals_reached_[i]; ++m.legs_closed) {
        const auto g = goals[static_cast<std::size_t>(m.legs_closed)].head<2>();
        m.progress_m += (m.leg_start_W.head<2>() - g).norm() - (p.head<2>() - g).norm();
        m.leg_start_W = p;
      }
    }
    m.p_prev_W = p;
    m.v_prev_W = v;
  }
}

void Simulator::relay_radio() {
  // In agent order (deterministic whatever the thread count); delivered at the next tick.
  radio_outbox_.clear();
  for (const auto& a : agents_)
    if (const agent::PredictionMessage* m = a.broadcast()) radio_outbox_.push_back(*m);
  radio_messages_ += static_cast<long>(radio_outbox_.size());
  std::swap(radio_inbox_, radio_outbox_);
}

void Simulator::step(RunObserver* sample) {
  const bool neighbor_tick = state_.tick % neighbor_period_ticks_ == 0;
  const bool obstacle_tick = state_.tick % obstacle_period_ticks_ == 0;
  if (neighbor_tick && !uv_) perception_grid_.build(state_.p_W, sc_.neighbors.range_m);
  if (uv_) uv_grid_.build(state_.p_W, sc_.neighbors.uvdar.max_range_m);
  if (obstacle_tick && lidar_) lidar_grid_.build(state_.p_W, lidar_->query_radius_m());
  const int n = sc_.swarm.count;
  // Software-in-the-loop: every frame out, every command of this tick back (lockstep).
  const auto decide_remote = [&] {
    link_->exchange(state_.tick, frames_, remote_commands_, remote_status_);
    for (int i = 0; i < n; ++i) accept_command(i, remote_commands_[i], flight_ ? &remote_status_[i].estimate : nullptr);
  };
  if (link_) sample = nullptr;  // The onboard state is in the agents' processes.
  // Rendering and decoding UV frames is heavy: worth the workers from two agents on.
  if (n < (uv_ ? 2 : kMinParallelAgents)) {
    // Waking workers costs more than a handful of agents.
    sense_and_decide(0, n, neighbor_tick, obstacle_tick);
    if (link_) decide_remote();
    if (sample) sample->on_sample(*this);
    fly(0, n);
  } else {
    pool_.parallel_for(n, [&](int b, int e) { sense_and_decide(b, e, neighbor_tick, obstacle_tick); });
    if (link_) decide_remote();
    if (sample) sample->on_sample(*this);
    pool_.parallel_for(n, [&](int b, int e) { fly(b, e); });
  }
  if (sc_.flight.collision_avoidance) relay_radio();
  ++state_.tick;
  state_.t_s = static_cast<double>(state_.tick) * sc_.dt_s;
  check_contacts();
  track_smoothness();
}

double Simulator::goal_reached_fraction() const {
  const auto n_goals = static_cast<double>(sc_.swarm.goals_W.size());
  if (n_goals == 0.0) return 1.0;
  long reached = 0;
  for (int k : goals_reached_) reached += k;
  return static_cast<double>(reached) / (static_cast<double>(sc_.swarm.count) * n_goals);
}

MetricsRow Simulator::compute_metrics(bool costly) {
  MetricsRow row;
  row.t_s = state_.t_s;
  const auto& p = state_.p_W;
  const metrics::PairStats ps = metrics::pair_distances(p);
  row.mean_uav_distance_m = ps.mean_m;
  row.min_uav_distance_m = ps.min_m;
  row.mean_nearest_neighbor_m = ps.mean_nearest_m;
  summary_.min_uav_distance_m = std::min(summary_.min_uav_distance_m, ps.min_m);
  row.min_obstacle_distance_m = std::numeric_limits<double>::infinity();
  for (const Vec3& q : p) row.min_obstacle_distance_m = std::min(row.min_obstacle_distance_m, obstacles_.nearest_distance(q));
  const double r_n = sc_.swarm.agent.model.neighbor_radius_m;
  metric_grid_.build(p, std::max(r_n, 1.2 * lattice_spacing_m_));
  row.order = metrics::order(p, state_.v_W, r_n, metric_grid_);
  row.deviation_energy = metrics::deviation_energy(p, lattice_spacing_m_, metric_grid_);
  if (costly) {
    const int comps = metrics::components(p, r_n, metric_grid_);
    row.union_value = metrics::union_metric(static_cast<int>(p.size()), comps);
    row.connectivity = metrics::connectivity(p, r_n, metric_grid_, comps);
  }
  row.goal_reached_fraction = goal_reached_fraction();
  return row;
}

RunSummary Simulator::run(RunObserver* obs) {
  const long total_ticks = std::lround(sc_.duration_s / sc_.dt_s);
  const long metrics_period = period_ticks(sc_.output.metrics_rate_hz, sc_.dt_s);
  const long costly_period = period_ticks(sc_.output.connectivity_rate_hz, sc_.dt_s);
  const long trajectory_period = period_ticks(sc_.output.trajectory_rate_hz, sc_.dt_s);
  const long progress_period = std::max(1L, total_ticks / 200);
  const std::size_t n_goals = sc_.swarm.goals_W.size();
  double order_sum = 0.0, energy_sum = 0.0, mean_sum = 0.0, settled_sum = 0.0;
  long samples = 0, settled_samples = 0;
  for (;;) {
    const long k = state_.tick;
    const bool sample = k % trajectory_period == 0 && obs;
    if (sample) obs->on_trajectory(state_);
    if (k % metrics_period == 0) {
      const MetricsRow row = compute_metrics(k % costly_period == 0);
      order_sum += row.order;
      energy_sum += row.deviation_energy;
      mean_sum += row.mean_uav_distance_m;
      ++samples;
      if (k >= 0.8 * static_cast<double>(total_ticks)) {
        settled_sum += row.mean_nearest_neighbor_m;
        ++settled_samples;
      }
      if (obs) obs->on_metrics(row);
    }
    if (n_goals > 0 && !summary_.time_to_goal_s &&
        std::all_of(goals_reached_.begin(), goals_reached_.end(), [&](int g) { return g == static_cast<int>(n_goals); }))
      summary_.time_to_goal_s = state_.t_s;
    if (k >= total_ticks) break;
    if (obs && k % progress_period == 0) obs->on_progress(static_cast<double>(k) / static_cast<double>(total_ticks));
    step(sample ? obs : nullptr);
  }
  if (obs) obs->on_progress(1.0);
  summary_.sim_time_s = state_.t_s;
  summary_.order = samples ? order_sum / samples : 0.0;
  summary_.deviation_energy = samples ? energy_sum / samples : 0.0;
  summary_.mean_uav_distance_m = samples ? mean_sum / samples : 0.0;
  summary_.settled_spacing_m = settled_samples ? settled_sum / settled_samples : 0.0;
  summary_.goal_reached_fraction = goal_reached_fraction();
  // Why a UAV missed a goal (or started a failsafe): its own self-check's words, else the clock.
  summary_.agents_why.clear();
  summary_.cameras_doubted = 0;
  for (std::size_t i = 0; i < agents_.size(); ++i) {
    const AgentStatus st = link_ ? remote_status_[i] : status_of(agents_[i]);
    summary_.cameras_doubted += st.cameras_doubts;
    const int goals = static_cast<int>(sc_.swarm.goals_W.size());
    if (st.failsafe == agent::Failsafe::kNone && goals_reached_[i] >= goals) continue;
    RunSummary::AgentWhy w;
    w.agent = static_cast<int>(i);
    w.goals_reached = goals_reached_[i];
    char t[32];
    if (st.failsafe != agent::Failsafe::kNone) {
      w.failsafe = agent::to_string(st.failsafe);
      w.failsafe_t_s = st.failsafe_t_s;
      std::snprintf(t, sizeof t, "%.1f", st.failsafe_t_s);
      w.why = (st.landed_s ? "landed after " : "landing after ") + w.failsafe + " at " + t + " s";
    } else {
      std::snprintf(t, sizeof t, "%.1f", state_.t_s);
      w.why = std::string(st.landed_s ? "landed" : "flying") + " at the end of the run (" + t + " s), goal " +
              std::to_string(goals_reached_[i] + 1) + " of " + std::to_string(goals) + " not reached";
      if (st.frame_jump_m > 0.0) {  // The goals lie in a GNSS frame that jumped: they moved that much.
        char j[64];
        std::snprintf(j, sizeof j, " after its position jumped %.1f m at %.1f s", st.frame_jump_m, st.frame_jump_t_s);
        w.why += j;
      }
    }
    summary_.agents_why.push_back(std::move(w));
  }
  for (int c : nonfinite_) summary_.numerical_warnings += c;
  // Smoothness: per UAV, then the mean over the UAVs where it is defined; an open leg ends here.
  double accel_sum = 0.0, ratio_sum = 0.0;
  int accel_uavs = 0, ratio_uavs = 0;
  for (std::size_t i = 0; i < smoothness_.size(); ++i) {
    const Smoothness& m = smoothness_[i];
    if (m.airborne_s > 0.0) {
      accel_sum += m.accel_integral_mps / m.airborne_s;
      ++accel_uavs;
    }
    double progress_m = m.progress_m;
    if (m.legs_closed < static_cast<int>(n_goals)) {
      const auto g = sc_.swarm.goals_W[static_cast<std::size_t>(m.legs_closed)].head<2>();
      progress_m += (m.leg_start_W.head<2>() - g).norm() - (state_.p_W[i].head<2>() - g).norm();
    }
    if (n_goals > 0 && progress_m >= kMinProgress_m) {
      ratio_sum += m.path_m / progress_m;
      ++ratio_uavs;
    }
  }
  summary_.mean_horizontal_accel_mps2.reset();
  summary_.path_ratio.reset();
  if (accel_uavs > 0) summary_.mean_horizontal_accel_mps2 = accel_sum / accel_uavs;
  if (ratio_uavs > 0) summary_.path_ratio = ratio_sum / ratio_uavs;
  if (uv_) {
    const auto c = uv_->counts();
    summary_.uv_frames = c.frames;
    summary_.uv_frames_lost = c.lost;
    summary_.uv_frames_with_sun = c.with_sun;
  }
  // What the faults injected, from the sensors and bodies they were injected into.
  summary_.faults = flight_ ? flight_->fault_counts() : FaultCounts{};
  if (uv_) {
    summary_.faults.uv_frames_darkened = uv_->counts().darkened;
    summary_.faults.uv_frames_delayed = uv_->counts().delayed;
  }
  if (lidar_) summary_.faults.laser_scans_replaced = lidar_->fault_scans();
  // Ground contacts: every touch from flight but the last of a UAV that rests on the ground landing
  // (or landed), its touch-down (taken off below, with the flight stack's status).
  summary_.collisions_uav_ground = std::accumulate(ground_touches_.begin(), ground_touches_.end(), 0);
  if (flight_) {
    FlightSummary& fs = summary_.flight;
    fs = {};
    fs.radio_messages = radio_messages_;
    EstimateError sum;
    long iterations = 0;
    for (std::size_t i = 0; i < agents_.size(); ++i) {
      const AgentStatus st = link_ ? remote_status_[i] : status_of(agents_[i]);
      if (st.takeoff_done_s) {
        ++fs.took_off;
        fs.takeoff_time_max_s = std::max(fs.takeoff_time_max_s, *st.takeoff_done_s);
      }
      if (st.landed_s) ++fs.landed;
      if (st.landing && on_ground_[i] && ground_touches_[i] > 0) --summary_.collisions_uav_ground;
      fs.avoidance_manoeuvres += st.avoidance_manoeuvres;
      const flight::MpcStats& m = st.mpc;
      fs.mpc_solves += m.solves;
      iterations += m.iterations;
      fs.mpc_max_iterations = std::max(fs.mpc_max_iterations, m.max_iterations);
      fs.mpc_inexact += m.inexact;
      fs.mpc_failures += m.failures;
      fs.mpc_softened += m.softened;
      const EstimateError& e = estimate_error_[i];
      sum.p2 += e.p2, sum.h2 += e.h2, sum.z2 += e.z2, sum.v2 += e.v2, sum.c2 += e.c2, sum.n += e.n;
    }
    fs.mpc_mean_iterations = fs.mpc_solves ? static_cast<double>(iterations) / static_cast<double>(fs.mpc_solves) : 0.0;
    if (sum.n > 0) {
      const auto n = static_cast<double>(sum.n);
      fs.estimator_rmse_m = std::sqrt(sum.p2 / n);
      fs.estimator_horizontal_rmse_m = std::sqrt(sum.h2 / n);
      fs.estimator_vertical_rmse_m = std::sqrt(sum.z2 / n);
      fs.estimator_velocity_rmse_mps = std::sqrt(sum.v2 / n);
      fs.estimator_bias_corrected_rmse_m = std::sqrt(sum.c2 / n);
    }
  }
  if (lidar_) {
    summary_.lidar_scans = lidar_->scans();
    summary_.lidar_injected_garbage = lidar_->garbage_scans();
    summary_.lidar = {};
    for (std::size_t i = 0; i < agents_.size(); ++i) {
      const agent::LidarCounts c = link_ ? remote_status_[i].lidar : agents_[i].lidar_counts();
      summary_.lidar.scans += c.scans;
      summary_.lidar.garbage_scans += c.garbage_scans;
      summary_.lidar.invalid_returns += c.invalid_returns;
      summary_.lidar.neighbor_groups += c.neighbor_groups;
      summary_.lidar.circles += c.circles;
      summary_.lidar.lines += c.lines;
    }
  }
  return summary_;
}

}  // namespace uvswarm::sim
