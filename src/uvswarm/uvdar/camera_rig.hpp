// Where a UAV's UV cameras sit and look, and the part of each image its own body hides.
//
// Frames: B body (FLU), C camera (x right, y down, z along the optical axis; camera_model.hpp).
// A mount gives v_B = R_BC v_C and the lens' single viewpoint t_BC_m in B. The paper's rig is two
// cameras looking left (+y_B) and right (-y_B), ~180 deg each, image rows vertical (y_C = -z_B):
//   left:  x_C = +x_B, y_C = -z_B, z_C = +y_B     right: x_C = -x_B, y_C = -z_B, z_C = -y_B
// so that together they see all around; a third camera (e.g. looking back) may be added.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "uvswarm/geometry/types.hpp"
#include "uvswarm/uvdar/camera_model.hpp"

namespace uvswarm::uvdar {

struct CameraMount {
  std::string name;                 ///< "left", "right", ...
  Mat3 R_BC = Mat3::Identity();     ///< Camera to body rotation.
  Vec3 t_BC_m = Vec3::Zero();       ///< Lens viewpoint in B, m.
};

/// A named rig: "paper" (default_camera_mounts()) or "three" (three_camera_mounts()).
/// Throws std::invalid_argument for another name.
std::vector<CameraMount> camera_rig(const std::string& name);

/// Three cameras: the paper's left and right ones yawed 5 deg forward, so that they overlap ahead,
/// and a third on the rear of the body looking back. The paper's pair alone leaves two blind wedges
/// of about 7 deg (each lens covers 173 deg across its 752 columns), exactly ahead and behind,
/// where the neighbors of a swarm flying in file are; all three look between the propellers.
std::vector<CameraMount> three_camera_mounts();

/// The two cameras of the paper: left and right, on the body's rim 0.14 m to each side of the centre,
/// 2 cm below the centre plane.
std::vector<CameraMount> default_camera_mounts();

/// The airframe as the cameras see it: the central body, a vertical cylinder of radius `radius_m`
/// and half height `half_height_m` about the body origin, and the propellers, horizontal disks of
/// radius `prop_radius_m` at height `prop_height_m`, centred `arm_radius_m` from the origin at yaw
/// 45 + k 360/props deg (the quadrotor of REFERENCE §2: arm ends 0.245 m out, 10" propellers).
struct AirframeShape {
  double radius_m = 0.12;
  double half_height_m = 0.05;
  int props = 4;
  double arm_radius_m = 0.245;
  double prop_radius_m = 0.127;
  double prop_height_m = 0.05;
};

/// The camera's own-body mask: 255 where the pixel's ray leaves the airframe disk unobstructed, 0
/// where it hits the own body (the detector ignores those pixels; the real UVDAR uses a PNG mask
/// per camera for the same purpose). Also 0 where the pixel is outside the calibrated field (its
/// ray does not project back within 1 px: the dead corners of the fisheye image).
/// Row-major, model.width_px * model.height_px bytes. The ray of pixel (row, col) is
/// d_B = R_BC * ray_C(model, row, col).
std::vector<std::uint8_t> own_body_mask(const OcamModel& model, const CameraMount& mount, const AirframeShape& frame);

/// True when a ray from the lens at t_BC_m along the unit direction d_B hits the airframe: a
/// propeller disk (at any distance > 1 mm), or the body cylinder. A lens outside the body (the
/// default mounts, on its rim): hit when the ray runs through the body's volume farther than 1 mm
/// from the lens. A lens inside the body's envelope (a custom mount) looks out over the airframe from its near face (the face on the lens' side of the
/// centre plane); the ray is decided by where it leaves the envelope: through the near face, free
/// (upward rays of the default mounts); through the far face, hit (it crossed the airframe's whole
/// thickness: steep downward rays); through the rim, free when it heads outward
/// (t_BC_m.xy . d_B.xy >= 0: it grazes the thin layer of arms and propellers edge-on, so the horizon
/// stays visible) and hit when it heads inward (it crosses the airframe toward the body).
bool ray_hits_airframe(const Vec3& t_BC_m, const Vec3& d_B, const AirframeShape& frame);

}  // namespace uvswarm::uvdar
