#include "sblimp/physics/world.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>

#include "bullet.h"
#include "sblimp/core/motors.h"

namespace sblimp::physics {

using core::Status;

namespace {

btVector3 ToBt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }
Eigen::Vector3d ToEigen(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }
btQuaternion ToBt(const Eigen::Quaterniond& q) {
  const Eigen::Quaterniond n = q.normalized();
  return btQuaternion(n.x(), n.y(), n.z(), n.w());
}
btTransform ToBt(const Pose& pose) { return btTransform(ToBt(pose.q_WO), ToBt(pose.p_W_m)); }

constexpr int kKindBlimp = 0;
constexpr int kKindObstacle = 1;

// A body's code: kind in the top bit, index below, so blimps sort first.
std::uint32_t CodeOf(const btCollisionObject* o) {
  return (static_cast<std::uint32_t>(o->getUserIndex2()) << 31) |
         static_cast<std::uint32_t>(o->getUserIndex());
}

// The child index of each part in a blimp's compound shape.
constexpr int kChildBalloon = 0;
constexpr int kChildGondola = 1;

VehiclePart PartOf(const btCollisionObject* o, int child_index) {
  if (o->getUserIndex2() != kKindBlimp) return VehiclePart::kNone;
  return child_index == kChildGondola ? VehiclePart::kGondola : VehiclePart::kBalloon;
}

// Bullet's clamp on a combined friction (btManifoldResult's MAX_FRICTION).
constexpr double kMaxCombinedFriction = 10.0;

// A dynamics world that gives every contact point the materials of the two
// parts it joins, just before the solver reads them. Bullet's own way is
// its contact-added callback (gContactAddedCallback with
// CF_CUSTOM_MATERIAL_CALLBACK), a process-wide function pointer that every
// World would set; this keeps the rule inside the world that owns the
// bodies, with no global, and gives the same numbers: Bullet multiplies the
// bodies' restitutions and frictions, here the parts'. A blimp's parts'
// materials hang on its child shapes (user pointer, a Material owned by
// the blimp); a body whose shape carries none (an obstacle, or a child of
// an obstacle's compound) uses its own restitution and friction.
class MaterialWorld final : public btDiscreteDynamicsWorld {
 public:
  using btDiscreteDynamicsWorld::btDiscreteDynamicsWorld;

  void solveConstraints(btContactSolverInfo& info) override {
    const int n = m_dispatcher1->getNumManifolds();
    for (int i = 0; i < n; ++i) {
      btPersistentManifold* m = m_dispatcher1->getManifoldByIndexInternal(i);
      if (m->getNumContacts() == 0) continue;  // most: a blimp near a floor's plane
      const btCollisionObject* o0 = m->getBody0();
      const btCollisionObject* o1 = m->getBody1();
      // Only a blimp's parts differ from its body's material.
      if (o0->getUserIndex2() != kKindBlimp && o1->getUserIndex2() != kKindBlimp) continue;
      for (int j = 0; j < m->getNumContacts(); ++j) {
        btManifoldPoint& pt = m->getContactPoint(j);
        const Material a = MaterialOf(o0, pt.m_index0);
        const Material b = MaterialOf(o1, pt.m_index1);
        pt.m_combinedRestitution = a.restitution * b.restitution;
        pt.m_combinedFriction = std::min(a.friction * b.friction, kMaxCombinedFriction);
      }
    }
    btDiscreteDynamicsWorld::solveConstraints(info);
  }

 private:
  static Material MaterialOf(const btCollisionObject* o, int child_index) {
    const btCollisionShape* shape = o->getCollisionShape();
    if (shape->isCompound() && child_index >= 0) {
      const auto* compound = static_cast<const btCompoundShape*>(shape);
      if (child_index < compound->getNumChildShapes())
        if (const void* part = compound->getChildShape(child_index)->getUserPointer())
          return *static_cast<const Material*>(part);
    }
    return Material{o->getRestitution(), o->getFriction()};
  }
};

// [m] how far a blimp's broadphase box (already grown by Bullet's contact
// breaking threshold, 0.02 m) must be clear of a plane for the pair's
// narrowphase to be skipped: well beyond any distance at which Bullet keeps
// a point (the manifold's breaking threshold is at most 0.02 m).
constexpr double kPlaneSkipClearance_m = 0.05;

// A dispatcher that skips the narrowphase of a blimp and an infinite plane
// (a floor, a ceiling) while the blimp is clearly away from it and their
// manifolds hold no point. Every blimp pairs with every plane in every step
// (a plane's box is infinite), and each of the blimp's parts then tests
// the plane; away from it that test finds nothing and changes nothing (no
// point to add, none to refresh, a plane's box always overlaps so no child
// algorithm is freed), so skipping it changes no result, only the cost.
class BlimpDispatcher final : public btCollisionDispatcher {
 public:
  explicit BlimpDispatcher(btCollisionConfiguration* config) : btCollisionDispatcher(config) {
    setNearCallback(&NearCallback);
  }

