#include "sblimp/physics/simulation.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace sblimp::physics {
namespace {

[[noreturn]] void Throw(const std::string& what, const core::Status& s) {
  throw std::invalid_argument(what + ": " + s.field() + ": " + s.reason());
}

// Samples per tick the buffers start with, so that steady state never
// grows them (a sensor can deliver at most one sample per physics step).
std::size_t Reserve(double rate_hz, std::int64_t tick_ns) {
  return static_cast<std::size_t>(rate_hz * static_cast<double>(tick_ns) * 1e-9) + 4;
}

}  // namespace

Simulation::Vehicle::Vehicle(const SimBlimpSpec& spec, const WorldConfig& world,
                             std::uint64_t seed)
    : id(spec.id),
      params(spec.true_params),
      mocap(world.mocap, seed, spec.id),
      imu(world.imu, seed, spec.id),
      watchdog(world.watchdog, spec.true_params),
      lift_loss_at_ns(spec.lift_loss_at_ns),
      lift_loss_N(spec.lift_loss_N) {}

Simulation::Simulation(const WorldConfig& config, const std::vector<SimBlimpSpec>& blimps,
                       std::uint64_t seed)
    : world_(WorldParamsFor(config)),
      wind_(config.wind, seed),
      tick_ns_(config.physics_step_ns() * config.steps_per_tick()),
      steps_per_tick_(config.steps_per_tick()),
      seed_(seed),
      mocap_rate_hz_(config.mocap.rate_hz),
      imu_rate_hz_(config.imu.rate_hz) {
  if (const core::Status s = Populate(config, &world_); !s) Throw("world " + config.name, s);
  vehicles_.reserve(blimps.size());
  for (const SimBlimpSpec& b : blimps) {
    const std::string who = "vehicle " + std::to_string(b.id);
    if (index_.count(b.id)) throw std::invalid_argument(who + ": id: listed twice");
    if (const core::Status s = world_.AddBlimp(b.id, b.true_params, b.init); !s) Throw(who, s);
    index_[b.id] = static_cast<int>(vehicles_.size());
    vehicles_.emplace_back(b, config, seed);
    Vehicle& v = vehicles_.back();
    v.out.mocap.reserve(Reserve(config.mocap.rate_hz, tick_ns_));
    v.out.imu.reserve(Reserve(config.imu.rate_hz, tick_ns_));
    v.out.contacts.reserve(8);
  }
  v_before_.resize(vehicles_.size());
  contacts_.reserve(16);
  step_contacts_.reserve(16);
  // Tick 0's outputs: the sensors see the start (a capture due at t = 0 and
  // delivered with no latency belongs to tick 0).
  const Eigen::Vector3d wind = wind_.At(0);
  if (const core::Status s = world_.SetWind(wind); !s) Throw("wind", s);
  for (Vehicle& v : vehicles_) {
    if (const core::Status s = world_.GetState(v.id, &v.out.truth); !s)
      Throw("vehicle " + std::to_string(v.id), s);
    v.out.wind_W_mps = wind;
    if (const core::Status s = Sense(&v, v.out.truth.v_W_mps); !s)
      Throw("vehicle " + std::to_string(v.id), s);
  }
}

int Simulation::index_of(BlimpId id) const {
  const auto it = index_.find(id);
  return it == index_.end() ? -1 : it->second;
}

core::Status Simulation::Command(BlimpId id, const Eigen::Vector4d& thrust_N, bool armed) {
  const int i = index_of(id);
  if (i < 0) return core::Status::Reject("vehicle_id", "not simulated here");
  Vehicle& v = vehicles_[static_cast<std::size_t>(i)];
  if (!thrust_N.allFinite()) {
    ++v.counters.rejected_commands;
    return core::Status::Reject("thrust_N", "must be finite");
  }
  const Eigen::Vector4d applied = armed ? thrust_N : Eigen::Vector4d::Zero();
  if (const core::Status s = v.watchdog.OnCommand(time_ns(), applied); !s) return s;
  ++v.counters.commands;
  v.counters.refused_while_locked = v.watchdog.refused_while_locked();
  return core::Status::Ok();
}

