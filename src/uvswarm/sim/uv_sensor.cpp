#include "uvswarm/sim/uv_sensor.hpp"

#include <algorithm>
#include <cmath>

#include "uvswarm/geometry/check.hpp"
#include "uvswarm/geometry/shapes.hpp"
#include "uvswarm/uvdar/camera_model.hpp"

namespace uvswarm::sim {

namespace {

using geometry::Mat3;
using geometry::Vec2;

constexpr double kOtherBodyRadius_m = 0.2;  // A UAV body that hides LEDs behind it, m.

// Distance between two 2D segments and the parameter (along p0-p1) of the closest approach.
double segment_distance_2d(const Vec2& p0, const Vec2& p1, const Vec2& a, const Vec2& b, double& t_on_p) {
  const Vec2 d = p1 - p0, e = b - a;
  const double den = d.x() * e.y() - d.y() * e.x();
  if (std::abs(den) > 1e-12) {
    const Vec2 w = a - p0;
    const double t = (w.x() * e.y() - w.y() * e.x()) / den;
    const double u = (w.x() * d.y() - w.y() * d.x()) / den;
    if (t >= 0.0 && t <= 1.0 && u >= 0.0 && u <= 1.0) {
      t_on_p = t;
      return 0.0;
    }
  }
  double best = 1e300;
  auto consider_point_on_p = [&](const Vec2& q) {  // q on a-b, closest on p0-p1
    const double len2 = d.squaredNorm();
    const double t = len2 > 0.0 ? std::clamp((q - p0).dot(d) / len2, 0.0, 1.0) : 0.0;
    const double dist = (p0 + t * d - q).norm();
    if (dist < best) { best = dist; t_on_p = t; }
  };
  consider_point_on_p(a);
  consider_point_on_p(b);
  for (double t : {0.0, 1.0}) {
    const Vec2 q = p0 + t * d;
    const double dist = (geometry::closest_point_on_segment(a, b, q) - q).norm();
    if (dist < best) { best = dist; t_on_p = t; }
  }
  return best;
}

// Does the segment from -> to pass through an obstacle inflated by `inflate_m`?
bool blocked_by_obstacles(const ObstacleIndex& index, const Vec3& from, const Vec3& to, double inflate_m) {
  const world::World& w = index.world();
  const Vec2 p0 = from.head<2>(), p1 = to.head<2>(), d = p1 - p0;
  const double len2 = d.squaredNorm();
  for (int id : index.candidates(from)) {
    if (id >= 0) {
      const auto& c = w.cylinders[static_cast<std::size_t>(id)];
      const double t = len2 > 0.0 ? std::clamp((c.center_W - p0).dot(d) / len2, 0.0, 1.0) : 0.0;
      if ((p0 + t * d - c.center_W).norm() < c.radius_m + inflate_m) {
        const double z = from.z() + t * (to.z() - from.z());
        if (z <= c.height_m + inflate_m) return true;
      }
    } else {
      const auto& wall = w.walls[static_cast<std::size_t>(-1 - id)];
      double t = 0.0;
      if (segment_distance_2d(p0, p1, wall.a_W, wall.b_W, t) < 0.5 * wall.thickness_m + inflate_m) {
        const double z = from.z() + t * (to.z() - from.z());
        if (z <= wall.height_m + inflate_m) return true;
      }
    }
  }
  return false;
}

// Distance from point c to the segment a-b (3D).
double point_segment_distance(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 d = b - a;
  const double len2 = d.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((c - a).dot(d) / len2, 0.0, 1.0) : 0.0;
  return (a + t * d - c).norm();
}

uvdar::Renderer make_renderer(const UvdarSettings& cfg, std::uint64_t seed) {
  uvdar::RenderParams p = uvdar::default_render_params();
  p.exposure_s = cfg.exposure_s;
  world::Rng pool(seed, 0, world::kStreamUvdarPool);
  return uvdar::Renderer(p, pool);
}

}  // namespace

UvSensorSim::UvSensorSim(const Scenario& sc, const ObstacleIndex& obstacles)
    : sc_(sc),
      obstacles_(obstacles),
      cfg_(sc.neighbors.uvdar),
      book_(cfg_.blink == uvdar::BlinkMode::kBinary ? uvdar::binary_codebook(cfg_.fps) : uvdar::frequency_codebook(cfg_.fps)),
      layout_(cfg_.led_layout),
      camera_(uvdar::default_camera()),
      mounts_(uvdar::camera_rig(cfg_.cameras)),
      renderer_(make_renderer(cfg_, sc.seed)) {
  marker_points_B_ = layout_.marker_points_B();
  leds_at_ = layout_.leds_at_markers();
  for (const auto& m : mounts_) masks_.push_back(uvdar::own_body_mask(camera_, m, uvdar::AirframeShape{}));
  const int n = sc.swarm.count;
  agents_.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    world::Rng clock(sc.seed, static_cast<std::uint64_t>(i), world::kStreamUvdarClock);
    AgentState a{0.0, 0.0, 0, world::Rng(sc.seed, static_cast<std::uint64_t>(i), world::kStreamUvdarImage), {}, {}, {}, {}, {}, {}, {}};
    a.led_phase_s = clock.uniform() / cfg_.fps;
    a.trigger_phase_s = clock.uniform() / cfg_.fps;
    a.blobs.resize(mounts_.size());
    a.disks.resize(mounts_.size());
    a.sources.resize(mounts_.size());
    for (auto& s : a.sources) s.reserve(256);
    for (auto& b : a.blobs) b.reserve(256);
    for (auto& d : a.disks) d.reserve(16);
    a.near.reserve(64);
    agents_.push_back(std::move(a));
  }
  // Faults. A latency queue holds at most delay x fps frames of the window, one behind them, and
  // those taken meanwhile after it; each slot's buffers reserved once.
  dark_ = sc.faults.camera_dark;
  latency_ = sc.faults.uvdar_latency;
  if (dark_ && sc.neighbors.model == NeighborModel::kUvdar) {
    world::Rng unused(sc.seed, 0, world::kStreamUvdarPool);  // The frame's pool offset; drawn once.
    dark_images_.resize(mounts_.size());
    for (std::size_t c = 0; c < mounts_.size(); ++c) renderer_.render({}, {}, masks_[c].data(), unused, dark_images_[c]);
  }
  if (latency_) {
    const auto capacity = static_cast<std::size_t>(std::ceil(latency_->delay_s * cfg_.fps)) + 4;
    for (AgentState& a : agents_) {
      a.delayed.resize(mounts_.size());
      for (DelayQueue& q : a.delayed) {
        q.slots.resize(capacity);
        for (DelayedFrame& f : q.slots) {
          f.points.reserve(256);
          f.blobs.reserve(256);
          f.disks.reserve(16);
        }
      }
    }
  }
  world::Rng refl(sc.seed, static_cast<std::uint64_t>(n), world::kStreamUvdarClock);
  for (int k = 0; k < cfg_.reflections; ++k) {
    const double az = cfg_.sun_azimuth_rad + (refl.uniform() - 0.5);
    const double el = -(0.05 + 0.35 * refl.uniform());
    reflections_W_.push_back({std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)});
  }
}