 private:
  static void NearCallback(btBroadphasePair& pair, btCollisionDispatcher& dispatcher,
                           const btDispatcherInfo& info) {
    auto& self = static_cast<BlimpDispatcher&>(dispatcher);
    if (pair.m_algorithm != nullptr && self.FarFromPlane(pair)) return;
    btCollisionDispatcher::defaultNearCallback(pair, dispatcher, info);
  }

  bool FarFromPlane(const btBroadphasePair& pair) {
    const auto* o0 = static_cast<const btCollisionObject*>(pair.m_pProxy0->m_clientObject);
    const auto* o1 = static_cast<const btCollisionObject*>(pair.m_pProxy1->m_clientObject);
    const bool plane0 = o0->getCollisionShape()->getShapeType() == STATIC_PLANE_PROXYTYPE;
    const bool plane1 = o1->getCollisionShape()->getShapeType() == STATIC_PLANE_PROXYTYPE;
    if (plane0 == plane1) return false;
    const btCollisionObject* plane = plane0 ? o0 : o1;
    const btBroadphaseProxy* blimp = plane0 ? pair.m_pProxy1 : pair.m_pProxy0;
    if ((plane0 ? o1 : o0)->getUserIndex2() != kKindBlimp) return false;
    const auto* shape = static_cast<const btStaticPlaneShape*>(plane->getCollisionShape());
    const btTransform& T = plane->getWorldTransform();
    const btVector3 n_W = T.getBasis() * shape->getPlaneNormal();
    const btScalar c_W = shape->getPlaneConstant() + n_W.dot(T.getOrigin());
    // The box's lowest point along the normal.
    const btVector3 centre = 0.5 * (blimp->m_aabbMax + blimp->m_aabbMin);
    const btVector3 half = 0.5 * (blimp->m_aabbMax - blimp->m_aabbMin);
    const btScalar lowest = n_W.dot(centre) - n_W.absolute().dot(half) - c_W;
    if (lowest <= kPlaneSkipClearance_m) return false;
    scratch_.resize(0);
    pair.m_algorithm->getAllContactManifolds(scratch_);
    for (int i = 0; i < scratch_.size(); ++i)
      if (scratch_[i]->getNumContacts() > 0) return false;
    return true;
  }

  btManifoldArray scratch_;  // reused: no allocation per pair and step
};

void ConfigureContacts(btRigidBody* body, const Material& m) {
  body->setRestitution(m.restitution);
  body->setFriction(m.friction);
  body->setRollingFriction(0);
  body->setSpinningFriction(0);
  // Only touching points become constraints: a predicted contact would be
  // braked before it touches, and the blimp would not bounce.
  body->setContactProcessingThreshold(0);
}

}  // namespace

Status WorldParams::Validate() const {
  if (step_ns <= 0) return Status::Reject("step_ns", "must be > 0");
  if (solver_iterations < 1 || solver_iterations > 1000)
    return Status::Reject("solver_iterations", "must be in [1, 1000]");
  if (!std::isfinite(restitution_threshold_mps) || restitution_threshold_mps < 0)
    return Status::Reject("restitution_threshold_mps", "must be finite and >= 0");
  if (!std::isfinite(contact_release_m) || contact_release_m < 0)
    return Status::Reject("contact_release_m", "must be finite and >= 0");
  if (!std::isfinite(balloon_margin_m) || balloon_margin_m <= 0)
    return Status::Reject("balloon_margin_m", "must be finite and > 0");
  if (!std::isfinite(gondola_margin_m) || gondola_margin_m <= 0)
    return Status::Reject("gondola_margin_m", "must be finite and > 0");
  return Status::Ok();
}

