// The simulated UV cameras (uvdar-points and uvdar levels): what is visible, occlusion, the sun,
// dropped frames, determinism, and the onboard pipeline on the rendered frames.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <tuple>
#include <vector>

#include "uvswarm/agent/neighbor_perception.hpp"
#include "uvswarm/lidar/scanner.hpp"
#include "uvswarm/sim/uv_sensor.hpp"
#include "uvswarm/sim/uvdar_eval.hpp"
#include "uvswarm/uvdar/neighbor_filter.hpp"
#include "uvswarm/uvdar/pipeline.hpp"

namespace uvswarm::sim {
namespace {

// Two UAVs: the observer at (0, 0, 5) with yaw 0, a target `offset` away (yaw `target_yaw`).
struct Pair {
  Scenario sc;
  std::vector<Vec3> p, v;
  std::vector<double> yaw;
  UniformGrid grid;

  Pair(NeighborModel model, const Vec3& offset, double target_yaw = 0.7) {
    sc.seed = 3;
    sc.swarm.count = 2;
    sc.neighbors.model = model;
    p = {Vec3(0, 0, 5), Vec3(0, 0, 5) + offset};
    v = {Vec3::Zero(), Vec3::Zero()};
    yaw = {0.0, target_yaw};
  }
  UvTruth truth(double t) {
    grid.build(p, sc.neighbors.uvdar.max_range_m);
    return {t, &p, &v, &yaw};
  }
};

int target_blobs(const UvSensorSim& uv, int cam) {
  int n = 0;
  for (const auto& s : uv.last_blob_sources(0, cam)) n += s.first == 1;
  return n;
}

// Runs frames until the target's LEDs are on in one (1/60 s steps); returns the frame's time.
double frame_with_target_on(Pair& pr, UvSensorSim& uv, const ObstacleIndex&, agent::SensorFrame& frame, int cam) {
  for (int k = 1; k < 200; ++k) {
    const double t = k / 60.0;
    uv.sense(0, pr.truth(t), pr.grid, frame);
    if (frame.uv[static_cast<std::size_t>(cam)].fresh && target_blobs(uv, cam) > 0) return t;
  }
  return -1.0;
}

TEST(UvSensor, ATargetBesideTheObserverShowsItsMarkersAsPoints) {
  Pair pr(NeighborModel::kUvdarPoints, Vec3(0.0, 5.0, 0.0));  // 5 m to the left
  const ObstacleIndex idx(pr.sc.world, 21.0);
  UvSensorSim uv(pr.sc, idx);
  agent::SensorFrame frame;
  ASSERT_GE(frame_with_target_on(pr, uv, idx, frame, 0), 0.0);
  const int n = target_blobs(uv, 0);
  EXPECT_GE(n, 2);
  EXPECT_LE(n, 3);
  // Each marker's point is within a few pixel-noise sigmas of its blob.
  const auto& pts = frame.uv[0].points;
  for (std::size_t b = 0; b < uv.last_blobs(0, 0).size(); ++b) {
    if (uv.last_blob_sources(0, 0)[b].first != 1) continue;
    double best = 1e9;
    for (const auto& q : pts) best = std::min(best, std::hypot(q.x_px - uv.last_blobs(0, 0)[b].x_px, q.y_px - uv.last_blobs(0, 0)[b].y_px));
    EXPECT_LT(best, 2.0);
  }
}

// Cameras and LEDs are body-fixed: a tilted observer sees what a level one sees with the world
// rotated about it by the inverse tilt. Observer tilted by T with a level target d away (yaw psi)
// must give the blobs (pixels, energies) of a level observer with the target at T^T d and attitude
// T^T Rz(psi).
TEST(UvSensor, ATiltedObserverSeesTheWorldRotatedTheOtherWay) {
  const Vec3 d(1.0, 6.0, 0.5);
  const double psi = 0.7;
  const Mat3 T = lidar::attitude_HL(-0.12, 0.18);
  struct Seen {
    int camera, uav, marker;
    uvdar::Blob blob;
  };
  auto blobs = [&](const Vec3& offset, double target_yaw, const Mat3& R_HB_obs, const Mat3& R_HB_target) {
    Pair pr(NeighborModel::kUvdarPoints, offset, target_yaw);
    pr.sc.neighbors.uvdar.cameras = "paper";
    const ObstacleIndex idx(pr.sc.world, 21.0);
    UvSensorSim uv(pr.sc, idx);
    const std::vector<Mat3> tilt{R_HB_obs, R_HB_target};
    agent::SensorFrame frame;
    std::vector<Seen> out;
    for (int k = 1; k < 200 && out.empty(); ++k) {
      UvTruth truth = pr.truth(k / 60.0);
      truth.R_HB = &tilt;
      uv.sense(0, truth, pr.grid, frame);
      bool on = false;
      for (int c = 0; c < uv.cameras(); ++c) on = on || target_blobs(uv, c) > 0;
      if (!on) continue;
      for (int c = 0; c < uv.cameras(); ++c)
        for (std::size_t b = 0; b < uv.last_blobs(0, c).size(); ++b)
          out.push_back({c, uv.last_blob_sources(0, c)[b].first, uv.last_blob_sources(0, c)[b].second, uv.last_blobs(0, c)[b]});
    }
    std::sort(out.begin(), out.end(), [](const Seen& a, const Seen& b) {
      return std::tie(a.camera, a.uav, a.marker) < std::tie(b.camera, b.uav, b.marker);
    });
    return out;
  };
  const auto tilted = blobs(d, psi, T, Mat3::Identity());
  const Mat3 R_W_target = T.transpose() * geometry::yaw_matrix(psi);
  const double yaw_eq = std::atan2(R_W_target(1, 0), R_W_target(0, 0));
  const auto level = blobs(T.transpose() * d, yaw_eq, Mat3::Identity(), geometry::yaw_matrix(yaw_eq).transpose() * R_W_target);
  ASSERT_EQ(tilted.size(), level.size());
  int target = 0;
  for (std::size_t b = 0; b < tilted.size(); ++b) {
    ASSERT_EQ(std::tie(tilted[b].camera, tilted[b].uav, tilted[b].marker), std::tie(level[b].camera, level[b].uav, level[b].marker));
    EXPECT_NEAR(tilted[b].blob.x_px, level[b].blob.x_px, 1e-6);
    EXPECT_NEAR(tilted[b].blob.y_px, level[b].blob.y_px, 1e-6);
    EXPECT_NEAR(tilted[b].blob.energy_dn, level[b].blob.energy_dn, 1e-6 * level[b].blob.energy_dn);
    target += tilted[b].uav == 1;
  }
  EXPECT_GE(target, 2);
  // And the tilt matters: a level observer with the target at d sees its markers elsewhere.
  const auto untilted = blobs(d, psi, Mat3::Identity(), Mat3::Identity());
  double moved = 0.0;
  for (const Seen& a : tilted)
    for (const Seen& b : untilted)
      if (a.uav == 1 && b.uav == 1 && a.camera == b.camera && a.marker == b.marker)
        moved = std::max(moved, std::hypot(a.blob.x_px - b.blob.x_px, a.blob.y_px - b.blob.y_px));
  EXPECT_GT(moved, 20.0);
}

// The fraction of a target's rendered markers that fall outside the observer's own-body mask (the
// `three` rig, level), over the target's yaws, for a target at distance d, azimuth az and elevation el
// from the observer's centre.
struct MaskedView {
  Pair pr{NeighborModel::kUvdar, Vec3(0, 5, 0)};
  ObstacleIndex idx{pr.sc.world, 21.0};
  UvSensorSim uv{pr.sc, idx};
  agent::SensorFrame frame;
  int frames = 0;

