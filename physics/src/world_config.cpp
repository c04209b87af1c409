#include "sblimp/physics/world_config.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "sblimp/config/strict_yaml.h"
#include "sblimp/core/params.h"

namespace sblimp::physics {
namespace {

using config::ConfigError;
using config::StrictMap;

Material ReadMaterialFields(StrictMap m) {
  Material mat;
  mat.restitution = m.Number("restitution", 0, 1);
  mat.friction = m.Number("friction", 0, 10);
  m.Finish();
  return mat;
}

Material ReadMaterial(StrictMap& m, const std::map<std::string, Material>& named) {
  const YAML::Node n = m.Take("material");
  if (n.IsMap()) return ReadMaterialFields(StrictMap(n, m.Key("material"), m.source()));
  if (!n.IsScalar()) m.Fail(n, m.Key("material"), "must be a material name or {restitution, friction}");
  const auto it = named.find(n.Scalar());
  if (it == named.end()) m.Fail(n, m.Key("material"), "unknown material '" + n.Scalar() + "'");
  return it->second;
}

Pose ReadPose(StrictMap& m) {
  Pose pose;
  pose.p_W_m = m.Vector("center_W_m");
  const double yaw_rad = m.Number("yaw_deg", -360, 360, 0.0) * core::kDegToRad;
  pose.q_WO = Eigen::Quaterniond(Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()));
  return pose;
}

/// Fails at the mapping with the field Validate() names; fields kept in ns
/// are given in ms in the file, so "latency_ns" is reported as "latency_ms".
template <typename Spec>
void Check(const StrictMap& m, const Spec& spec) {
  const core::Status s = spec.Validate();
  if (s) return;
  std::string field = s.field();
  if (field.size() > 3 && field.compare(field.size() - 3, 3, "_ns") == 0)
    field.replace(field.size() - 3, 3, "_ms");
  m.Fail(m.node(), m.Key(field), s.reason());
}

std::int64_t Milliseconds(StrictMap& m, const std::string& key, double max_ms,
                          std::int64_t fallback_ns) {
  const double ms = m.Number(key, 0, max_ms, static_cast<double>(fallback_ns) * 1e-6);
  return static_cast<std::int64_t>(std::llround(ms * 1e6));
}

MocapParams ReadMocap(StrictMap m) {
  MocapParams p;
  p.rate_hz = m.Number("rate_hz", 1, 10000, p.rate_hz);
  p.position_noise_m = m.Number("position_noise_m", 0, 1, p.position_noise_m);
  p.attitude_noise_deg = m.Number("attitude_noise_deg", 0, 10, p.attitude_noise_deg);
  p.latency_ns = Milliseconds(m, "latency_ms", 1000, p.latency_ns);
  p.dropout_probability = m.Number("dropout_probability", 0, 1, p.dropout_probability);
  p.position_bias_W_m = m.Vector("position_bias_W_m", p.position_bias_W_m);
  Check(m, p);
  m.Finish();
  return p;
}

ImuParams ReadImu(StrictMap m) {
  ImuParams p;
  if (m.Choice("profile", {"onboard", "radio"}, "onboard") == "radio") p = ImuParams::Radio();
  p.rate_hz = m.Number("rate_hz", 1, 10000, p.rate_hz);
  p.gyro_noise_radps = m.Number("gyro_noise_radps", 0, 1, p.gyro_noise_radps);
  p.accel_noise_mps2 = m.Number("accel_noise_mps2", 0, 10, p.accel_noise_mps2);
  p.gyro_bias_walk_radps_per_sqrts =
      m.Number("gyro_bias_walk_radps_per_sqrts", 0, 0.1, p.gyro_bias_walk_radps_per_sqrts);
  p.initial_gyro_bias_B_radps = m.Vector("initial_gyro_bias_B_radps", p.initial_gyro_bias_B_radps);
  p.accel_bias_B_mps2 = m.Vector("accel_bias_B_mps2", p.accel_bias_B_mps2);
  p.latency_ns = Milliseconds(m, "latency_ms", 1000, p.latency_ns);
  p.dropout_probability = m.Number("dropout_probability", 0, 1, p.dropout_probability);
  Check(m, p);
  m.Finish();
  return p;
}

}  // namespace

std::int64_t WorldConfig::physics_step_ns() const { return std::llround(1e9 / physics_hz); }

std::int64_t WorldConfig::steps_per_tick() const { return std::llround(physics_hz / control_hz); }