struct World::Impl {
  struct Blimp {
    Blimp(BlimpId i, const core::VehicleParams& p) : id(i), model(p) {}
    BlimpId id;
    core::VehicleModel model;
    std::unique_ptr<btMultiSphereShape> ellipsoid;
    std::unique_ptr<btCylinderShapeZ> gondola;
    std::unique_ptr<btCompoundShape> shape;
    // Each part's material, reached from its child shape's user pointer.
    Material balloon_material, gondola_material;
    std::unique_ptr<btRigidBody> body;
    Eigen::Vector4d u_cmd_N = Eigen::Vector4d::Zero();
    Eigen::Vector4d thrust_N = Eigen::Vector4d::Zero();
    // Per-step scratch: the wrench to apply and the pre-step motion.
    btVector3 force_W, torque_W;
    btVector3 com_pre_W, v_pre_W, w_pre_W;
  };
  struct Obstacle {
    std::vector<std::unique_ptr<btCollisionShape>> shapes;  // children first
    std::unique_ptr<btRigidBody> body;
  };
  // One pair's touching points of this step (a compound pair may have
  // several manifolds).
  struct PairAccum {
    std::uint64_t key;
    const btCollisionObject* a;  // lower code
    const btCollisionObject* b;
    bool touching, near;
    btVector3 point_sum, normal_sum;  // normal from b toward a
    int points;
    double impulse_Ns;
    double deepest_m;  // the smallest distance of a touching point
    VehiclePart part_a, part_b;  // the parts at that point
  };

  WorldParams params;
  double dt_s;
  std::int64_t steps = 0;
  core::Environment env;

  // Declaration order is destruction order reversed: the world goes first.
  std::unique_ptr<btDefaultCollisionConfiguration> config;
  std::unique_ptr<BlimpDispatcher> dispatcher;
  std::unique_ptr<btDbvtBroadphase> broadphase;
  std::unique_ptr<btSequentialImpulseConstraintSolver> solver;
  std::unique_ptr<MaterialWorld> world;

  std::vector<std::unique_ptr<Blimp>> blimps;  // stepped in this order
  std::map<BlimpId, std::size_t> index_of;
  std::vector<std::unique_ptr<Obstacle>> obstacles;

  std::vector<PairAccum> pairs;             // scratch, reused every step
  std::vector<std::uint64_t> active, next;  // sorted pair keys in contact

  explicit Impl(const WorldParams& p) : params(p), dt_s(static_cast<double>(p.step_ns) * 1e-9) {
    config = std::make_unique<btDefaultCollisionConfiguration>();
    dispatcher = std::make_unique<BlimpDispatcher>(config.get());
    broadphase = std::make_unique<btDbvtBroadphase>();
    solver = std::make_unique<btSequentialImpulseConstraintSolver>();
    world = std::make_unique<MaterialWorld>(dispatcher.get(), broadphase.get(), solver.get(),
                                            config.get());
    world->setGravity(btVector3(0, 0, 0));  // gravity is in core's Wrench
    btContactSolverInfo& info = world->getSolverInfo();
    info.m_numIterations = p.solver_iterations;
    info.m_splitImpulse = 1;
    // Resolve every penetration by split impulse (position only), never by
    // a velocity bias: the bounce is then exactly e times the approach.
    info.m_splitImpulsePenetrationThreshold = 0;
    info.m_restitutionVelocityThreshold = p.restitution_threshold_mps;
  }

  ~Impl() {
    for (auto& b : blimps) world->removeRigidBody(b->body.get());
    for (auto& o : obstacles) world->removeRigidBody(o->body.get());
  }

