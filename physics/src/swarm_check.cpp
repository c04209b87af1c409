#include "sblimp/physics/swarm_check.h"

#include <Eigen/Geometry>
#include <map>
#include <sstream>

#include "sblimp/physics/world.h"

namespace sblimp::physics {
namespace {

using config::SwarmConfig;
using config::VehicleEntry;

std::string Key(std::size_t i) { return "vehicles[" + std::to_string(i) + "].start.p_W_m"; }

// "SWARM:LINE:COLUMN: vehicles[i].start.p_W_m" (no line when it is unknown).
std::string Where(const SwarmConfig& swarm, std::size_t i) {
  const VehicleEntry& v = swarm.vehicles[i];
  std::ostringstream out;
  out << swarm.source << ":";
  if (v.start_line > 0) out << v.start_line << ":" << v.start_column << ":";
  out << " " << Key(i);
  return out.str();
}

// The first axis on which p leaves [lo, hi], as "x = 9999 m is outside
// [-5, 5] m"; "" when p is inside.
std::string Outside(const Eigen::Vector3d& p, const Eigen::Vector3d& lo,
                    const Eigen::Vector3d& hi) {
  for (int k = 0; k < 3; ++k) {
    if (p[k] >= lo[k] && p[k] <= hi[k]) continue;
    std::ostringstream out;
    out << "xyz"[k] << " = " << p[k] << " m is outside [" << lo[k] << ", " << hi[k] << "] m";
    return out.str();
  }
  return "";
}

// The part of a vehicle that overlaps, with the numbers that place it.
std::string ShapeOf(const core::VehicleParams& p, VehiclePart part) {
  std::ostringstream out;
  if (part == VehiclePart::kGondola) {
    out << "its gondola (" << 2 * p.gondola.radius_m << " m across, " << 2 * p.gondola.half_height_m
        << " m tall, centred " << p.gondola.center_z_m << " m above the start)";
    return out.str();
  }
  out << "its balloon (semi-axes " << p.balloon.semi_axis_x_m << " x " << p.balloon.semi_axis_y_m
      << " x " << p.balloon.semi_axis_z_m << " m, " << p.body.L_b_m << " m above the start)";
  return out.str();
}

const char* PartName(VehiclePart part) {
  return part == VehiclePart::kGondola ? "gondola" : "balloon";
}

}  // namespace

std::vector<std::string> SwarmWorldProblems(const SwarmConfig& swarm, const WorldConfig& world) {
  std::vector<std::vector<std::string>> per_vehicle(swarm.vehicles.size());
  auto add = [&](std::size_t i, const std::string& why) {
    per_vehicle[i].push_back(Where(swarm, i) + ": " + why);
  };
  const std::string world_name = "world " + world.name;

  // The start point: room, geofence, floors and ceilings.
  for (std::size_t i = 0; i < swarm.vehicles.size(); ++i) {
    const Eigen::Vector3d& p = swarm.vehicles[i].start_p_W_m;
    if (world.has_room)
      if (const std::string out = Outside(p, world.room_min_W_m, world.room_max_W_m); !out.empty())
        add(i, out + ": outside the room of " + world_name);
    if (const std::string out = Outside(p, swarm.geofence_min_W_m, swarm.geofence_max_W_m);
        !out.empty())
      add(i, out + ": outside the geofence");
    for (std::size_t k = 0; k < world.planes.size(); ++k) {
      const PlaneSpec& plane = world.planes[k];
      const double norm = plane.normal_W.norm();
      const double height_m = plane.normal_W.dot(p) / norm - plane.offset_m / norm;
      if (height_m > 0) continue;
      const bool floor = plane.normal_W.z() > 0 && plane.normal_W.head<2>().isZero();
      const bool ceiling = plane.normal_W.z() < 0 && plane.normal_W.head<2>().isZero();
      std::ostringstream why;
      if (floor || ceiling)
        why << "z = " << p.z() << " m is "
            << (floor ? "at or below the floor" : "at or above the ceiling")
            << " at z = " << plane.offset_m / plane.normal_W.z() << " m";
      else
        why << "is " << -height_m << " m inside a plane";
      const std::string& at =
          k < world.obstacle_where.size() ? world.obstacle_where[k] : world_name;
      add(i, why.str() + " (" + at + ")");
    }
  }

  // The shapes: the world's own World, every vehicle placed at its start.
  World bullet(WorldParamsFor(world));
  if (const core::Status s = Populate(world, &bullet); !s)
    return {world_name + ": " + s.field() + ": " + s.reason()};
  std::map<BlimpId, std::size_t> index_of;
  for (std::size_t i = 0; i < swarm.vehicles.size(); ++i) {
    const VehicleEntry& v = swarm.vehicles[i];
    BlimpInit init;
    init.p_W_m = v.start_p_W_m;
    init.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(v.start_yaw_rad, Eigen::Vector3d::UnitZ()));
    if (const core::Status s = bullet.AddBlimp(v.id, v.true_params, init); !s) {
      add(i, "the world cannot place vehicle " + std::to_string(v.id) + ": " + s.field() + ": " +
                 s.reason());
      continue;
    }
    index_of[v.id] = i;
  }
  for (const Overlap& o : bullet.Overlaps()) {
    if (o.a.kind != BodyRef::Kind::kBlimp) continue;  // static pairs: not the swarm's doing
    std::ostringstream depth;
    depth << o.depth_m;
    if (o.b.kind == BodyRef::Kind::kObstacle) {
      const std::size_t i = index_of.at(o.a.id);
      const std::string at = o.b.id < world.obstacle_where.size()
                                 ? world.obstacle_where[o.b.id]
                                 : world_name + " obstacle " + std::to_string(o.b.id);
      add(i, ShapeOf(swarm.vehicles[i].true_params, o.part_a) + " is not clear of " + at + " (" +
                 depth.str() + " m deep)");
    } else {
      // Said at the later vehicle: the earlier one was placed first.
      const std::size_t first = index_of.at(o.a.id), second = index_of.at(o.b.id);
      std::ostringstream why;
      why << ShapeOf(swarm.vehicles[second].true_params, o.part_b) << " is not clear of vehicle "
          << swarm.vehicles[first].id << "'s " << PartName(o.part_a) << " (" << Key(first);
      if (swarm.vehicles[first].start_line > 0)
        why << ", line " << swarm.vehicles[first].start_line;
      why << ") (" << depth.str() << " m deep)";
      add(second, why.str());
    }
  }
  std::vector<std::string> out;
  for (auto& lines : per_vehicle)
    for (auto& line : lines) out.push_back(std::move(line));
  return out;
}

void CheckSwarmAgainstWorld(const SwarmConfig& swarm, const WorldConfig& world) {
  const std::vector<std::string> problems = SwarmWorldProblems(swarm, world);
  if (problems.empty()) return;
  std::string text;
  for (const std::string& p : problems) text += (text.empty() ? "" : "\n") + p;
  throw ConfigError(text);
}

}  // namespace sblimp::physics