namespace {

void ReadRates(StrictMap rates, WorldConfig* c) {
  c->physics_hz = rates.Number("physics_hz", 100, 10000, c->physics_hz);
  const double step_ns = 1e9 / c->physics_hz;
  if (std::abs(step_ns - std::round(step_ns)) > 1e-6)
    rates.Fail(rates.node(), rates.Key("physics_hz"),
               "must give a whole number of ns per step (e.g. 1000, 500, 250)");
  c->control_hz = rates.Number("control_hz", 1, c->physics_hz, c->control_hz);
  const double ratio = c->physics_hz / c->control_hz;
  if (std::abs(ratio - std::round(ratio)) > 1e-9)
    rates.Fail(rates.node(), rates.Key("control_hz"), "must divide physics_hz");
  rates.Finish();
}

void ReadRoom(StrictMap room, WorldConfig* c) {
  c->has_room = true;
  c->room_min_W_m = room.Vector("min_W_m");
  c->room_max_W_m = room.Vector("max_W_m");
  if (!(c->room_min_W_m.array() < c->room_max_W_m.array()).all())
    room.Fail(room.node(), room.Key("max_W_m"), "must be above min_W_m on every axis");
  room.Finish();
}

void ReadGusts(StrictMap g, WindParams* wind) {
  wind->gust_sigma_W_mps = g.VectorIn("sigma_W_mps", 0, 20);  // [m/s] a spread, never < 0
  wind->gust_correlation_s = g.Number("correlation_s", 1e-3, 3600, wind->gust_correlation_s);
  wind->step_ns = Milliseconds(g, "step_ms", 1000, wind->step_ns);
  Check(g, *wind);
  g.Finish();
}

void ReadWatchdog(StrictMap w, core::WatchdogParams* watchdog) {
  watchdog->level_after_ns = Milliseconds(w, "level_after_ms", 3.6e6, watchdog->level_after_ns);
  watchdog->stop_after_ns = Milliseconds(w, "stop_after_ms", 3.6e6, watchdog->stop_after_ns);
  Check(w, *watchdog);
  w.Finish();
}

std::map<std::string, Material> ReadMaterials(StrictMap mats) {
  std::map<std::string, Material> materials;
  for (const auto& item : mats.node()) {
    const std::string name = item.first.Scalar();
    materials[name] = ReadMaterialFields(mats.Map(name));
  }
  mats.Finish();
  return materials;
}

// One obstacle of the list, `kind` its key ("floor", "box", ...); `m` its
// fields. Returns false for an unknown kind.
bool ReadObstacle(const std::string& kind, StrictMap& m,
                  const std::map<std::string, Material>& materials, WorldConfig* c,
                  int* list_index) {
  if (kind == "floor" || kind == "ceiling") {
    PlaneSpec p;
    const double z = m.Number("z_m", -1e4, 1e4);
    p.normal_W = Eigen::Vector3d(0, 0, kind == "floor" ? 1.0 : -1.0);
    p.offset_m = kind == "floor" ? z : -z;
    p.material = ReadMaterial(m, materials);
    Check(m, p);
    c->planes.push_back(p);
    *list_index = 0;
  } else if (kind == "box" || kind == "wall") {
    BoxSpec b;
    b.pose = ReadPose(m);
    b.half_extents_m = m.VectorIn("half_extents_m", 1e-3, 1e4);  // [m] each > 0
    b.material = ReadMaterial(m, materials);
    Check(m, b);
    c->boxes.push_back(b);
    *list_index = 1;
  } else if (kind == "cylinder") {
    CylinderSpec cy;
    cy.pose = ReadPose(m);
    cy.radius_m = m.Number("radius_m", 1e-3, 100);
    cy.half_height_m = m.Number("half_height_m", 1e-3, 100);
    cy.material = ReadMaterial(m, materials);
    Check(m, cy);
    c->cylinders.push_back(cy);
    *list_index = 2;
  } else if (kind == "window") {
    WindowFrameSpec w;
    w.pose = ReadPose(m);
    w.width_m = m.Number("width_m", 1e-3, 100);
    w.height_m = m.Number("height_m", 1e-3, 100);
    w.thickness_m = m.Number("thickness_m", 1e-3, 10);
    w.opening_width_m = m.Number("opening_width_m", 1e-3, 100);
    w.opening_height_m = m.Number("opening_height_m", 1e-3, 100);
    w.opening_center_y_m = m.Number("opening_center_y_m", -100, 100, 0.0);
    w.opening_center_z_m = m.Number("opening_center_z_m", -100, 100, 0.0);
    w.material = ReadMaterial(m, materials);
    Check(m, w);
    c->windows.push_back(w);
    *list_index = 3;
  } else {
    return false;
  }
  return true;
}

void ReadObstacles(StrictMap& top, const std::string& source,
                   const std::map<std::string, Material>& materials, WorldConfig* c) {
  const YAML::Node list = top.Take("obstacles");
  if (!list.IsSequence()) top.Fail(list, "obstacles", "must be a list");
  std::vector<std::string> where[4];  // planes, boxes, cylinders, windows
  for (std::size_t i = 0; i < list.size(); ++i) {
    const YAML::Node entry = list[i];
    const std::string at = "obstacles[" + std::to_string(i) + "]";
    if (!entry.IsMap() || entry.size() != 1)
      top.Fail(entry, at, "must be one of {floor, ceiling, box, wall, cylinder, window: {...}}");
    const std::string kind = entry.begin()->first.Scalar();
    StrictMap m(entry.begin()->second, at + "." + kind, source);
    const std::string here = m.Where(entry, at + "." + kind);
    int list_index = 0;
    if (!ReadObstacle(kind, m, materials, c, &list_index))
      top.Fail(entry.begin()->first, at + "." + kind,
               "unknown obstacle (floor, ceiling, box, wall, cylinder, window)");
    where[list_index].push_back(here);
    m.Finish();
  }
  for (const auto& kind : where)
    c->obstacle_where.insert(c->obstacle_where.end(), kind.begin(), kind.end());
}

}  // namespace