  double unmasked_fraction(double d_m, double az_deg, double el_deg) {
    const double az = az_deg * std::numbers::pi / 180.0, el = el_deg * std::numbers::pi / 180.0;
    pr.p[1] = pr.p[0] + d_m * Vec3(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    const int w = uvdar::default_camera().width_px, h = uvdar::default_camera().height_px;
    int markers = 0, free = 0;
    for (int k = 0; k < 48; ++k) {
      pr.yaw[1] = 0.4 * (k / 4);  // A new yaw every 4 frames: every marker lights up at some of them.
      uv.sense(0, pr.truth(++frames / 60.0), pr.grid, frame);
      for (int c = 0; c < uv.cameras(); ++c) {
        if (!frame.uv[static_cast<std::size_t>(c)].fresh) continue;
        const auto& blobs = uv.last_blobs(0, c);
        for (std::size_t b = 0; b < blobs.size(); ++b) {
          if (uv.last_blob_sources(0, c)[b].first != 1) continue;
          const int row = static_cast<int>(std::lround(blobs[b].y_px)), col = static_cast<int>(std::lround(blobs[b].x_px));
          ++markers;
          free += row >= 0 && row < h && col >= 0 && col < w && uv.mask(c)[static_cast<std::size_t>(row * w + col)] != 0;
        }
      }
    }
    EXPECT_GT(markers, 0) << d_m << " m, " << az_deg << " deg, " << el_deg << " deg up";
    return markers > 0 ? static_cast<double>(free) / markers : 0.0;
  }
};

// The altitude band's reason (command_shaping.hpp): a neighbor up to 8 deg above the horizon is seen
// whole from every direction and 1-2.5 m away, but the own front propellers hide one ahead 14 deg up.
TEST(UvSensor, TheOwnPropellersHideANeighborAheadAndAbove) {
  MaskedView view;
  for (double d : {1.0, 1.5, 2.5})
    for (double az : {0.0, 40.0, 90.0, 140.0, 180.0, -90.0}) {
      EXPECT_EQ(view.unmasked_fraction(d, az, 0.0), 1.0) << d << " m, " << az << " deg";
      EXPECT_EQ(view.unmasked_fraction(d, az, 8.0), 1.0) << d << " m, " << az << " deg";
    }
  for (double d : {1.0, 1.5, 2.5})
    for (double az : {0.0, 20.0, -20.0}) EXPECT_EQ(view.unmasked_fraction(d, az, 14.0), 0.0) << d << " m, " << az << " deg";
}

// The table of docs/flight.md ("Holding the swarm level"); run with --gtest_also_run_disabled_tests.
TEST(UvSensor, DISABLED_PrintThePropellersShadow) {
  MaskedView view;
  for (double az : {0.0, 20.0, 40.0, 140.0, 160.0, 180.0})
    for (double d : {1.0, 1.5, 2.5}) {
      std::printf("azimuth %3.0f deg, %.1f m:", az, d);
      for (double el : {8.0, 10.0, 12.0, 14.0}) std::printf("  %2.0f deg up %.2f", el, view.unmasked_fraction(d, az, el));
      std::printf("\n");
    }
}

TEST(UvSensor, ATrunkInTheLineOfSightHidesTheTarget) {
  Pair pr(NeighborModel::kUvdarPoints, Vec3(0.0, 6.0, 0.0));
  pr.sc.world.cylinders.push_back({geometry::Vec2(0.0, 3.0), 0.6, 20.0});
  const ObstacleIndex idx(pr.sc.world, 21.0);
  UvSensorSim uv(pr.sc, idx);
  agent::SensorFrame frame;
  for (int k = 1; k < 60; ++k) {
    uv.sense(0, pr.truth(k / 60.0), pr.grid, frame);
    EXPECT_EQ(target_blobs(uv, 0), 0) << "frame " << k;
  }
}

TEST(UvSensor, TheSunIsADiskAndSuppressesMarkersNearIt) {
  Pair pr(NeighborModel::kUvdarPoints, Vec3(0.3, 8.0, 0.0));
  auto& u = pr.sc.neighbors.uvdar;
  u.sun = true;
  u.sun_azimuth_rad = std::atan2(8.0, 0.3);  // Right behind the target, seen from the observer.
  u.sun_elevation_rad = 0.0;
  const ObstacleIndex idx(pr.sc.world, 21.0);
  UvSensorSim uv(pr.sc, idx);
  agent::SensorFrame frame;
  ASSERT_GE(frame_with_target_on(pr, uv, idx, frame, 0), 0.0);
  ASSERT_FALSE(uv.last_disks(0, 0).empty());
  EXPECT_TRUE(frame.uv[0].points.empty()) << "markers within the detector's sun radius are dropped";
}

TEST(UvSensor, DroppedFramesAreNotDelivered) {
  Pair pr(NeighborModel::kUvdarPoints, Vec3(0.0, 5.0, 0.0));
  pr.sc.neighbors.uvdar.frame_drop = 0.3;
  const ObstacleIndex idx(pr.sc.world, 21.0);
  UvSensorSim uv(pr.sc, idx);
  agent::SensorFrame frame;
  int fresh = 0;
  for (int k = 1; k <= 1200; ++k) {  // 100 Hz ticks for 12 s: 720 camera frames per camera
    frame.clear_outputs();
    uv.sense(0, pr.truth(k / 100.0), pr.grid, frame);
    for (const auto& f : frame.uv) fresh += f.fresh;
  }
  const double expected = 720.0 * uv.cameras() * 0.7;
  EXPECT_NEAR(fresh, expected, 0.06 * expected);
}

TEST(UvSensor, RenderedFramesAreDeterministic) {
  std::vector<std::uint8_t> first;
  for (int run = 0; run < 2; ++run) {
    Pair pr(NeighborModel::kUvdar, Vec3(1.0, 4.0, 0.5));
    const ObstacleIndex idx(pr.sc.world, 21.0);
    UvSensorSim uv(pr.sc, idx);
    agent::SensorFrame frame;
    ASSERT_GE(frame_with_target_on(pr, uv, idx, frame, 0), 0.0);
    const auto& img = frame.uv[0].image;
    ASSERT_NE(img.data, nullptr);
    std::vector<std::uint8_t> bytes(img.data, img.data + static_cast<std::size_t>(img.stride_bytes) * img.height_px);
    if (run == 0) first = bytes;
    else EXPECT_EQ(bytes, first);
  }
}

// Renders 1.5 s of the paper's two cameras of an observer (tilt R_HB, or level when null) with a
// static target at `offset`, runs the pipeline on them and checks each fix taken to H (R_HB p_B) is
// within 0.4 m of the target; returns the number of fixes.
int static_target_fixes(const Vec3& offset, const Mat3* R_HB) {
  Pair pr(NeighborModel::kUvdar, offset);
  pr.sc.neighbors.uvdar.cameras = "paper";
  const ObstacleIndex idx(pr.sc.world, 21.0);
  UvSensorSim uv(pr.sc, idx);
  uvdar::PipelineConfig pc;
  pc.codebook = uv.codebook();
  pc.mounts = uv.mounts();
  uvdar::Pipeline pipe(pc);
  agent::SensorFrame frame;
  const std::vector<Mat3> tilt{R_HB ? *R_HB : Mat3::Identity(), Mat3::Identity()};
  const Mat3 T = tilt[0];
  int fixes = 0;
  for (int k = 1; k <= 90; ++k) {
    UvTruth truth = pr.truth(k / 60.0);
    if (R_HB) truth.R_HB = &tilt;
    uv.sense(0, truth, pr.grid, frame);
    for (int c = 0; c < uv.cameras(); ++c)
      if (frame.uv[static_cast<std::size_t>(c)].fresh) pipe.push_image(c, frame.uv[static_cast<std::size_t>(c)].t_s, frame.uv[static_cast<std::size_t>(c)].image);
    if (k < 40 || k % 6 != 0) continue;
    for (const auto& f : pipe.measure()) {
      EXPECT_EQ(f.id, uv.id_of(1));
      EXPECT_LT((T * f.fix.p_B - offset).norm(), 0.4) << f.fix.p_B.transpose();
      ++fixes;
    }
  }
  return fixes;
}

TEST(UvSensor, ThePipelineLocatesAStaticTargetFromRenderedFrames) {
  EXPECT_GE(static_target_fixes(Vec3(1.5, 6.0, 0.4), nullptr), 6);
}

// The pipeline on the frames of a tilted observer finds the target where it is in B (the fix in B
// that Onboard takes to W with its own attitude).
TEST(UvSensor, ThePipelineLocatesAStaticTargetFromATiltedObserversFrames) {
  const Mat3 T = lidar::attitude_HL(0.08, -0.1);
  EXPECT_GE(static_target_fixes(Vec3(1.5, 6.0, 0.4), &T), 6);
}

// A UAV on the ground 10.5 m ahead of one at 7 m shows one marker (its LEDs face sideways): a bearing.
// The onboard perception remembers it where the ray meets the ground, and while landing lists it
// there (at our own height) after its track has timed out; placed at the bearing's 8 m range prior,
// it would be 2.6 m up and not remembered.
TEST(UvSensor, AUavOnTheGroundSeenWithOneMarkerIsRememberedWhereItsRayMeetsTheGround) {
  Pair pr(NeighborModel::kUvdar, Vec3(10.5, 0.0, -7.0), 0.1);
  pr.p[0].z() = 7.0;
  pr.p[1].z() = 0.0;
  pr.sc.neighbors.uvdar.cameras = "paper";
  const ObstacleIndex idx(pr.sc.world, 21.0);
  UvSensorSim uv(pr.sc, idx);
  auto pc = std::make_shared<uvdar::PipelineConfig>();
  pc->codebook = uv.codebook();
  pc->mounts = uv.mounts();
  agent::NeighborPerceptionParams np;
  np.uvdar = pc;
  agent::NeighborPerception perception(np, swarm::ModelParams::tuned());
  agent::OwnStateStage own_state(agent::OwnStateParams{});
  const agent::OwnState own{pr.p[0], Vec3::Zero(), 0.0};
  agent::SensorFrame frame;
  for (int k = 1; k <= 800; ++k) {  // 8 s at 100 Hz; the target leaves the cameras' range after 2 s.
    const double t = k / 100.0;
    if (t > 2.0) pr.p[1] = Vec3(100.0, 0.0, 0.0);
    frame.clear_outputs();
    frame.t_s = t;
    uv.sense(0, pr.truth(t), pr.grid, frame);
    own_state.push(t, own);
    perception.update({.frame = frame, .own = own_state, .swarming = true});
    if (k % 10 == 0) perception.list({.t_s = t, .own = own, .full_flight = true, .landing = false});
  }
  EXPECT_TRUE(perception.uvdar_filter().tracks().empty()) << "the track timed out";
  // Landing 4 m further on (within R_n = 8 m of it): it is listed 6.5 m ahead, at our height.
  const agent::OwnState closer{Vec3(4.0, 0.0, 7.0), Vec3::Zero(), 0.0};
  const agent::NeighborList& l = perception.list({.t_s = 8.0, .own = closer, .full_flight = true, .landing = true});
  ASSERT_EQ(l.neighbors.size(), 1u);
  EXPECT_EQ(l.ids[0], uv.id_of(1));
  EXPECT_LT((l.neighbors[0].x_m - Vec3(6.5, 0.0, 0.0)).norm(), 1.0) << l.neighbors[0].x_m.transpose();
}

TEST(UvdarEval, ShortRunHasEveryFieldAndDecodesIds) {
  UvdarEvalOptions opt;
  opt.episodes_per_speed = 1;
  const nlohmann::json j = run_uvdar_eval(opt);
  for (const char* key : {"overall", "bins", "id_accuracy_by_speed", "crlb_ratio_distance", "us_per_frame"})
    ASSERT_TRUE(j.contains(key)) << key;
  for (const char* b : {"2-5", "5-10", "10-15"}) ASSERT_TRUE(j["bins"].contains(b)) << b;
  for (const char* k : {"rmse_distance_m", "rmse_azimuth_rad", "rmse_elevation_rad", "rmse_position_m",
                        "median_position_error_m", "detection_recall", "detection_precision", "id_accuracy",
                        "id_decode_rate"})
    ASSERT_TRUE(j["overall"].contains(k)) << k;
  for (const char* s : {"0.3", "1.5", "3", "6"}) EXPECT_GE(j["id_accuracy_by_speed"][s].get<double>(), 0.98) << s;
  for (const char* k : {"detection", "decoding", "ranging_tracking", "plain_read"})
    EXPECT_GT(j["us_per_frame"][k].get<double>(), 0.0) << k;
  EXPECT_GE(j["target_frames"].get<long>(), 1000);
}

}  // namespace
}  // namespace uvswarm::sim

namespace uvswarm::sim {
namespace {

// ---- Faults (faults.camera_dark, faults.uvdar_latency) ----------------------------------------

int camera_named(const std::string& rig, const std::string& name) {
  const auto mounts = uvdar::camera_rig(rig);
  for (std::size_t c = 0; c < mounts.size(); ++c)
    if (mounts[c].name == name) return static_cast<int>(c);
  return -1;
}

bool same_points(const std::vector<uvdar::Point>& a, const std::vector<uvdar::Point>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k)
    if (a[k].x_px != b[k].x_px || a[k].y_px != b[k].y_px || a[k].peak != b[k].peak || a[k].sum != b[k].sum) return false;
  return true;
}

TEST(UvSensorFaults, ADarkCameraDeliversNoPointsInItsWindowAndTheOtherCamerasAsWithout) {
  Pair healthy(NeighborModel::kUvdarPoints, Vec3(0.0, 5.0, 0.0)), faulty(NeighborModel::kUvdarPoints, Vec3(0.0, 5.0, 0.0));
  const int left = camera_named("three", "left");
  ASSERT_GE(left, 0);
  faulty.sc.faults.camera_dark = CameraDarkFault{"left", left, FaultWindow{1.0, 1.0}};
  const ObstacleIndex idx(healthy.sc.world, 21.0);
  UvSensorSim a(healthy.sc, idx), b(faulty.sc, idx);
  agent::SensorFrame fa, fb;
  int darkened = 0, lit_without = 0, lit_outside = 0;
  for (int k = 1; k <= 300; ++k) {
    a.sense(0, healthy.truth(k / 100.0), healthy.grid, fa);
    b.sense(0, faulty.truth(k / 100.0), faulty.grid, fb);
    for (int c = 0; c < a.cameras(); ++c) {
      const agent::UvFrame& h = fa.uv[static_cast<std::size_t>(c)];
      const agent::UvFrame& f = fb.uv[static_cast<std::size_t>(c)];
      ASSERT_EQ(f.fresh, h.fresh);
      if (!h.fresh) continue;
      EXPECT_EQ(f.t_s, h.t_s);
      if (c == left && faulty.sc.faults.camera_dark->window.contains(h.t_s)) {
        EXPECT_TRUE(f.points.empty()) << "t " << h.t_s;
        EXPECT_TRUE(b.last_blobs(0, c).empty()) << "no light reached it";
        ++darkened;
        lit_without += !h.points.empty();
      } else {
        // The other cameras, and this one outside the window: the very points of the run without it.
        EXPECT_TRUE(same_points(f.points, h.points)) << "camera " << c << " t " << h.t_s;
        lit_outside += c == left && !f.points.empty();
      }
    }
  }
  EXPECT_EQ(darkened, 60) << "60 fps for 1 s";
  EXPECT_GT(lit_without, 20) << "the target is in the left camera's view";
  EXPECT_GT(lit_outside, 40);
  EXPECT_EQ(b.counts().darkened, darkened);
  EXPECT_EQ(b.counts().frames, a.counts().frames);
}

TEST(UvSensorFaults, ADarkCameraAtTheUvdarLevelDeliversAFrameWithNoLight) {
  Pair healthy(NeighborModel::kUvdar, Vec3(0.0, 5.0, 0.0)), faulty(NeighborModel::kUvdar, Vec3(0.0, 5.0, 0.0));
  faulty.sc.faults.camera_dark = CameraDarkFault{"all", -1, FaultWindow{0.5, 0.5}};
  const ObstacleIndex idx(healthy.sc.world, 21.0);
  UvSensorSim a(healthy.sc, idx), b(faulty.sc, idx);
  agent::SensorFrame fa, fb;
  const auto brightest = [](const uvdar::ImageView& im) {
    int m = 0;
    for (int r = 0; r < im.height_px; ++r)
      for (int c = 0; c < im.width_px; ++c) m = std::max<int>(m, im.at(r, c));
    return m;
  };
  int dark = 0, lit_without = 0;
  for (int k = 1; k <= 100; ++k) {
    a.sense(0, healthy.truth(k / 100.0), healthy.grid, fa);
    b.sense(0, faulty.truth(k / 100.0), faulty.grid, fb);
    const agent::UvFrame& h = fa.uv[0];
    const agent::UvFrame& f = fb.uv[0];
    ASSERT_EQ(f.fresh, h.fresh);
    if (!h.fresh || !faulty.sc.faults.camera_dark->window.contains(h.t_s)) continue;
    ASSERT_NE(f.image.data, nullptr) << "a frame is delivered, black";
    EXPECT_EQ(f.t_s, h.t_s);
    EXPECT_EQ(brightest(f.image), 0) << "no light: the background level (0 DN)";
    lit_without += brightest(h.image) >= 40;
    ++dark;
  }
  EXPECT_EQ(dark, 30);
  EXPECT_GT(lit_without, 5) << "without the fault the target's LEDs shine in it";
}

TEST(UvSensorFaults, LatencyDeliversEveryFrameOfTheWindowLateInOrderWithItsOwnTime) {
  Pair healthy(NeighborModel::kUvdarPoints, Vec3(0.0, 5.0, 0.0)), faulty(NeighborModel::kUvdarPoints, Vec3(0.0, 5.0, 0.0));
  const double delay_s = 0.25;
  faulty.sc.faults.uvdar_latency = UvdarLatencyFault{FaultWindow{1.0, 0.5}, delay_s};
  const ObstacleIndex idx(healthy.sc.world, 21.0);
  UvSensorSim a(healthy.sc, idx), b(faulty.sc, idx);
  struct Got { double at_s, t_s; std::vector<uvdar::Point> points; };
  std::vector<std::vector<Got>> ga(3), gb(3);
  agent::SensorFrame fa, fb;
  for (int k = 1; k <= 400; ++k) {
    const double t = k / 100.0;
    a.sense(0, healthy.truth(t), healthy.grid, fa);
    b.sense(0, faulty.truth(t), faulty.grid, fb);
    for (std::size_t c = 0; c < 3; ++c) {
      if (fa.uv[c].fresh) ga[c].push_back({t, fa.uv[c].t_s, fa.uv[c].points});
      if (fb.uv[c].fresh) gb[c].push_back({t, fb.uv[c].t_s, fb.uv[c].points});
    }
  }
  const FaultWindow& w = faulty.sc.faults.uvdar_latency->window;
  int held = 0;
  for (std::size_t c = 0; c < 3; ++c) {
    SCOPED_TRACE(c);
    ASSERT_EQ(gb[c].size(), ga[c].size()) << "every frame arrives (the backlog drained)";
    for (std::size_t j = 0; j < ga[c].size(); ++j) {
      const Got &h = ga[c][j], &f = gb[c][j];
      EXPECT_EQ(f.t_s, h.t_s) << "in order, with its own time";
      EXPECT_TRUE(same_points(f.points, h.points)) << "drawn when taken: the run's own points";
      const double lag = f.at_s - f.t_s;
      if (w.contains(h.t_s)) {
        EXPECT_GE(lag, delay_s - 1e-9) << "t " << h.t_s;
        EXPECT_LT(lag, delay_s + 0.01 + 1e-9) << "at the first tick at or after it is due";
        ++held;
      } else if (h.t_s < w.start_s) {
        EXPECT_EQ(f.at_s, h.at_s);
      } else {
        EXPECT_GE(f.at_s, h.at_s) << "behind the held frames";
        // The backlog drains by one frame per tick (100 Hz) against 60 fps: 0.4 s for 0.25 s of frames.
        if (h.t_s > w.start_s + w.duration_s + delay_s + 0.6) {
          EXPECT_EQ(f.at_s, h.at_s) << "caught up";
        }
      }
      if (j > 0) {
        EXPECT_GT(f.at_s, gb[c][j - 1].at_s) << "one frame per camera per tick";
      }
    }
  }
  EXPECT_EQ(held, 3 * 30) << "60 fps for 0.5 s, three cameras";
  EXPECT_EQ(b.counts().delayed, held);
}

TEST(UvSensorFaults, LatencyAtTheUvdarLevelRendersTheHeldFramesWhenDelivered) {
  Pair pr(NeighborModel::kUvdar, Vec3(0.0, 5.0, 0.0));
  pr.sc.faults.uvdar_latency = UvdarLatencyFault{FaultWindow{0.0, 1.0}, 0.1};
  const ObstacleIndex idx(pr.sc.world, 21.0);
  UvSensorSim uv(pr.sc, idx);
  agent::SensorFrame frame;
  int delivered = 0, lit = 0;
  for (int k = 1; k <= 80; ++k) {
    const double t = k / 100.0;
    uv.sense(0, pr.truth(t), pr.grid, frame);
    const agent::UvFrame& f = frame.uv[0];
    if (!f.fresh) continue;
    EXPECT_GE(t - f.t_s, 0.1 - 1e-9);
    ASSERT_NE(f.image.data, nullptr);
    int m = 0;
    for (int r = 0; r < f.image.height_px; ++r)
      for (int c = 0; c < f.image.width_px; ++c) m = std::max<int>(m, f.image.at(r, c));
    lit += m >= 40;
    ++delivered;
  }
  EXPECT_GE(delivered, 40);
  EXPECT_GT(lit, 5) << "the target's LEDs, rendered from the blobs of the frame's own time";
}

}  // namespace
}  // namespace uvswarm::sim
