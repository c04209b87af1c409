#pragma once
/// @file
/// The topic types' vectors and quaternions: the finite check every seam
/// makes before it converts a sample, and the conversions to and from
/// Eigen (agents, sblimp-sim, the bridge, the tools). Header only: it
/// needs Eigen, which the idl library itself does not, so only a target
/// that has Eigen includes it.
///
/// sblimp_Quat is (w, x, y, z), as Eigen::Quaterniond's constructor; no
/// function here normalises (a seam that needs a unit quaternion checks it).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

#include "sblimp.h"

namespace sblimp::dds {

inline sblimp_Vec3 ToVec3(const Eigen::Vector3d& v) { return sblimp_Vec3{v.x(), v.y(), v.z()}; }
inline sblimp_Quat ToQuat(const Eigen::Quaterniond& q) {
  return sblimp_Quat{q.w(), q.x(), q.y(), q.z()};
}
inline Eigen::Vector3d ToEigen(const sblimp_Vec3& v) { return Eigen::Vector3d(v.x, v.y, v.z); }
inline Eigen::Quaterniond ToEigen(const sblimp_Quat& q) {
  return Eigen::Quaterniond(q.w, q.x, q.y, q.z);
}

/// Every component finite: what a seam checks before it converts a sample.
inline bool AllFinite(const sblimp_Vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
inline bool AllFinite(const sblimp_Quat& q) {
  return std::isfinite(q.w) && std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z);
}

}  // namespace sblimp::dds