WorldConfig ParseWorldConfig(const std::string& text, const std::string& source) {
  const YAML::Node root = config::ParseYaml(text, source);
  if (!root || root.IsNull()) throw ConfigError(source + ": empty world file");
  StrictMap top(root, "", source);
  WorldConfig c;
  c.name = top.Text("name");
  c.seed = static_cast<std::uint64_t>(top.Number("seed", 0, 9.007199254740992e15, 1.0));
  if (top.Has("rates")) ReadRates(top.Map("rates"), &c);
  if (top.Has("room")) ReadRoom(top.Map("room"), &c);
  c.wind.mean_W_mps = top.Vector("wind_W_mps", Eigen::Vector3d::Zero());
  if (top.Has("gusts")) {
    ReadGusts(top.Map("gusts"), &c.wind);
  } else if (const core::Status s = c.wind.Validate(); !s) {
    top.Fail(root, "wind_W_mps", s.reason());
  }
  if (top.Has("sensors")) {
    StrictMap sensors = top.Map("sensors");
    if (sensors.Has("mocap")) c.mocap = ReadMocap(sensors.Map("mocap"));
    if (sensors.Has("imu")) c.imu = ReadImu(sensors.Map("imu"));
    sensors.Finish();
  }
  if (top.Has("watchdog")) ReadWatchdog(top.Map("watchdog"), &c.watchdog);
  std::map<std::string, Material> materials;
  if (top.Has("materials")) materials = ReadMaterials(top.Map("materials"));
  if (top.Has("obstacles")) ReadObstacles(top, source, materials, &c);
  top.Finish();
  return c;
}

WorldConfig LoadWorldConfig(const std::string& path) {
  return ParseWorldConfig(config::ReadFile(path), path);
}

WorldParams WorldParamsFor(const WorldConfig& config) {
  WorldParams p;
  p.step_ns = config.physics_step_ns();
  return p;
}

core::Status Populate(const WorldConfig& c, World* world) {
  for (const auto& p : c.planes)
    if (const auto s = world->AddPlane(p); !s) return s;
  for (const auto& b : c.boxes)
    if (const auto s = world->AddBox(b); !s) return s;
  for (const auto& cy : c.cylinders)
    if (const auto s = world->AddCylinder(cy); !s) return s;
  for (const auto& w : c.windows)
    if (const auto s = world->AddWindowFrame(w); !s) return s;
  return world->SetWind(c.wind.mean_W_mps);
}

core::EstimatorParams EstimatorNoiseFor(const WorldConfig& config, core::EstimatorParams base) {
  base.mocap_position_noise_m = std::max(config.mocap.position_noise_m, 1e-5);
  base.mocap_attitude_noise_deg = std::max(config.mocap.attitude_noise_deg, 1e-3);
  base.gyro_noise_radps = std::max(config.imu.gyro_noise_radps, 1e-5);
  base.accel_noise_mps2 = std::max(config.imu.accel_noise_mps2, 1e-4);
  base.gyro_bias_walk_radps_per_sqrts = config.imu.gyro_bias_walk_radps_per_sqrts;
  return base;
}

}  // namespace sblimp::physics