core::Status Simulation::Sense(Vehicle* v, const Eigen::Vector3d& v_before_W_mps) {
  const std::int64_t now = time_ns();
  const double dt = world_.dt_s();
  v->out.accel_W_mps2 = now == 0 ? Eigen::Vector3d::Zero()
                                 : Eigen::Vector3d((v->out.truth.v_W_mps - v_before_W_mps) / dt);
  bool produced = false;
  MocapSample m;
  if (const core::Status s = v->mocap.Update(now, v->out.truth, &m, &produced); !s) return s;
  while (produced) {
    v->out.mocap.push_back(m);
    ++v->counters.mocap_samples;
    produced = v->mocap.PopDue(now, &m);
  }
  ImuSample imu;
  if (const core::Status s =
          v->imu.Update(now, v->out.truth, v->out.accel_W_mps2, &imu, &produced);
      !s)
    return s;
  while (produced) {
    v->out.imu.push_back(imu);
    ++v->counters.imu_samples;
    produced = v->imu.PopDue(now, &imu);
  }
  return core::Status::Ok();
}

core::Status Simulation::AdvanceTick() {
  contacts_.clear();
  for (Vehicle& v : vehicles_) {
    v.out.mocap.clear();
    v.out.imu.clear();
    v.out.contacts.clear();
  }
  for (std::int64_t step = 0; step < steps_per_tick_; ++step) {
    const std::int64_t now = time_ns();
    const Eigen::Vector3d wind = wind_.At(now);
    if (const core::Status s = world_.SetWind(wind); !s) return s;
    for (std::size_t i = 0; i < vehicles_.size(); ++i) {
      Vehicle& v = vehicles_[i];
      if (v.lift_loss_at_ns >= 0 && now >= v.lift_loss_at_ns) {
        v.params.buoyancy.f_b_N -= v.lift_loss_N;
        if (const core::Status s = world_.SetTrueBuoyancy(v.id, v.params.buoyancy.f_b_N); !s)
          return s;
        v.lift_loss_at_ns = -1;
      }
      Eigen::Vector4d rotor_N;
      if (const core::Status s = v.watchdog.Update(now, &rotor_N); !s) return s;
      if (const core::Status s = world_.SetRotorCommand(v.id, rotor_N); !s) return s;
      v_before_[i] = v.out.truth.v_W_mps;
    }
    step_contacts_.clear();
    if (const core::Status s = world_.Step(&step_contacts_); !s) return s;
    for (const ContactEvent& c : step_contacts_) {
      contacts_.push_back(c);
      const int a = index_of(c.a.id);
      if (a >= 0) {
        vehicles_[static_cast<std::size_t>(a)].out.contacts.push_back(c);
        ++vehicles_[static_cast<std::size_t>(a)].counters.contacts;
      }
      if (c.b.kind == BodyRef::Kind::kBlimp) {
        const int b = index_of(c.b.id);
        if (b >= 0) {
          vehicles_[static_cast<std::size_t>(b)].out.contacts.push_back(c);
          ++vehicles_[static_cast<std::size_t>(b)].counters.contacts;
        }
      }
    }
    for (std::size_t i = 0; i < vehicles_.size(); ++i) {
      Vehicle& v = vehicles_[i];
      if (const core::Status s = world_.GetState(v.id, &v.out.truth); !s) return s;
      v.out.wind_W_mps = wind;
      if (const core::Status s = Sense(&v, v_before_[i]); !s) return s;
    }
  }
  for (Vehicle& v : vehicles_) {
    // The stage as of t_k+1, with the command age at the tick boundary.
    Eigen::Vector4d unused;
    if (const core::Status s = v.watchdog.Update(time_ns(), &unused); !s) return s;
    v.out.watchdog = v.watchdog.stage();
  }
  ++tick_;
  return core::Status::Ok();
}

std::vector<SimBlimpSpec> SimulatedBlimps(const config::SwarmConfig& swarm) {
  std::vector<SimBlimpSpec> out;
  for (const config::VehicleEntry& e : swarm.vehicles) {
    // Real vehicles fly in the room, not here; a virtual Crazyflie's blimp
    // flies here, driven by that firmware (sblimp-sim hosts it).
    if (!e.InSimWorld()) continue;
    SimBlimpSpec b;
    b.id = e.id;
    b.true_params = e.true_params;
    b.init.p_W_m = e.start_p_W_m;
    b.init.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(e.start_yaw_rad, Eigen::Vector3d::UnitZ()));
    if (e.lift_loss_at_s >= 0) {
      b.lift_loss_at_ns = static_cast<std::int64_t>(std::llround(e.lift_loss_at_s * 1e9));
      b.lift_loss_N = e.lift_loss_g * 1e-3 * e.true_params.body.gravity_mps2;
    }
    out.push_back(b);
  }
  return out;
}

}  // namespace sblimp::physics
