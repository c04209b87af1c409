#include "sblimp/physics/obstacles.h"

#include <cmath>

namespace sblimp::physics {

using core::Status;

namespace {
bool Positive(double x) { return std::isfinite(x) && x > 0; }
}  // namespace

Status Material::Validate(const char* restitution_field, const char* friction_field) const {
  if (!std::isfinite(restitution) || restitution < 0 || restitution > 1)
    return Status::Reject(restitution_field, "must be in [0, 1]");
  if (!std::isfinite(friction) || friction < 0 || friction > 10)
    return Status::Reject(friction_field, "must be in [0, 10]");
  return Status::Ok();
}

Status Pose::Validate() const {
  SBLIMP_REQUIRE_FINITE(p_W_m, "pose.p_W_m");
  SBLIMP_REQUIRE_FINITE(q_WO.coeffs(), "pose.q_WO");
  if (q_WO.squaredNorm() < 1e-12) return Status::Reject("pose.q_WO", "zero norm");
  return Status::Ok();
}

Status PlaneSpec::Validate() const {
  SBLIMP_REQUIRE_FINITE(normal_W, "plane.normal_W");
  if (normal_W.squaredNorm() < 1e-12) return Status::Reject("plane.normal_W", "zero norm");
  SBLIMP_REQUIRE_FINITE(offset_m, "plane.offset_m");
  return material.Validate();
}

Status BoxSpec::Validate() const {
  const Status s = pose.Validate();
  if (!s) return s;
  if (!(half_extents_m.allFinite() && (half_extents_m.array() > 0).all()))
    return Status::Reject("box.half_extents_m", "must be finite and > 0");
  return material.Validate();
}

Status CylinderSpec::Validate() const {
  const Status s = pose.Validate();
  if (!s) return s;
  if (!Positive(radius_m)) return Status::Reject("cylinder.radius_m", "must be finite and > 0");
  if (!Positive(half_height_m))
    return Status::Reject("cylinder.half_height_m", "must be finite and > 0");
  return material.Validate();
}

Status WindowFrameSpec::Validate() const {
  const Status s = pose.Validate();
  if (!s) return s;
  if (!Positive(width_m)) return Status::Reject("window.width_m", "must be finite and > 0");
  if (!Positive(height_m)) return Status::Reject("window.height_m", "must be finite and > 0");
  if (!Positive(thickness_m)) return Status::Reject("window.thickness_m", "must be finite and > 0");
  if (!Positive(opening_width_m))
    return Status::Reject("window.opening_width_m", "must be finite and > 0");
  if (!Positive(opening_height_m))
    return Status::Reject("window.opening_height_m", "must be finite and > 0");
  SBLIMP_REQUIRE_FINITE(opening_center_y_m, "window.opening_center_y_m");
  SBLIMP_REQUIRE_FINITE(opening_center_z_m, "window.opening_center_z_m");
  // The opening must leave a bar of wall on every side (no zero-size box).
  if (!(opening_center_y_m - 0.5 * opening_width_m > -0.5 * width_m &&
        opening_center_y_m + 0.5 * opening_width_m < 0.5 * width_m))
    return Status::Reject("window.opening_width_m", "opening must lie strictly inside the wall");
  if (!(opening_center_z_m - 0.5 * opening_height_m > -0.5 * height_m &&
        opening_center_z_m + 0.5 * opening_height_m < 0.5 * height_m))
    return Status::Reject("window.opening_height_m", "opening must lie strictly inside the wall");
  return material.Validate();
}

WindowFrameParts SplitWindowFrame(const WindowFrameSpec& w) {
  const double y_lo = -0.5 * w.width_m, y_hi = 0.5 * w.width_m;
  const double z_lo = -0.5 * w.height_m, z_hi = 0.5 * w.height_m;
  const double y0 = w.opening_center_y_m - 0.5 * w.opening_width_m;
  const double y1 = w.opening_center_y_m + 0.5 * w.opening_width_m;
  const double z0 = w.opening_center_z_m - 0.5 * w.opening_height_m;
  const double z1 = w.opening_center_z_m + 0.5 * w.opening_height_m;
  const double hx = 0.5 * w.thickness_m;
  WindowFrameParts parts;
  // Left and right posts run the full height; the sill and lintel span the
  // opening's width only, so the four boxes tile the wall without overlap.
  const double ys[4][2] = {{y_lo, y0}, {y1, y_hi}, {y0, y1}, {y0, y1}};
  const double zs[4][2] = {{z_lo, z_hi}, {z_lo, z_hi}, {z_lo, z0}, {z1, z_hi}};
  for (int i = 0; i < 4; ++i) {
    parts.center_O_m[i] = {0.0, 0.5 * (ys[i][0] + ys[i][1]), 0.5 * (zs[i][0] + zs[i][1])};
    parts.half_extents_m[i] = {hx, 0.5 * (ys[i][1] - ys[i][0]), 0.5 * (zs[i][1] - zs[i][0])};
  }
  return parts;
}

}  // namespace sblimp::physics