  static core::RigidBodyState ReadState(const Blimp& b) {
    core::RigidBodyState x;
    const btTransform& T = b.body->getCenterOfMassTransform();
    x.p_W_m = ToEigen(T.getOrigin());
    const btQuaternion q = T.getRotation();
    x.q_WB = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z());
    if (x.q_WB.w() < 0) x.q_WB.coeffs() = -x.q_WB.coeffs();
    x.v_W_mps = ToEigen(b.body->getLinearVelocity());
    x.w_B_radps = x.q_WB.toRotationMatrix().transpose() * ToEigen(b.body->getAngularVelocity());
    x.thrust_N = b.thrust_N;
    return x;
  }

  Status AddObstacle(std::unique_ptr<Obstacle> o, btCollisionShape* shape, const btTransform& T,
                     const Material& m, ObstacleId* id) {
    btRigidBody::btRigidBodyConstructionInfo ci(0, nullptr, shape, btVector3(0, 0, 0));
    ci.m_startWorldTransform = T;
    o->body = std::make_unique<btRigidBody>(ci);
    ConfigureContacts(o->body.get(), m);
    const auto index = static_cast<ObstacleId>(obstacles.size());
    o->body->setUserIndex(static_cast<int>(index));
    o->body->setUserIndex2(kKindObstacle);
    world->addRigidBody(o->body.get());
    obstacles.push_back(std::move(o));
    if (id) *id = index;
    return Status::Ok();
  }

  BodyRef RefOf(const btCollisionObject* o) const {
    BodyRef r;
    const auto index = static_cast<std::size_t>(o->getUserIndex());
    if (o->getUserIndex2() == kKindBlimp) {
      r.kind = BodyRef::Kind::kBlimp;
      r.id = blimps[index]->id;
    } else {
      r.kind = BodyRef::Kind::kObstacle;
      r.id = static_cast<std::uint32_t>(index);
    }
    return r;
  }

  // Velocity of a body's material point at p_W: before the step (pre) or
  // after the solver (post); obstacles are static.
  btVector3 PointVelocity(const btCollisionObject* o, const btVector3& p_W, bool pre) const {
    if (o->getUserIndex2() != kKindBlimp) return btVector3(0, 0, 0);
    const Blimp& b = *blimps[static_cast<std::size_t>(o->getUserIndex())];
    const btVector3 r = p_W - b.com_pre_W;
    if (pre) return b.v_pre_W + b.w_pre_W.cross(r);
    return b.body->getLinearVelocity() + b.body->getAngularVelocity().cross(r);
  }

  void ScanContacts(std::vector<ContactEvent>* out) {
    pairs.clear();
    const int n = dispatcher->getNumManifolds();
    for (int i = 0; i < n; ++i) {
      const btPersistentManifold* m = dispatcher->getManifoldByIndexInternal(i);
      const btCollisionObject* o0 = m->getBody0();
      const btCollisionObject* o1 = m->getBody1();
      const std::uint32_t c0 = CodeOf(o0), c1 = CodeOf(o1);
      const bool swap = c1 < c0;
      PairAccum acc{};
      acc.a = swap ? o1 : o0;
      acc.b = swap ? o0 : o1;
      acc.key = (static_cast<std::uint64_t>(std::min(c0, c1)) << 32) | std::max(c0, c1);
      acc.point_sum = acc.normal_sum = btVector3(0, 0, 0);
      acc.deepest_m = 0;
      acc.part_a = acc.part_b = VehiclePart::kNone;
      // m_normalWorldOnB points from body1 toward body0.
      const double sign = swap ? -1.0 : 1.0;
      for (int j = 0; j < m->getNumContacts(); ++j) {
        const btManifoldPoint& pt = m->getContactPoint(j);
        const double d = pt.getDistance();
        if (d <= params.contact_release_m) acc.near = true;
        if (d > 0) continue;  // not processed by the solver (threshold 0)
        if (!acc.touching || d < acc.deepest_m) {
          // m_index0/1: the child of body0/body1's compound the point is on.
          const VehiclePart p0 = PartOf(o0, pt.m_index0), p1 = PartOf(o1, pt.m_index1);
          acc.deepest_m = d;
          acc.part_a = swap ? p1 : p0;
          acc.part_b = swap ? p0 : p1;
        }
        acc.touching = true;
        acc.point_sum += 0.5 * (pt.getPositionWorldOnA() + pt.getPositionWorldOnB());
        acc.normal_sum += sign * pt.m_normalWorldOnB;
        acc.impulse_Ns += pt.getAppliedImpulse();
        ++acc.points;
      }
      if (acc.near) pairs.push_back(acc);
    }
    // Merge a pair's manifolds; the order is Bullet's (deterministic), kept
    // by the stable sort so sums are bit-reproducible.
    std::stable_sort(pairs.begin(), pairs.end(),
                     [](const PairAccum& x, const PairAccum& y) { return x.key < y.key; });
    next.clear();
    for (std::size_t i = 0; i < pairs.size();) {
      PairAccum sum = pairs[i];
      std::size_t j = i + 1;
      for (; j < pairs.size() && pairs[j].key == sum.key; ++j) {
        // The deepest touching point names the parts; a tie keeps the
        // earlier manifold (Bullet's order), so the choice is reproducible.
        if (pairs[j].touching && (!sum.touching || pairs[j].deepest_m < sum.deepest_m)) {
          sum.deepest_m = pairs[j].deepest_m;
          sum.part_a = pairs[j].part_a;
          sum.part_b = pairs[j].part_b;
        }
        sum.touching = sum.touching || pairs[j].touching;
        sum.point_sum += pairs[j].point_sum;
        sum.normal_sum += pairs[j].normal_sum;
        sum.impulse_Ns += pairs[j].impulse_Ns;
        sum.points += pairs[j].points;
      }
      i = j;
      const bool was_active = std::binary_search(active.begin(), active.end(), sum.key);
      // Hysteresis: a contact begins when touching, ends when no longer near.
      if (!(was_active || sum.touching)) continue;
      next.push_back(sum.key);
      if (was_active || out == nullptr) continue;
      ContactEvent e;
      e.step = steps;
      e.a = RefOf(sum.a);
      e.b = RefOf(sum.b);
      e.part_a = sum.part_a;
      e.part_b = sum.part_b;
      const btVector3 p = sum.point_sum / static_cast<double>(sum.points);
      btVector3 nrm = sum.normal_sum;
      if (nrm.length2() > 0) nrm.normalize();
      e.point_W_m = ToEigen(p);
      e.normal_W = ToEigen(nrm);
      e.closing_speed_mps = -(PointVelocity(sum.a, p, true) - PointVelocity(sum.b, p, true)).dot(nrm);
      e.separating_speed_mps =
          (PointVelocity(sum.a, p, false) - PointVelocity(sum.b, p, false)).dot(nrm);
      e.impulse_Ns = sum.impulse_Ns;
      out->push_back(e);
    }
    std::swap(active, next);  // `next` was built in key order: sorted
  }
};