bool UvSensorSim::occluded(const Vec3& from, const Vec3& to, int observer, int target, const UvTruth& truth,
                           double t_frame, const AgentState& a) const {
  for (int k : a.near) {
    if (k == observer || k == target) continue;
    const Vec3 pk = (*truth.p_W)[static_cast<std::size_t>(k)] + (*truth.v_W)[static_cast<std::size_t>(k)] * (t_frame - truth.t_s);
    if (point_segment_distance(from, to, pk) < kOtherBodyRadius_m) return true;
  }
  return false;
}

void UvSensorSim::blobs_for_camera(int observer, int camera, double t_frame, const UvTruth& truth, AgentState& a) {
  auto& blobs = a.blobs[static_cast<std::size_t>(camera)];
  auto& disks = a.disks[static_cast<std::size_t>(camera)];
  auto& sources = a.sources[static_cast<std::size_t>(camera)];
  blobs.clear();
  disks.clear();
  sources.clear();
  const auto o = static_cast<std::size_t>(observer);
  const double dt = t_frame - truth.t_s;
  const Vec3 p_obs = (*truth.p_W)[o] + (*truth.v_W)[o] * dt;
  auto attitude_W = [&](std::size_t k) -> Mat3 {
    const Mat3 R_WH = geometry::yaw_matrix((*truth.yaw_rad)[k]);
    return truth.R_HB ? Mat3(R_WH * (*truth.R_HB)[k]) : R_WH;
  };
  const Mat3 R_WB_obs = attitude_W(o);
  const uvdar::CameraMount& mount = mounts_[static_cast<std::size_t>(camera)];
  const Vec3 p_cam = p_obs + R_WB_obs * mount.t_BC_m;
  const Mat3 R_WC = R_WB_obs * mount.R_BC;
  const Mat3 R_CW = R_WC.transpose();
  const uvdar::RenderParams& rp = renderer_.params();
  const double half_exposure = 0.5 * cfg_.exposure_s;

  auto push_blob = [&](const Vec3& q_W, double energy, int uav, int marker) {
    const Vec3 ray = R_CW * (q_W - p_cam);
    if (!(ray.z() > 1e-6 * ray.norm())) return;  // Behind the lens plane: beyond this camera's 180 deg.
    const uvdar::Pixel px = uvdar::project_C(camera_, ray);
    if (px.col_px < 0.0 || px.row_px < 0.0 || px.col_px > camera_.width_px - 1 || px.row_px > camera_.height_px - 1) return;
    blobs.push_back({px.col_px, px.row_px, energy});
    sources.push_back({uav, marker});
  };

  for (int j : a.near) {
    const auto js = static_cast<std::size_t>(j);
    const Vec3 p_j = (*truth.p_W)[js] + (*truth.v_W)[js] * dt;
    const Mat3 R_WB_j = attitude_W(js);
    const double on = book_.on_fraction(id_of(j), agents_[js].led_phase_s, t_frame - half_exposure, t_frame + half_exposure);
    if (on <= 0.0) continue;
    const bool own = j == observer;
    const double centre_dist = (p_j - p_cam).norm();
    if (!own && centre_dist > cfg_.max_range_m) continue;
    // Obstacles: test the centre line with a margin first; only near-misses are tested per marker.
    const bool maybe_blocked = !own && blocked_by_obstacles(obstacles_, p_cam, p_j, 0.35);
    for (std::size_t m = 0; m < marker_points_B_.size(); ++m) {
      const Vec3 q = p_j + R_WB_j * marker_points_B_[m];
      const Vec3 to_cam = p_cam - q;
      const double dist = to_cam.norm();
      if (!(dist > 1e-3)) continue;
      const Vec3 u = to_cam / dist;
      double energy = 0.0;
      for (int l : leds_at_[m]) {
        const double rel = layout_.relative_intensity((R_WB_j * layout_.leds[static_cast<std::size_t>(l)].axis_B).dot(u));
        if (rel > 0.0) energy += uvdar::led_energy_dn(rp, dist, rel, on);
      }
      if (energy <= 0.0) continue;
      if (!own) {
        if (point_segment_distance(q, p_cam, p_j) < layout_.body_radius_m && (q - p_j).norm() > layout_.body_radius_m) continue;
        if (maybe_blocked && blocked_by_obstacles(obstacles_, p_cam, q, 0.0)) continue;
        if (occluded(p_cam, q, observer, j, truth, t_frame, a)) continue;
      }
      push_blob(q, energy, j, static_cast<int>(m));
    }
  }
  if (cfg_.sun) {
    const double ce = std::cos(cfg_.sun_elevation_rad);
    const Vec3 d_W(ce * std::cos(cfg_.sun_azimuth_rad), ce * std::sin(cfg_.sun_azimuth_rad), std::sin(cfg_.sun_elevation_rad));
    const Vec3 ray = R_CW * d_W;
    if (ray.z() > 0.0) {
      const uvdar::Pixel px = uvdar::project_C(camera_, ray);
      disks.push_back({px.col_px, px.row_px, cfg_.sun_radius_px, 1000.0, 4.0});
    }
    for (const Vec3& r_W : reflections_W_) {
      const Vec3 rr = R_CW * r_W;
      if (rr.z() <= 0.0) continue;
      const uvdar::Pixel px = uvdar::project_C(camera_, rr);
      disks.push_back({px.col_px, px.row_px, 0.8, 160.0, 0.8});
    }
  }
}

