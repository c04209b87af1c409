#pragma once
/// @file
/// From Motive's mocap frame M to sblimp's world frame W (x forward, z up).
///
/// Motive streams right-handed coordinates with the up axis chosen in its
/// streaming pane ("Up Axis", default Y; docs/natnet.md sect. 6). No packet says
/// which, so it is a setting here (UpAxis) and must match Motive.
///
///   - kZ: M is already z-up: W = M.
///   - kY: M is y-up. Motive's own z-up convention (its C3D export for z-up
///     right-handed tools: "X -> +X, Y -> -Z, Z -> +Y", Motive docs) is the
///     +90 deg rotation about x:  x_W = x_M,  y_W = -z_M,  z_W = y_M.
///     As a rotation, R_WM = Rx(+90 deg), q_WM = (cos 45, sin 45, 0, 0).
///
/// Positions: p_W = R_WM p_M. Orientations: Motive aligns a rigid body's
/// local axes with M's axes when the body is created, so in a y-up stream
/// the body frame is y-up too. The body frame is re-axed the same way,
///   q_WB = q_WM (x) q_MB (x) q_WM^-1,
/// so a body created level reads identity in W, and a rotation by psi about
/// the mocap up axis becomes a yaw by psi about z_W. The quaternion's norm
/// is kept (no normalisation: RigidBody::issue reports bad ones).
/// Pure functions, no state.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string_view>

#include "sblimp/natnet/frame.h"

namespace sblimp::natnet {

/// Motive's "Up Axis" streaming setting.
enum class UpAxis : std::uint8_t { kY, kZ };

/// "y"/"Y" or "z"/"Z". False (and *out unchanged) otherwise.
bool ParseUpAxis(std::string_view text, UpAxis* out);
/// "y" or "z".
const char* ToString(UpAxis axis);

/// q_WM: the rotation from M to W.
Eigen::Quaterniond MocapToWorldRotation(UpAxis up);

/// p_W_m = R_WM p_M_m.
Eigen::Vector3d PositionToWorld(UpAxis up, const Eigen::Vector3d& p_M_m);
/// q_WB = q_WM q_MB q_WM^-1 (body frame re-axed with the world).
Eigen::Quaterniond OrientationToWorld(UpAxis up, const Eigen::Quaterniond& q_MB);

/// A rigid body pose in W.
struct WorldPose {
  Eigen::Vector3d p_W_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();
};

/// The body's pose in W (f32 wire values widened to double).
WorldPose ToWorld(UpAxis up, const RigidBody& body);

}  // namespace sblimp::natnet