World::World(const WorldParams& params) {
  const Status s = params.Validate();
  if (!s)
    throw std::invalid_argument(std::string("invalid world parameters: ") + s.field() + ": " +
                                s.reason());
  impl_ = std::make_unique<Impl>(params);
}
World::~World() = default;
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;

Status World::AddBlimp(BlimpId id, const core::VehicleParams& true_params, const BlimpInit& init) {
  Impl& w = *impl_;
  if (w.index_of.count(id)) return Status::Reject("id", "a blimp with this id exists");
  if (!core::Validate(true_params).empty())
    return Status::Reject("true_params", "invalid (core::Validate names the field)");
  SBLIMP_REQUIRE_FINITE(init.p_W_m, "init.p_W_m");
  SBLIMP_REQUIRE_FINITE(init.q_WB.coeffs(), "init.q_WB");
  if (init.q_WB.squaredNorm() < 1e-12) return Status::Reject("init.q_WB", "zero norm");
  SBLIMP_REQUIRE_FINITE(init.v_W_mps, "init.v_W_mps");
  SBLIMP_REQUIRE_FINITE(init.w_B_radps, "init.w_B_radps");
  {
    const Status s = init.material.Validate();
    if (!s) return s;
  }
  if (const Status s = init.gondola_material.Validate("gondola_material.restitution",
                                                             "gondola_material.friction");
      !s)
    return s;
  const auto& bal = true_params.balloon;
  if (!(w.params.balloon_margin_m <
        std::min({bal.semi_axis_x_m, bal.semi_axis_y_m, bal.semi_axis_z_m})))
    return Status::Reject("true_params.balloon", "semi-axes must exceed balloon_margin_m");
  const auto& gon = true_params.gondola;
  if (!(w.params.gondola_margin_m < std::min(gon.radius_m, gon.half_height_m)))
    return Status::Reject("true_params.gondola",
                          "radius and half height must exceed gondola_margin_m");

  auto b = std::make_unique<Impl::Blimp>(id, true_params);
  // The ellipsoid: a unit sphere scaled to the semi-axes, centred at the
  // centre of lift; the compound's origin (the body's) is the COM.
  const btVector3 centre(0, 0, 0);
  const btScalar radius = 1.0;
  b->ellipsoid = std::make_unique<btMultiSphereShape>(&centre, &radius, 1);
  b->ellipsoid->setLocalScaling(btVector3(bal.semi_axis_x_m, bal.semi_axis_y_m, bal.semi_axis_z_m));
  b->ellipsoid->setMargin(w.params.balloon_margin_m);
  // The gondola: a cylinder about z_B, centred center_z_m above the COM.
  // btCylinderShape keeps its margin inside the given size. (Bullet finds
  // a non-polyhedral shape's points on a plane one per step, so a cylinder
  // landing exactly flat first touches one rim point and tips a little; a
  // polygonal prism gets several points at once, but the solver's ten
  // iterations share the impulse among them unevenly and it bounced 3-4 %
  // above the set restitution. The cylinder's one point bounces at exactly
  // e.)
  b->gondola = std::make_unique<btCylinderShapeZ>(
      btVector3(gon.radius_m, gon.radius_m, gon.half_height_m));
  b->gondola->setMargin(w.params.gondola_margin_m);
  b->balloon_material = init.material;
  b->gondola_material = init.gondola_material;
  b->ellipsoid->setUserPointer(&b->balloon_material);
  b->gondola->setUserPointer(&b->gondola_material);
  // Children in kChildBalloon, kChildGondola order: a contact point's child
  // index names its part.
  b->shape = std::make_unique<btCompoundShape>(false, 2);
  b->shape->addChildShape(btTransform(btQuaternion::getIdentity(),
                                      btVector3(0, 0, true_params.body.L_b_m)),
                          b->ellipsoid.get());
  b->shape->addChildShape(btTransform(btQuaternion::getIdentity(),
                                      btVector3(0, 0, gon.center_z_m)),
                          b->gondola.get());

  const Eigen::Vector3d& J = b->model.inertia_B_kgm2();
  btRigidBody::btRigidBodyConstructionInfo ci(true_params.body.mass_kg, nullptr, b->shape.get(),
                                              ToBt(J));
  ci.m_startWorldTransform = btTransform(ToBt(init.q_WB), ToBt(init.p_W_m));
  ci.m_linearDamping = 0;  // drag is core's
  ci.m_angularDamping = 0;
  ci.m_additionalDamping = false;
  b->body = std::make_unique<btRigidBody>(ci);
  // The body's own material is the balloon's (Bullet's default rule for
  // anything that asks the body); MaterialWorld sets each point's per part.
  ConfigureContacts(b->body.get(), init.material);
  // Core's Euler dynamics carry the gyroscopic term explicitly (applied as
  // a torque each step); Bullet's implicit one would differ.
  b->body->setFlags((b->body->getFlags() & ~(BT_ENABLE_GYROSCOPIC_FORCE_EXPLICIT |
                                             BT_ENABLE_GYROSCOPIC_FORCE_IMPLICIT_WORLD |
                                             BT_ENABLE_GYROSCOPIC_FORCE_IMPLICIT_BODY)) |
                    BT_DISABLE_WORLD_GRAVITY);
  b->body->setActivationState(DISABLE_DEACTIVATION);  // buoyant bodies must not sleep
  b->body->setLinearVelocity(ToBt(init.v_W_mps));
  b->body->setAngularVelocity(ToBt(init.q_WB.normalized() * init.w_B_radps));
  const std::size_t index = w.blimps.size();
  b->body->setUserIndex(static_cast<int>(index));
  b->body->setUserIndex2(kKindBlimp);
  w.world->addRigidBody(b->body.get());
  w.blimps.push_back(std::move(b));
  w.index_of.emplace(id, index);
  return Status::Ok();
}