uvdar::FrameBuffer& UvSensorSim::scratch_frame(std::size_t camera) {
  thread_local std::vector<uvdar::FrameBuffer> frames;
  if (frames.size() <= camera) frames.resize(camera + 1);
  return frames[camera];
}

UvSensorSim::DelayedFrame& UvSensorSim::DelayQueue::push() {
  UVSWARM_CHECK(size < slots.size(), "uvdar latency: the queue holds every frame in flight");
  ++size;
  return back();
}

void UvSensorSim::sense(int observer, const UvTruth& truth, const UniformGrid& grid, agent::SensorFrame& frame) {
  AgentState& a = agents_[static_cast<std::size_t>(observer)];
  if (frame.uv.size() != mounts_.size()) frame.uv.resize(mounts_.size());
  for (auto& f : frame.uv) f.fresh = false;
  take_frames(observer, truth, grid, frame, a);
  if (latency_) deliver_delayed(truth.t_s, frame, a);
}

void UvSensorSim::take_frames(int observer, const UvTruth& truth, const UniformGrid& grid, agent::SensorFrame& frame,
                              AgentState& a) {
  const double period = 1.0 / cfg_.fps;
  double t_frame = a.trigger_phase_s + static_cast<double>(a.next_frame) * period;
  if (t_frame > truth.t_s + 1e-12) return;
  // The newest frame due (the base tick is faster than the cameras; a late call skips stale frames).
  const long k = static_cast<long>(std::floor((truth.t_s + 1e-12 - a.trigger_phase_s) / period));
  t_frame = a.trigger_phase_s + static_cast<double>(k) * period;
  a.next_frame = k + 1;

  a.near.clear();
  const Vec3& p_obs = (*truth.p_W)[static_cast<std::size_t>(observer)];
  grid.for_each_within(p_obs, cfg_.max_range_m, [&](int j) { a.near.push_back(j); });

  const bool images = sc_.neighbors.model == NeighborModel::kUvdar;
  if (images && keep_images_ && a.images.size() != mounts_.size()) a.images.resize(mounts_.size());
  const uvdar::RenderParams& rp = renderer_.params();
  for (int c = 0; c < cameras(); ++c) {
    const auto cs = static_cast<std::size_t>(c);
    const bool dropped = a.rng.uniform() < cfg_.frame_drop;
    blobs_for_camera(observer, c, t_frame, truth, a);
    agent::UvFrame& out = frame.uv[cs];
    // Faults: a dark camera; a frame held back (taken in the latency window, or behind one that is).
    const bool dark = dark_ && dark_->covers(c) && dark_->window.contains(t_frame);
    const bool in_latency = latency_ && latency_->window.contains(t_frame);
    DelayedFrame* held = nullptr;
    if (latency_ && (in_latency || !a.delayed[cs].empty())) {
      DelayQueue& q = a.delayed[cs];
      const double due = t_frame + (in_latency ? latency_->delay_s : 0.0);
      const double after = q.empty() ? due : std::max(due, q.back().deliver_t_s);
      held = &q.push();
      held->t_s = t_frame;
      held->deliver_t_s = after;
      held->lost = dropped;
      held->dark = dark;
      held->points.clear();
    } else {
      out.t_s = t_frame;
      out.points.clear();
    }
    if (images && held) {
      held->blobs = a.blobs[cs];  // Rendered when delivered.
      held->disks = a.disks[cs];
    } else if (images) {
      uvdar::FrameBuffer& buffer = keep_images_ ? a.images[cs] : scratch_frame(cs);
      renderer_.render(a.blobs[cs], a.disks[cs], masks_[cs].data(), a.rng, buffer);
      out.image = dark ? dark_view(cs) : renderer_.view(buffer);
    } else {
      std::vector<uvdar::Point>& points = held ? held->points : out.points;
      if (!held) out.image = {};
      const auto& mask = masks_[cs];
      auto masked = [&](double x, double y) {
        const int col = static_cast<int>(std::lround(x)), row = static_cast<int>(std::lround(y));
        if (col < 0 || row < 0 || col >= camera_.width_px || row >= camera_.height_px) return true;
        return mask[static_cast<std::size_t>(row) * camera_.width_px + col] == 0;
      };
      auto near_sun = [&](double x, double y) {
        for (const auto& d : a.disks[cs])
          if (d.radius_px > 3.0 && std::hypot(d.x_px - x, d.y_px - y) < d.radius_px + detector_.sun_suppress_radius_px) return true;
        return false;
      };
      for (const auto& b : a.blobs[cs]) {
        const double peak = std::min(255.0, rp.background_dn + uvdar::blob_peak_dn(rp, b.energy_dn));
        const double nx = a.rng.normal(), ny = a.rng.normal();
        if (peak < detector_.threshold) continue;
        const double x = b.x_px + cfg_.pixel_sigma_px * nx, y = b.y_px + cfg_.pixel_sigma_px * ny;
        if (masked(x, y) || near_sun(x, y)) continue;
        points.push_back({x, y, static_cast<int>(peak), uvdar::blob_window_sum_dn(rp, b.energy_dn)});
      }
      for (const auto& d : a.disks[cs])
        if (d.radius_px <= 3.0 && !masked(d.x_px, d.y_px) && !near_sun(d.x_px, d.y_px))
          points.push_back({d.x_px, d.y_px, static_cast<int>(std::min(255.0, d.level_dn + rp.background_dn)),
                            std::min(255.0, d.level_dn) * 4.0});
      if (dark) points.clear();
    }
    if (!held) out.fresh = !dropped;
    ++a.counts.frames;
    a.counts.lost += dropped;
    for (const auto& d : a.disks[cs])
      if (d.radius_px > 3.0) {
        ++a.counts.with_sun;
        break;
      }
    a.counts.delayed += in_latency;
    if (dark) {
      // No light reached this camera: its truth has no blobs either (uv.csv, figures).
      ++a.counts.darkened;
      a.blobs[cs].clear();
      a.disks[cs].clear();
      a.sources[cs].clear();
    }
  }
}

void UvSensorSim::deliver_delayed(double t_s, agent::SensorFrame& frame, AgentState& a) {
  const bool images = sc_.neighbors.model == NeighborModel::kUvdar;
  for (std::size_t cs = 0; cs < mounts_.size(); ++cs) {
    // One frame per camera and tick, oldest first: a backlog drains at the tick rate (faster than
    // the cameras'). A slot filled this tick had an empty queue: nothing is due then.
    DelayQueue& q = a.delayed[cs];
    if (q.empty() || q.front().deliver_t_s > t_s + 1e-12) continue;
    DelayedFrame& e = q.front();
    agent::UvFrame& out = frame.uv[cs];
    out.t_s = e.t_s;
    if (images) {
      uvdar::FrameBuffer& buffer = keep_images_ ? a.images[cs] : scratch_frame(cs);
      renderer_.render(e.blobs, e.disks, masks_[cs].data(), a.rng, buffer);
      out.image = e.dark ? dark_view(cs) : renderer_.view(buffer);
      out.points.clear();
    } else {
      out.image = {};
      std::swap(out.points, e.points);  // Both keep their capacity.
    }
    out.fresh = !e.lost;
    q.pop();
  }
}

}  // namespace uvswarm::sim
