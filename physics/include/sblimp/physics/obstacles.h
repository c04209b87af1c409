#pragma once
/// @file
/// Obstacles of the Bullet world: static bodies a blimp can bounce off.
///
/// Contract
/// - Each spec is a plain value in the world frame W (z up), lengths in m.
///   `Validate()` returns a core::Status naming the first bad field
///   ("box.half_extents_m") and why; the world refuses an invalid spec.
/// - Material: restitution e in [0, 1] and Coulomb friction mu in [0, 10].
///   Bullet combines the two bodies of a contact by multiplying them
///   (e = e_a e_b, mu = mu_a mu_b), so a balloon of 0.8 against a wall of
///   1.0 bounces at 0.8, and a material of 1.0 "takes the other body's
///   value".
/// - Kinds:
///   - Plane: infinite half-space {x : n . x <= offset} is solid; free space
///     is on the side the unit normal points to. Floor and ceiling are
///     planes with n = +z and -z.
///   - Box: a solid cuboid with half extents along its own axes, posed by
///     p_W_m (centre) and q_WO. A thin box is a finite wall.
///   - Cylinder: a solid cylinder along its own z axis (radius, half height).
///   - WindowFrame: a wall in its own y-z plane (thickness along x) with a
///     rectangular opening, built from four boxes (left, right, below,
///     above the opening). The opening must lie strictly inside the wall.
/// No state, no allocation.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>

#include "sblimp/core/status.h"

namespace sblimp::physics {

/// Contact properties of one body, combined per contact by multiplication.
struct Material {
  double restitution = 1.0;  ///< [1] coefficient of restitution, in [0, 1]
  double friction = 0.5;     ///< [1] Coulomb friction coefficient, in [0, 10]
  /// A refusal names the field given (literals: Status keeps the pointer).
  core::Status Validate(const char* restitution_field = "material.restitution",
                        const char* friction_field = "material.friction") const;
};

/// Position and orientation of an obstacle's own frame O in W.
struct Pose {
  Eigen::Vector3d p_W_m = Eigen::Vector3d::Zero();            ///< [m] origin of O
  Eigen::Quaterniond q_WO = Eigen::Quaterniond::Identity();  ///< O -> W, non-zero norm
  core::Status Validate() const;
};

/// Half-space bounded by the plane n . x = offset (solid where n . x < offset).
struct PlaneSpec {
  Eigen::Vector3d normal_W = Eigen::Vector3d::UnitZ();  ///< into free space; normalized on use
  double offset_m = 0.0;                                ///< [m] plane at n . x = offset
  Material material;
  core::Status Validate() const;
};

struct BoxSpec {
  Pose pose;                                                   ///< centre and axes
  Eigen::Vector3d half_extents_m = Eigen::Vector3d::Constant(0.5);  ///< [m] > 0 each
  Material material;
  core::Status Validate() const;
};

struct CylinderSpec {
  Pose pose;                  ///< centre; the axis is O's z
  double radius_m = 0.1;      ///< [m] > 0
  double half_height_m = 1.0; ///< [m] > 0, along O's z
  Material material;
  core::Status Validate() const;
};

/// A wall in O's y-z plane with a rectangular hole. O's origin is the
/// wall's centre; the opening's centre is at (0, opening_center_y_m,
/// opening_center_z_m) in O.
struct WindowFrameSpec {
  Pose pose;
  double width_m = 3.0;           ///< [m] > 0, wall extent along O's y
  double height_m = 2.5;          ///< [m] > 0, wall extent along O's z
  double thickness_m = 0.05;      ///< [m] > 0, along O's x
  double opening_width_m = 1.2;   ///< [m] > 0, along y
  double opening_height_m = 1.0;  ///< [m] > 0, along z
  double opening_center_y_m = 0.0;
  double opening_center_z_m = 0.0;
  Material material;
  core::Status Validate() const;
};

/// The four boxes of a window frame, in O (for the world and for tests).
struct WindowFrameParts {
  Eigen::Vector3d center_O_m[4];
  Eigen::Vector3d half_extents_m[4];
};
/// Requires spec.Validate() to be ok.
WindowFrameParts SplitWindowFrame(const WindowFrameSpec& spec);

}  // namespace sblimp::physics