Status World::AddPlane(const PlaneSpec& spec, ObstacleId* id) {
  const Status s = spec.Validate();
  if (!s) return s;
  auto o = std::make_unique<Impl::Obstacle>();
  const Eigen::Vector3d n = spec.normal_W.normalized();
  // n . x = offset with n normalized: scale the offset with the normal.
  const double offset_m = spec.offset_m / spec.normal_W.norm();
  o->shapes.push_back(std::make_unique<btStaticPlaneShape>(ToBt(n), offset_m));
  btCollisionShape* shape = o->shapes.back().get();
  return impl_->AddObstacle(std::move(o), shape, btTransform::getIdentity(), spec.material, id);
}

Status World::AddFloor(double z_m, const Material& material, ObstacleId* id) {
  PlaneSpec p;
  p.normal_W = Eigen::Vector3d::UnitZ();
  p.offset_m = z_m;
  p.material = material;
  return AddPlane(p, id);
}

Status World::AddCeiling(double z_m, const Material& material, ObstacleId* id) {
  PlaneSpec p;
  p.normal_W = -Eigen::Vector3d::UnitZ();
  p.offset_m = -z_m;
  p.material = material;
  return AddPlane(p, id);
}

Status World::AddBox(const BoxSpec& spec, ObstacleId* id) {
  const Status s = spec.Validate();
  if (!s) return s;
  auto o = std::make_unique<Impl::Obstacle>();
  o->shapes.push_back(std::make_unique<btBoxShape>(ToBt(spec.half_extents_m)));
  btCollisionShape* shape = o->shapes.back().get();
  return impl_->AddObstacle(std::move(o), shape, ToBt(spec.pose), spec.material, id);
}

