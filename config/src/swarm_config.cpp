#include "sblimp/config/swarm_config.h"

#include <Eigen/Geometry>
#include <filesystem>
#include <map>
#include <set>
#include <variant>

#include "sblimp/core/flight_computer.h"

namespace sblimp::config {
namespace {

using core::VehicleParams;

// A whole number in [min, max]; `fallback` when the key is absent.
int IntegerOf(StrictMap& m, const std::string& key, int min, int max, int fallback) {
  if (!m.Has(key)) return fallback;
  const YAML::Node node = m.node()[key];
  const double value = m.Number(key, min, max);
  if (std::floor(value) != value) m.Fail(node, m.Key(key), "must be a whole number");
  return static_cast<int>(value);
}

// The three parameter layers of one level (all, a type, a vehicle).
struct Layer {
  std::vector<std::pair<const core::ParamSpec<VehicleParams>*, double>> params, true_only,
      believed_only;
  std::vector<std::pair<double BelievedSensors::*, double>> sensors;
  std::optional<bool> restart_on_failure;
};

// One `sensors:` block: each key with its range (BelievedSensors' doc).
struct SensorKey {
  const char* group;
  const char* key;
  double min, max;
  double BelievedSensors::*field;
};
constexpr SensorKey kSensorKeys[] = {
    {"mocap", "position_noise_m", 1e-5, 1, &BelievedSensors::mocap_position_noise_m},
    {"mocap", "attitude_noise_deg", 1e-3, 10, &BelievedSensors::mocap_attitude_noise_deg},
    {"imu", "gyro_noise_radps", 1e-5, 1, &BelievedSensors::gyro_noise_radps},
    {"imu", "accel_noise_mps2", 1e-4, 10, &BelievedSensors::accel_noise_mps2},
    {"imu", "gyro_bias_walk_radps_per_sqrts", 0, 0.1,
     &BelievedSensors::gyro_bias_walk_radps_per_sqrts},
};

void ReadSensors(StrictMap m, std::vector<std::pair<double BelievedSensors::*, double>>* out) {
  for (const char* group : {"mocap", "imu"}) {
    if (!m.Has(group)) continue;
    StrictMap g = m.Map(group);
    for (const SensorKey& k : kSensorKeys)
      if (std::string(k.group) == group && g.Has(k.key))
        out->emplace_back(k.field, g.Number(k.key, k.min, k.max));
    g.Finish();
  }
  m.Finish();
}

// A mapping of VehicleParamTable names (dotted or nested) to numbers.
void ReadOverrides(const YAML::Node& node, const std::string& path, const std::string& source,
                   std::vector<std::pair<const core::ParamSpec<VehicleParams>*, double>>* out) {
  StrictMap m(node, path, source);
  m.ForEachLeaf([out](StrictMap& owner, const std::string& key, const std::string& name) {
    const auto* spec = core::FindParam(core::VehicleParamTable(), name);
    if (!spec) owner.Fail(owner.node()[key], owner.Key(key), "is not a vehicle parameter");
    out->emplace_back(spec, owner.Number(key, spec->min, spec->max));
  });
  m.Finish();
}

Layer ReadLayer(StrictMap& m) {
  Layer layer;
  for (const char* key : {"params", "true", "believed"}) {
    if (!m.Has(key)) continue;
    auto* target = std::string(key) == "params" ? &layer.params
                   : std::string(key) == "true" ? &layer.true_only
                                                 : &layer.believed_only;
    ReadOverrides(m.Take(key), m.Key(key), m.source(), target);
  }
  if (m.Has("sensors")) ReadSensors(m.Map("sensors"), &layer.sensors);
  if (m.Has("restart"))
    layer.restart_on_failure = m.Choice("restart", {"never", "on-failure"}, "never") == "on-failure";
  return layer;
}

void Apply(const Layer& layer, VehicleEntry* v) {
  for (const auto& [spec, value] : layer.params) {
    spec->ref(v->true_params) = value;
    spec->ref(v->believed_params) = value;
  }
  for (const auto& [spec, value] : layer.true_only) spec->ref(v->true_params) = value;
  for (const auto& [spec, value] : layer.believed_only) spec->ref(v->believed_params) = value;
  for (const auto& [field, value] : layer.sensors) v->believed_sensors.*field = value;
  if (layer.restart_on_failure) v->restart_on_failure = *layer.restart_on_failure;
}

core::YawSpec ReadYaw(StrictMap& m) {
  core::YawSpec yaw;
  yaw.yaw_rad = m.Number("yaw_deg", -360, 360, 0.0) * core::kDegToRad;
  return yaw;
}

// A number of a mission, held to core's mission table (the same ranges a
// live Mission is held to).
double Number(StrictMap& m, const char* key, const core::MissionLimit& limit) {
  return m.Number(key, limit.min, limit.max);
}

// One mission: a one-key mapping naming its kind.
void ReadMission(const YAML::Node& node, const std::string& path, const std::string& source,
                 const core::GeofenceParams& fence, VehicleEntry* v) {
  using namespace core::mission_limits;
  StrictMap outer(node, path, source);
  if (node.size() != 1)
    outer.Fail(node, path, "must name one mission (hover, circle, helix, figure_eight, waypoints, land)");
  const std::string kind = node.begin()->first.Scalar();
  StrictMap m = outer.Map(kind);
  if (kind == "hover") {
    core::HoverSpec s;
    s.p_W_m = m.Vector("p_W_m");
    s.yaw_rad = m.Number("yaw_deg", -360, 360, 0.0) * core::kDegToRad;
    v->mission = s;
  } else if (kind == "circle") {
    core::CircleSpec s;
    s.center_W_m = m.Vector("center_W_m");
    s.radius_m = Number(m, "radius_m", kRadius_m);
    s.speed_mps = Number(m, "speed_mps", kSpeed_mps);
    const std::string plane = m.Choice("plane", {"xy", "xz", "yz"}, "xy");
    s.plane = plane == "xy"   ? core::CirclePlane::kXY
              : plane == "xz" ? core::CirclePlane::kXZ
                              : core::CirclePlane::kYZ;
    s.start_phase_rad = m.Number("start_phase_deg", -360, 360, 0.0) * core::kDegToRad;
    s.direction = m.Choice("direction", {"ccw", "cw"}, "ccw") == "ccw" ? core::TurnDirection::kPositive
                                                                      : core::TurnDirection::kNegative;
    s.yaw = ReadYaw(m);
    v->mission = s;
  } else if (kind == "helix") {
    core::HelixSpec s;
    const YAML::Node c = m.Take("center_xy_W_m");
    if (!c.IsSequence() || c.size() != 2) m.Fail(c, m.Key("center_xy_W_m"), "must be a list of 2 numbers");
    s.center_xy_W_m = {m.ToNumber(c[0], m.Key("center_xy_W_m[0]"), kCoordinate_m.min, kCoordinate_m.max),
                       m.ToNumber(c[1], m.Key("center_xy_W_m[1]"), kCoordinate_m.min, kCoordinate_m.max)};
    s.radius_m = Number(m, "radius_m", kRadius_m);
    s.z_start_m = Number(m, "z_start_m", kHeight_m);
    s.z_end_m = Number(m, "z_end_m", kHeight_m);
    s.speed_start_mps = Number(m, "speed_start_mps", kSpeed_mps);
    s.speed_end_mps = Number(m, "speed_end_mps", kSpeed_mps);
    s.duration_s = Number(m, "duration_s", kDuration_s);
    s.yaw = ReadYaw(m);
    v->mission = s;
  } else if (kind == "figure_eight") {
    core::FigureEightSpec s;
    s.center_W_m = m.Vector("center_W_m");
    s.half_width_m = Number(m, "half_width_m", kRadius_m);
    s.half_height_m = Number(m, "half_height_m", kRadius_m);
    s.period_s = Number(m, "period_s", kDuration_s);
    s.yaw = ReadYaw(m);
    v->mission = s;
  } else if (kind == "waypoints") {
    core::WaypointsSpec s;
    const YAML::Node pts = m.Take("points_W_m");
    if (!pts.IsSequence() || pts.size() == 0)
      m.Fail(pts, m.Key("points_W_m"), "must be a list of [x, y, z] points");
    for (std::size_t i = 0; i < pts.size(); ++i)
      s.points_W_m.push_back(m.ToVector(pts[i], m.Key("points_W_m[" + std::to_string(i) + "]")));
    s.cruise_speed_mps = Number(m, "cruise_speed_mps", kSpeed_mps);
    s.yaw = ReadYaw(m);
    v->mission = s;
  } else if (kind == "land") {
    v->land = true;
  } else {
    outer.Fail(node.begin()->first, outer.Key(kind),
               "unknown mission (hover, circle, helix, figure_eight, waypoints, land)");
  }
  m.Finish();
  if (v->mission) {
    const core::Status s = core::Validate(*v->mission);
    if (!s) m.Fail(m.node(), m.Key(s.field()), s.reason());
    // A live mission must stay inside the fence too (the agent refuses it).
    if (const core::Status f = core::CheckInsideGeofence(*v->mission, fence); !f)
      outer.Fail(node, path, f.reason());
  }
}

}  // namespace

core::EstimatorParams BelievedSensors::ApplyTo(core::EstimatorParams base) const {
  base.mocap_position_noise_m = mocap_position_noise_m;
  base.mocap_attitude_noise_deg = mocap_attitude_noise_deg;
  base.gyro_noise_radps = gyro_noise_radps;
  base.accel_noise_mps2 = accel_noise_mps2;
  base.gyro_bias_walk_radps_per_sqrts = gyro_bias_walk_radps_per_sqrts;
  return base;
}

std::optional<address::LinkUri> VehicleEntry::LinkAddress() const {
  struct Visitor {
    std::optional<address::LinkUri> operator()(const Simulated&) const { return std::nullopt; }
    std::optional<address::LinkUri> operator()(const VirtualCrazyflie& k) const { return k.address; }
    std::optional<address::LinkUri> operator()(const RealCrazyflie& k) const { return k.address; }
    std::optional<address::LinkUri> operator()(const FirmwareInTheLoop& k) const { return k.address; }
  };
  return std::visit(Visitor{}, kind);
}

bool Expectations::empty() const {
  return !recovered_within_s && !max_excursion_m && !contacts_min && !contacts_max &&
         !mean_error_m && !tolerance_m && !hold_s;
}

Expectations Expectations::OverriddenBy(const Expectations& over) const {
  Expectations e = *this;
  auto take = [](auto& into, const auto& from) {
    if (from) into = from;
  };
  take(e.recovered_within_s, over.recovered_within_s);
  take(e.max_excursion_m, over.max_excursion_m);
  take(e.contacts_min, over.contacts_min);
  take(e.contacts_max, over.contacts_max);
  take(e.mean_error_m, over.mean_error_m);
  take(e.tolerance_m, over.tolerance_m);
  take(e.hold_s, over.hold_s);
  return e;
}

const VehicleEntry* SwarmConfig::Find(std::uint16_t id) const {
  for (const auto& v : vehicles)
    if (v.id == id) return &v;
  return nullptr;
}

namespace {

void ReadGeofence(StrictMap fence, SwarmConfig* c) {
  c->geofence_min_W_m = fence.Vector("min_W_m");
  c->geofence_max_W_m = fence.Vector("max_W_m");
  if (!(c->geofence_min_W_m.array() < c->geofence_max_W_m.array()).all())
    fence.Fail(fence.node(), fence.Key("max_W_m"), "must be above min_W_m on every axis");
  fence.Finish();
}

// One `expect:` block (Expectations' doc has each key's unit and range).
Expectations ReadExpect(StrictMap m) {
  Expectations e;
  auto real = [&m](const char* key, double min, double max, std::optional<double>& out) {
    if (m.Has(key)) out = m.Number(key, min, max);
  };
  auto count = [&m](const char* key, std::optional<std::int64_t>& out) {
    if (!m.Has(key)) return;
    const YAML::Node node = m.node()[key];
    const double value = m.Number(key, 0, 1e9);
    if (std::floor(value) != value) m.Fail(node, m.Key(key), "must be a whole number");
    out = static_cast<std::int64_t>(value);
  };
  real("recovered_within_s", 0, 1e6, e.recovered_within_s);
  real("max_excursion_m", 0, 100, e.max_excursion_m);
  count("contacts_min", e.contacts_min);
  count("contacts_max", e.contacts_max);
  real("mean_error_m", 0, 100, e.mean_error_m);
  real("tolerance_m", 1e-4, 10, e.tolerance_m);
  real("hold_s", 0, 3600, e.hold_s);
  m.Finish();
  return e;
}

// contacts_min above contacts_max (after the vehicle's block overrode the
// top level's) can never pass: an error at the block that set the later.
void CheckContactBounds(const Expectations& e, const StrictMap& at, const YAML::Node& node) {
  if (e.contacts_min && e.contacts_max && *e.contacts_min > *e.contacts_max)
    at.Fail(node, at.Key("contacts_max"),
            "= " + std::to_string(*e.contacts_max) + " is below contacts_min = " +
                std::to_string(*e.contacts_min));
}

void ReadVerdict(StrictMap t, SwarmConfig* c) {
  c->verdict.missed_ticks_max = IntegerOf(t, "missed_ticks_max", 0, 1000000000, 0);
  c->verdict.lost_samples_max = IntegerOf(t, "lost_samples_max", 0, 1000000000, 0);
  c->verdict.recorder_restarts_max = IntegerOf(t, "recorder_restarts_max", 0, 100, 0);
  t.Finish();
}

std::map<std::string, Layer> ReadTypes(StrictMap t) {
  std::map<std::string, Layer> types;
  for (const auto& item : t.node()) {
    StrictMap m = t.Map(item.first.Scalar());
    types[item.first.Scalar()] = ReadLayer(m);
    m.Finish();
  }
  t.Finish();
  return types;
}

void ReadStart(StrictMap start, VehicleEntry* v) {
  if (const YAML::Node p = start.node()["p_W_m"]; p && p.Mark().line >= 0) {
    v->start_line = p.Mark().line + 1;
    v->start_column = p.Mark().column + 1;
  }
  v->start_p_W_m = start.Vector("p_W_m");
  v->start_yaw_rad = start.Number("yaw_deg", -360, 360, 0.0) * core::kDegToRad;
  start.Finish();
}

void ReadLiftLoss(StrictMap loss, VehicleEntry* v) {
  v->lift_loss_at_s = loss.Number("at_s", 0, 1e6);
  v->lift_loss_g = loss.Number("mass_g", 0, 100);  // a leak loses lift; it never adds any
  loss.Finish();
}

// What the vehicle is, from its hardware block: a real Crazyflie at its
// address, or a virtual one (udp:// only) that sblimp-sim serves.
void ReadHardware(StrictMap hw, VehicleEntry* v) {
  const std::string uri_text = hw.Text("uri");
  if (uri_text.rfind("radio://", 0) != 0 && uri_text.rfind("udp://", 0) != 0)
    hw.Fail(hw.node()["uri"], hw.Key("uri"), "must be a radio:// or udp:// URI");
  const address::UriResult uri = address::ParseUri(uri_text);
  if (!uri.ok) hw.Fail(hw.node()["uri"], hw.Key("uri"), uri.error);
  HardwareLink& h = v->hardware;
  v->kind = RealCrazyflie{uri.uri};
  if (hw.Has("virtual")) {
    const YAML::Node node = hw.Take("virtual");
    const auto* udp = std::get_if<address::UdpUri>(&uri.uri);
    bool is_virtual = false;
    if (node.IsScalar() && node.Scalar() == "firmware") {
      if (udp == nullptr) hw.Fail(node, hw.Key("virtual"), "firmware in the loop needs a udp:// uri");
      // Declared (FirmwareInTheLoop) so every process already switches
      // over it; there is no backend for it yet.
      hw.Fail(node, hw.Key("virtual"),
              "the real firmware in the loop (virtual: firmware) is not yet supported");
    }
    if (!YAML::convert<bool>::decode(node, is_virtual))
      hw.Fail(node, hw.Key("virtual"), "must be true or false");
    if (is_virtual && udp == nullptr)
      hw.Fail(node, hw.Key("virtual"), "a virtual Crazyflie needs a udp:// uri");
    if (is_virtual) v->kind = VirtualCrazyflie{*udp};
  }
  h.setpoint = hw.Choice("setpoint", {"velocity_world", "full_state"}, "velocity_world") ==
                       "full_state"
                   ? HardwareLink::Setpoint::kFullState
                   : HardwareLink::Setpoint::kVelocityWorld;
  h.mocap = hw.Choice("mocap", {"extpose", "packed"}, "extpose") == "packed"
                ? HardwareLink::MocapRoute::kPacked
                : HardwareLink::MocapRoute::kExtPose;
  h.controller = IntegerOf(hw, "controller", -1, 255, -1);
  h.rigid_body = IntegerOf(hw, "rigid_body", 1, 65535, v->id == 0 ? 1 : v->id);
  hw.Finish();
}

// One entry of `vehicles:`, its layers applied in order (all, its type,
// its own), then checked.
VehicleEntry ReadVehicle(StrictMap& m, const YAML::Node& node, const Layer& all,
                         const std::map<std::string, Layer>& types, const SwarmConfig& c,
                         const std::string& source, std::set<int>* ids) {
  VehicleEntry v;
  v.line = node.Mark().line + 1;
  const YAML::Node id_node = m.node()["id"];
  v.id = static_cast<std::uint16_t>(m.Number("id", 0, 65535));
  if (std::floor(id_node.as<double>()) != id_node.as<double>())
    m.Fail(id_node, m.Key("id"), "must be a whole number");
  if (!ids->insert(v.id).second) m.Fail(id_node, m.Key("id"), "is used by another vehicle");
  Apply(all, &v);
  if (m.Has("type")) {
    v.type = m.Text("type");
    const auto it = types.find(v.type);
    if (it == types.end()) m.Fail(m.node()["type"], m.Key("type"), "unknown type '" + v.type + "'");
    Apply(it->second, &v);
  }
  Apply(ReadLayer(m), &v);
  ReadStart(m.Map("start"), &v);
  if (m.Has("mission")) {
    core::GeofenceParams fence;
    fence.min_W_m = c.geofence_min_W_m;
    fence.max_W_m = c.geofence_max_W_m;
    ReadMission(m.Take("mission"), m.Key("mission"), source, fence, &v);
  } else {
    v.mission = core::HoverSpec{v.start_p_W_m, v.start_yaw_rad};
  }
  if (m.Has("lift_loss")) ReadLiftLoss(m.Map("lift_loss"), &v);
  v.expect = c.expect;
  if (m.Has("expect")) {
    const YAML::Node block = m.node()["expect"];
    v.expect = c.expect.OverriddenBy(ReadExpect(m.Map("expect")));
    CheckContactBounds(v.expect, StrictMap(block, m.Key("expect"), source), block);
  }
  if (m.Has("hardware")) ReadHardware(m.Map("hardware"), &v);
  for (const auto* params : {&v.true_params, &v.believed_params}) {
    const auto errors = core::Validate(*params);
    if (!errors.empty())
      m.Fail(m.node(), m.Key(params == &v.true_params ? "true" : "believed"),
             core::Describe(errors));
  }
  m.Finish();
  return v;
}

}  // namespace

SwarmConfig ParseSwarmConfig(const std::string& text, const std::string& source,
                             const std::string& base_dir) {
  const YAML::Node root = ParseYaml(text, source);
  if (!root || root.IsNull()) throw ConfigError(source + ": empty swarm file");
  StrictMap top(root, "", source);
  SwarmConfig c;
  c.source = source;
  const std::string world = top.Text("world");
  c.world_path = (std::filesystem::path(base_dir) / world).lexically_normal().string();
  ReadGeofence(top.Map("geofence"), &c);
  if (top.Has("recorder")) {
    StrictMap r = top.Map("recorder");
    c.recorder_restart_on_failure =
        r.Choice("restart", {"never", "on-failure"}, "on-failure") == "on-failure";
    r.Finish();
  }
  if (top.Has("verdict")) ReadVerdict(top.Map("verdict"), &c);
  if (top.Has("expect")) {
    const YAML::Node node = top.node()["expect"];
    c.expect = ReadExpect(top.Map("expect"));
    CheckContactBounds(c.expect, StrictMap(node, "expect", source), node);
  }
  Layer all;
  if (top.Has("all")) {
    StrictMap m = top.Map("all");
    all = ReadLayer(m);
    m.Finish();
  }
  std::map<std::string, Layer> types;
  if (top.Has("types")) types = ReadTypes(top.Map("types"));
  const YAML::Node list = top.Take("vehicles");
  if (!list.IsSequence() || list.size() == 0)
    top.Fail(list, "vehicles", "must be a list of one or more vehicles");
  std::set<int> ids;
  for (std::size_t i = 0; i < list.size(); ++i) {
    StrictMap m(list[i], "vehicles[" + std::to_string(i) + "]", source);
    c.vehicles.push_back(ReadVehicle(m, list[i], all, types, c, source, &ids));
  }
  top.Finish();
  return c;
}

SwarmConfig LoadSwarmConfig(const std::string& path) {
  return ParseSwarmConfig(ReadFile(path), path,
                          std::filesystem::path(path).parent_path().string());
}

}  // namespace sblimp::config
