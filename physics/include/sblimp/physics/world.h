#pragma once
/// @file
/// World: the Bullet world that steps swing-blimps with core's 3-D model.
///
/// What it is: a btDiscreteDynamicsWorld (behind a pimpl: no Bullet in this
/// header) holding blimps (dynamic rigid bodies) and static obstacles.
/// Bullet has no gravity here: every force on a blimp comes from
/// core::VehicleModel::Wrench, and Bullet adds only contacts.
///
/// Inputs (set between steps):
///   - per blimp, the commanded rotor thrusts u_cmd (N, 4 rotors, clamped to
///     the rotor limits by the model), held until changed;
///   - the wind (m/s, W), constant, passed to every blimp's Wrench.
/// Outputs:
///   - per blimp, the ground truth core::RigidBodyState (p_W_m, v_W_mps,
///     q_WB with w >= 0, w_B_radps, actual rotor thrust_N);
///   - per step, the contacts that began during it (ContactEvent).
/// State: Bullet's bodies, each blimp's rotor thrust state, the step count.
/// Parameters: WorldParams (fixed step, contact tuning) and each blimp's
/// true core::VehicleParams.
///
/// One step of length dt (Step()):
///   1. for each blimp, in the order added: read Bullet's state into a
///      RigidBodyState, take AppliedThrust(x, u_cmd) and Wrench(x, applied,
///      wind); apply force_W through the COM and the torque about the COM
///      rotated B -> W, plus the gyroscopic term -w x J w (Bullet's own
///      gyroscopic handling is switched off so the dynamics are core's);
///      advance the thrust state with core's first-order lag exactly as
///      VehicleModel::EulerStep does;
///   2. stepSimulation(dt, 0): one fixed step, no substeps, no interpolation
///      (Bullet integrates semi-implicitly: v += dt F/m, then p += dt v); a
///      blimp whose box is 0.05 m clear of a floor or ceiling plane, with
///      no point left from it, skips that pair's narrowphase (it would find
///      nothing: only the cost changes);
///   3. scan the dispatcher's manifolds and report contacts that began.
/// Time is counted in steps (time_ns = steps * step_ns, exact).
///
/// Added mass (params.added_mass.enabled): Bullet has one scalar
/// translational mass. The world gives Bullet the body mass m and applies
/// F' = m R diag(1/(m + m_a)) R^T F, so between contacts the acceleration is
/// exactly core's Derivative. Contact impulses see only m (added mass is
/// not part of collisions yet).
///
/// Collision shape: a compound of the vehicle's two parts (VehiclePart),
/// in the body frame whose origin is the COM; neither changes the mass,
/// inertia or COM Bullet is given (those are core's):
///   child 0, the balloon: an oblate ellipsoid with the balloon's semi-axes
///     (a one-sphere btMultiSphereShape with local scaling), centred at the
///     centre of lift L_b above the COM on z_B. Bullet's scaled-sphere
///     support point is exact along the body axes and approximate in
///     between (it maps the sphere's support, not the ellipsoid's);
///   child 1, the gondola: the Crazyflie with its prop guards, a cylinder
///     about z_B (core::GondolaShape: radius, half height, centre height
///     above the COM).
///
/// Restitution and friction, per part: each blimp part carries its
/// Material (BlimpInit::material, the balloon; BlimpInit::gondola_material),
/// each obstacle one. A contact point's restitution is the product of its
/// two parts' restitutions, likewise friction (Bullet's rule, see
/// obstacles.h), set on every manifold point just before the solver runs.
/// Contacts are processed only when
/// touching (contact processing threshold 0) and penetration is resolved by
/// split impulse only (threshold 0), so the restitution is the set one and
/// contacts neither brake early nor add energy. Bullet applies no
/// restitution below restitution_threshold_mps of closing speed.
///
/// Determinism: the same sequence of calls gives bit-identical results
/// (bodies are stepped in the order added; no clock, no randomness).
/// Errors: every entry point returns a core::Status rejection (unknown id,
/// non-finite or invalid input) and leaves the world unchanged; the
/// constructor throws std::invalid_argument for invalid WorldParams.
/// Not thread-safe; one World per thread.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <vector>