Status World::AddCylinder(const CylinderSpec& spec, ObstacleId* id) {
  const Status s = spec.Validate();
  if (!s) return s;
  auto o = std::make_unique<Impl::Obstacle>();
  o->shapes.push_back(std::make_unique<btCylinderShapeZ>(
      btVector3(spec.radius_m, spec.radius_m, spec.half_height_m)));
  btCollisionShape* shape = o->shapes.back().get();
  return impl_->AddObstacle(std::move(o), shape, ToBt(spec.pose), spec.material, id);
}

Status World::AddWindowFrame(const WindowFrameSpec& spec, ObstacleId* id) {
  const Status s = spec.Validate();
  if (!s) return s;
  auto o = std::make_unique<Impl::Obstacle>();
  const WindowFrameParts parts = SplitWindowFrame(spec);
  auto compound = std::make_unique<btCompoundShape>(false, 4);
  for (int i = 0; i < 4; ++i) {
    o->shapes.push_back(std::make_unique<btBoxShape>(ToBt(parts.half_extents_m[i])));
    compound->addChildShape(btTransform(btQuaternion::getIdentity(), ToBt(parts.center_O_m[i])),
                            o->shapes.back().get());
  }
  btCollisionShape* shape = compound.get();
  // A compound only references its children: any freeing order is safe
  // once the body has left the world.
  o->shapes.push_back(std::move(compound));
  return impl_->AddObstacle(std::move(o), shape, ToBt(spec.pose), spec.material, id);
}

Status World::SetRotorCommand(BlimpId id, const Eigen::Vector4d& thrust_N) {
  const auto it = impl_->index_of.find(id);
  if (it == impl_->index_of.end()) return Status::Reject("id", "unknown blimp");
  SBLIMP_REQUIRE_FINITE(thrust_N, "thrust_N");
  impl_->blimps[it->second]->u_cmd_N = thrust_N;
  return Status::Ok();
}

Status World::SetWind(const Eigen::Vector3d& wind_W_mps) {
  SBLIMP_REQUIRE_FINITE(wind_W_mps, "wind_W_mps");
  impl_->env.wind_W_mps = wind_W_mps;
  return Status::Ok();
}

Status World::Step(std::vector<ContactEvent>* contacts) {
  Impl& w = *impl_;
  const double dt = w.dt_s;
  // 1. Core's wrench for every blimp, computed before anything is applied so
  //    a rejection leaves the world untouched.
  for (auto& bp : w.blimps) {
    Impl::Blimp& b = *bp;
    const core::RigidBodyState x = Impl::ReadState(b);
    const Eigen::Vector4d applied = b.model.AppliedThrust(x, b.u_cmd_N);
    core::BodyWrench wr;
    const Status s = b.model.Wrench(x, applied, w.env, &wr);
    if (!s) return s;
    const Eigen::Matrix3d R_WB = x.q_WB.toRotationMatrix();
    Eigen::Vector3d F_W = wr.force_W_N;
    if (b.model.params().added_mass.enabled) {
      // Bullet divides by m; core by m I + R diag(m_a) R^T. Hand Bullet the
      // force that gives core's acceleration.
      const double m = b.model.params().body.mass_kg;
      const Eigen::Vector3d inv_mass_B =
          (Eigen::Vector3d::Constant(m) + b.model.added_mass_B_kg()).cwiseInverse();
      F_W = m * (R_WB * inv_mass_B.cwiseProduct(R_WB.transpose() * F_W));
    }
    const Eigen::Vector3d& J = b.model.inertia_B_kgm2();
    const Eigen::Vector3d tau_B = wr.torque_B_Nm - x.w_B_radps.cross(J.cwiseProduct(x.w_B_radps));
    b.force_W = ToBt(F_W);
    b.torque_W = ToBt(R_WB * tau_B);
  }
  // 2. Apply, advance the motor lag as core's EulerStep does, remember the
  //    pre-step motion for contact speeds.
  for (auto& bp : w.blimps) {
    Impl::Blimp& b = *bp;
    b.body->applyCentralForce(b.force_W);
    b.body->applyTorque(b.torque_W);
    b.thrust_N = core::EulerStepMotorLag_N(b.model.params().rotors, b.thrust_N, b.u_cmd_N, dt);
    b.com_pre_W = b.body->getCenterOfMassPosition();
    b.v_pre_W = b.body->getLinearVelocity();
    b.w_pre_W = b.body->getAngularVelocity();
  }
  // 3. One fixed Bullet step: no substeps, no interpolation.
  w.world->stepSimulation(dt, 0);
  // 4. Contacts that began in this step.
  w.ScanContacts(contacts);
  ++w.steps;
  return Status::Ok();
}

Status World::StepN(std::int64_t n, std::vector<ContactEvent>* contacts) {
  if (n < 0) return Status::Reject("n", "must be >= 0");
  for (std::int64_t i = 0; i < n; ++i) {
    const Status s = Step(contacts);
    if (!s) return s;
  }
  return Status::Ok();
}

std::vector<Overlap> World::Overlaps() {
  Impl& w = *impl_;
  w.world->performDiscreteCollisionDetection();
  std::map<std::uint64_t, Overlap> found;  // pair key (lower code first) -> overlap
  const int n = w.dispatcher->getNumManifolds();
  for (int i = 0; i < n; ++i) {
    const btPersistentManifold* m = w.dispatcher->getManifoldByIndexInternal(i);
    const btCollisionObject* o0 = m->getBody0();
    const btCollisionObject* o1 = m->getBody1();
    double deepest = 1.0;
    VehiclePart p0 = VehiclePart::kNone, p1 = VehiclePart::kNone;
    for (int j = 0; j < m->getNumContacts(); ++j) {
      const btManifoldPoint& pt = m->getContactPoint(j);
      if (pt.getDistance() >= deepest) continue;
      deepest = pt.getDistance();
      p0 = PartOf(o0, pt.m_index0);
      p1 = PartOf(o1, pt.m_index1);
    }
    if (deepest > 0) continue;
    const std::uint32_t c0 = CodeOf(o0), c1 = CodeOf(o1);
    const std::uint64_t key = (static_cast<std::uint64_t>(std::min(c0, c1)) << 32) | std::max(c0, c1);
    const bool first = found.count(key) == 0;
    Overlap& o = found[key];
    o.a = w.RefOf(c0 < c1 ? o0 : o1);
    o.b = w.RefOf(c0 < c1 ? o1 : o0);
    if (first || -deepest > o.depth_m) {
      o.part_a = c0 < c1 ? p0 : p1;
      o.part_b = c0 < c1 ? p1 : p0;
    }
    o.depth_m = std::max(o.depth_m, -deepest);
  }
  std::vector<Overlap> out;
  out.reserve(found.size());
  for (const auto& [key, o] : found) out.push_back(o);
  return out;
}

Status World::GetState(BlimpId id, core::RigidBodyState* out) const {
  const auto it = impl_->index_of.find(id);
  if (it == impl_->index_of.end()) return Status::Reject("id", "unknown blimp");
  if (out == nullptr) return Status::Reject("out", "null");
  *out = Impl::ReadState(*impl_->blimps[it->second]);
  return Status::Ok();
}

Status World::SetTrueBuoyancy(BlimpId id, double f_b_N) {
  const auto it = impl_->index_of.find(id);
  if (it == impl_->index_of.end()) return Status::Reject("id", "unknown blimp");
  Impl::Blimp& b = *impl_->blimps[it->second];
  core::VehicleParams p = b.model.params();
  p.buoyancy.f_b_N = f_b_N;
  if (!std::isfinite(f_b_N) || !core::Validate(p).empty())
    return Status::Reject("f_b_N", "not a valid buoyancy for this vehicle");
  b.model = core::VehicleModel(p);
  return Status::Ok();
}

const core::VehicleModel* World::Model(BlimpId id) const {
  const auto it = impl_->index_of.find(id);
  return it == impl_->index_of.end() ? nullptr : &impl_->blimps[it->second]->model;
}

std::vector<BlimpId> World::BlimpIds() const {
  std::vector<BlimpId> ids;
  ids.reserve(impl_->blimps.size());
  for (const auto& b : impl_->blimps) ids.push_back(b->id);
  return ids;
}

std::size_t World::NumObstacles() const { return impl_->obstacles.size(); }
std::int64_t World::steps() const { return impl_->steps; }
std::int64_t World::time_ns() const { return impl_->steps * impl_->params.step_ns; }
double World::dt_s() const { return impl_->dt_s; }
const WorldParams& World::params() const { return impl_->params; }
const Eigen::Vector3d& World::wind_W_mps() const { return impl_->env.wind_W_mps; }

}  // namespace sblimp::physics