#include "sblimp/core/params.h"
#include "sblimp/core/rigid_body_model.h"
#include "sblimp/core/status.h"
#include "sblimp/physics/obstacles.h"

namespace sblimp::physics {

using BlimpId = std::uint32_t;
using ObstacleId = std::uint32_t;

struct WorldParams {
  std::int64_t step_ns = 1'000'000;  ///< [ns] fixed physics step, > 0 (1 ms: 1 kHz)
  int solver_iterations = 10;        ///< Bullet's sequential-impulse iterations, 1..1000
  /// [m/s] closing speed below which Bullet applies no restitution (its
  /// default 0.2 would keep a 0.2 m/s blimp from bouncing). >= 0.
  double restitution_threshold_mps = 0.02;
  /// [m] a contact that began ends once every point of the pair is farther
  /// apart than this (hysteresis, so a resting contact is one event). >= 0.
  double contact_release_m = 1e-3;
  /// [m] Bullet's collision margin on the balloon shape, > 0, below the
  /// smallest semi-axis.
  double balloon_margin_m = 0.01;
  /// [m] Bullet's collision margin on the gondola's cylinder, > 0, below
  /// its radius and half height. Bullet keeps it inside the cylinder (the
  /// outer surface stays at the given size, edges rounded by the margin),
  /// so it is small: a rounded edge of 2 mm on a 35 mm tall Crazyflie.
  double gondola_margin_m = 0.002;
  core::Status Validate() const;
};

/// Initial pose and velocity of a blimp (rotor thrusts start at zero).
struct BlimpInit {
  Eigen::Vector3d p_W_m = Eigen::Vector3d::Zero();      ///< [m] COM
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v_W_mps = Eigen::Vector3d::Zero();    ///< [m/s] COM velocity
  Eigen::Vector3d w_B_radps = Eigen::Vector3d::Zero();  ///< [rad/s] body rates
  Material material{0.8, 0.3};  ///< the balloon (Mylar): restitution, friction
  /// The gondola's prop guards (moulded plastic): restitution, friction.
  /// An estimate, not a measurement: a stiff plastic part dropped on a hard
  /// floor rebounds at about half its speed; plastic on wood or concrete
  /// slides at mu of about 0.4.
  Material gondola_material{0.5, 0.4};
};

/// Which part of a vehicle a contact touched (kNone: the body is an obstacle).
enum class VehiclePart : std::uint8_t { kNone, kBalloon, kGondola };

/// One body of a contact.
struct BodyRef {
  enum class Kind : std::uint8_t { kBlimp, kObstacle };
  Kind kind = Kind::kBlimp;
  std::uint32_t id = 0;  ///< BlimpId or ObstacleId
};

/// A contact between two bodies that began during the last step. A pair's
/// contact begins when a point of it touches (distance <= 0, which is when
/// the solver acts on it) and ends when every point is farther apart than
/// WorldParams::contact_release_m, so a resting contact is one event and a
/// bounce followed by a later touch is two.
struct ContactEvent {
  /// The step it began in: World::steps() before that Step() call (the
  /// world's time is (step + 1) * step_ns right after it).
  std::int64_t step = 0;
  /// a is the blimp of a blimp-obstacle pair, and the blimp added first of
  /// a blimp-blimp pair.
  BodyRef a, b;
  /// The part of a and of b at the deepest touching point of the step the
  /// contact began in (kNone for an obstacle). A contact is per pair of
  /// bodies, so one that touches both parts (a blimp lying on its side
  /// across a floor) is one event, named for the part pressed in deepest;
  /// a later touch of the other part after the pair has let go is a new
  /// event with its own part.
  VehiclePart part_a = VehiclePart::kNone, part_b = VehiclePart::kNone;
  Eigen::Vector3d point_W_m = Eigen::Vector3d::Zero();  ///< [m] mean of the touching points
  Eigen::Vector3d normal_W = Eigen::Vector3d::UnitZ();  ///< unit, from b toward a
  /// [m/s] speed at which the points approached along the normal, before
  /// the step (> 0 when closing).
  double closing_speed_mps = 0;
  /// [m/s] speed at which they separate along the normal right after the
  /// solver (closing_speed * e for an ideal bounce; < 0 if still closing).
  double separating_speed_mps = 0;
  double impulse_Ns = 0;  ///< [N s] total normal impulse of the step
};

/// Two bodies whose collision shapes touch or interpenetrate now.
struct Overlap {
  /// a is the blimp of a blimp-obstacle pair, and the blimp added first of
  /// a blimp-blimp pair.
  BodyRef a, b;
  /// The parts at the deepest point (as in ContactEvent).
  VehiclePart part_a = VehiclePart::kNone, part_b = VehiclePart::kNone;
  double depth_m = 0;  ///< [m] >= 0, Bullet's deepest penetration of the pair
};

class World {
 public:
  /// Throws std::invalid_argument naming the bad field.
  explicit World(const WorldParams& params = WorldParams{});
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;
  /// A moved-from World may only be destroyed or assigned to.
  World(World&&) noexcept;
  World& operator=(World&&) noexcept;

  // ------------------------------------------------------------ setup ---
  /// Adds a blimp with its true parameters. Rejects a duplicate id
  /// ("id"), invalid parameters ("true_params": core::Validate names the
  /// field), a balloon or gondola smaller than its margin
  /// ("true_params.balloon", "true_params.gondola"), a bad material
  /// ("material.*" for the balloon's, "gondola_material.*") and a
  /// non-finite or degenerate initial state ("init.*").
  core::Status AddBlimp(BlimpId id, const core::VehicleParams& true_params,
                        const BlimpInit& init);
  core::Status AddPlane(const PlaneSpec& spec, ObstacleId* id = nullptr);
  /// Floor at height z_m (normal +z), ceiling at z_m (normal -z).
  core::Status AddFloor(double z_m, const Material& material, ObstacleId* id = nullptr);
  core::Status AddCeiling(double z_m, const Material& material, ObstacleId* id = nullptr);
  core::Status AddBox(const BoxSpec& spec, ObstacleId* id = nullptr);
  core::Status AddCylinder(const CylinderSpec& spec, ObstacleId* id = nullptr);
  core::Status AddWindowFrame(const WindowFrameSpec& spec, ObstacleId* id = nullptr);

  // ----------------------------------------------------------- inputs ---
  /// Commanded thrust per rotor (N); rejects an unknown id or non-finite
  /// values (the previous command stays).
  core::Status SetRotorCommand(BlimpId id, const Eigen::Vector4d& thrust_N);
  /// Changes a blimp's true net buoyancy f_b (N), e.g. a helium leak;
  /// rejects an unknown id or a value core::Validate refuses.
  core::Status SetTrueBuoyancy(BlimpId id, double f_b_N);
  /// Constant wind (m/s, W); rejects non-finite values.
  core::Status SetWind(const Eigen::Vector3d& wind_W_mps);

  // ------------------------------------------------------------- step ---
  /// Advances one fixed step. Contacts that began in it are appended to
  /// *contacts (when not null). Rejects (without stepping) if a blimp's
  /// state became non-finite ("state.*", which a sane setup never does).
  core::Status Step(std::vector<ContactEvent>* contacts = nullptr);
  /// Advances n >= 0 steps; stops at the first rejection.
  core::Status StepN(std::int64_t n, std::vector<ContactEvent>* contacts = nullptr);

  /// Bullet's collision detection on the present poses, without stepping:
  /// every pair of bodies whose shapes touch or interpenetrate (distance
  /// <= 0, where a contact begins), in body order. Checks a start with the
  /// very shapes the world flies (sblimp-sim's swarm check).
  std::vector<Overlap> Overlaps();

  // ---------------------------------------------------------- outputs ---
  /// Ground truth of a blimp; rejects an unknown id.
  core::Status GetState(BlimpId id, core::RigidBodyState* out) const;
  /// The model a blimp is simulated with (nullptr for an unknown id).
  const core::VehicleModel* Model(BlimpId id) const;
  std::vector<BlimpId> BlimpIds() const;  ///< in the order added
  std::size_t NumObstacles() const;
  std::int64_t steps() const;
  std::int64_t time_ns() const;
  double dt_s() const;
  const WorldParams& params() const;
  const Eigen::Vector3d& wind_W_mps() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sblimp::physics
