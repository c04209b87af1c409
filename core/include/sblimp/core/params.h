#pragma once
/// @file
/// Parameters of the SBlimp: one struct per concern, each field with its
/// unit in its name, its default (docs/model.md), and a range
/// declared once in a parameter table that validation, config loaders and
/// sweeps all read.
///
/// Two vehicles live here:
///  - PlanarParams: the paper's planar model (x-z plane, two rotors). Its
///    defaults are docs/model.md's "planar reproduction set", which reproduces
///    the paper's simulation study.
///  - VehicleParams: the 3-D vehicle (Crazyflie X frame with four tilted
///    rotors) that the Bullet world simulates and the agents fly. Its
///    defaults are docs/model.md's "3-D vehicle set".
///
/// Angles a user types are in degrees (`_deg`); the maths converts once
/// when an allocation or controller is built.

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

namespace sblimp::core {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDegToRad = kPi / 180.0;

// ---------------------------------------------------------------- planar ---

/// Mass, pitch inertia and the pendulum arm of the planar blimp.
struct PlanarBody {
  double mass_kg = 0.06;       ///< total mass without helium
  double L_b_m = 0.3;          ///< centre of lift above the centre of mass
  double J_theta_kgm2 = 0.01;  ///< pitch moment of inertia about the COM
  double gravity_mps2 = 9.81;  ///< gravitational acceleration
};

/// The balloon's lift, net of the helium's own weight, acting straight up.
struct Buoyancy {
  double f_b_N = 0.55;
};

/// First-order (low Reynolds number) air drag, as in the paper.
struct PlanarDrag {
  double x_Nspm = 0.01;   ///< d_x, horizontal
  double z_Nspm = 0.01;   ///< d_z, vertical
  double tau_Nms = 0.01;  ///< d_tau, rotational (pitch)
};

/// Per-rotor thrust limits. The planar model has no motor lag.
struct RotorLimits {
  double u_min_N = 0.0;
  double u_max_N = 0.15;
};

/// The planar rotor pair: rotor 1 at [a_x, a_z] tilted by -eta, rotor 2 at
/// [-a_x, a_z] tilted by +eta (both lean outward).
struct PlanarRotorGeometry {
  double eta_deg = 45.0;  ///< tilt from the body z axis, 0 < |eta| < 90
  double a_x_m = 0.0325;  ///< horizontal rotor offset from the COM
  double a_z_m = -0.01;   ///< vertical rotor offset (below the COM: < 0)
};

/// Velocity gain K_v as a force gain (docs/model.md slip 2): w = K_v (v_d - v) / m.
struct PlanarGains {
  double k_vx_Nspm = 0.18;
  double k_vz_Nspm = 1.8;
};

/// How a demand the rotors cannot meet is reduced.
enum class AllocationPolicy {
  kPrioritized,     ///< give up yaw, then horizontal force, vertical last
  kClampEachRotor,  ///< clamp every rotor on its own (the paper's simulator)
};

struct PlanarParams {
  PlanarBody body;
  Buoyancy buoyancy;
  PlanarDrag drag;
  RotorLimits rotor_limits;
  PlanarRotorGeometry geometry;
  PlanarGains gains;
  AllocationPolicy allocation = AllocationPolicy::kPrioritized;
};

// ------------------------------------------------------------------- 3-D ---

struct VehicleBody {
  double mass_kg = 0.06;     ///< total mass without helium
  double L_b_m = 0.35;       ///< centre of lift above the COM (prototype)
  double J_xx_kgm2 = 0.01;   ///< roll inertia about the COM
  double J_yy_kgm2 = 0.01;   ///< pitch inertia about the COM
  double J_zz_kgm2 = 0.005;  ///< yaw inertia about the COM
  double gravity_mps2 = 9.81;
};

/// The oblate ellipsoid balloon: collision shape, frontal area, added mass.
/// Its centre is the centre of lift (L_b above the COM). 0.127 m^3 by
/// default; the lift is set separately (docs/model.md slip 6).
struct BalloonShape {
  double semi_axis_x_m = 0.40;
  double semi_axis_y_m = 0.40;
  double semi_axis_z_m = 0.19;
};

/// The gondola: the Crazyflie 2.1 with its rotor arms and prop guards, as a
/// collision shape only (a cylinder about z_B). It changes no mass, inertia,
/// centre of mass or force: those are VehicleBody's and the model's. The
/// numbers are the Crazyflie 2.1's published size (Bitcraze: 92 x 92 x 29 mm,
/// motor to motor 92 mm diagonally, i.e. XFrameGeometry::arm_m = 0.046 m)
/// with 45 mm propellers and their guards (docs/model.md, 3-D vehicle set).
struct GondolaShape {
  /// [m] 0.13 m across the prop guards: a rotor 0.046 m out plus a 0.0225 m
  /// propeller and the guard ring reach 0.071 m on the diagonals and 0.058 m
  /// along x and y; 0.065 m is the cylinder between the two.
  double radius_m = 0.065;
  /// [m] 0.035 m tall: the frame's 29 mm plus the guards' lip and the
  /// battery strap under the board.
  double half_height_m = 0.0175;
  /// [m] the cylinder's centre above the COM along z_B: the rotor plane
  /// (XFrameGeometry::a_z_m's default), around which the frame is built.
  double center_z_m = -0.01;
};

/// Air drag on the 3-D vehicle, relative to the air (wind).
struct VehicleDrag {
  double linear_Nspm = 0.01;       ///< linear term, all axes
  double rotational_Nms = 0.01;    ///< linear rotational damping, all axes
  double air_density_kgpm3 = 1.2;  ///< rho, for quadratic drag and added mass
  double drag_coefficient = 0.5;   ///< C_d of the balloon; 0 turns quadratic drag off
  /// Height above the COM where translational drag acts. 0 (the paper's
  /// model) puts it at the COM; L_b would put it at the balloon's centre.
  double center_of_pressure_m = 0.0;
};

/// Added mass of the air the balloon drags along. Off by default. When on,
/// it is carried in the body's inertia for translation (mass used for
/// acceleration, not for weight), with Lamb's coefficients for the
/// ellipsoid, so it never diverges the way an explicit force would.
struct AddedMass {
  bool enabled = false;
};

enum class TiltDirection {
  kRadial,      ///< rotor axes lean away from the centre; yaw from drag torque only
  kTangential,  ///< rotor axes lean along the circle, against their spin; yaw from thrust too
};

/// The Crazyflie X frame: four rotors at 45/135/225/315 deg about body z.
struct XFrameGeometry {
  double arm_m = 0.046;   ///< rotor distance from the body z axis
  double a_z_m = -0.01;   ///< rotor height relative to the COM
  double eta_deg = 45.0;  ///< tilt of each rotor axis from body z
  TiltDirection tilt = TiltDirection::kRadial;
  double k_m_m = 0.006;  ///< rotor drag torque per thrust, N m / N
};

/// Per-rotor limits and the first-order motor lag of the 3-D vehicle.
struct VehicleRotors {
  double u_min_N = 0.0;
  double u_max_N = 0.15;
  double tau_motor_s = 0.03;  ///< first-order lag of thrust to command
};

/// Gains of the 3-D controller, tuned for 30 ms motor lag and 15-30 ms
/// sensor latency (see VelocityLoopMargins and controller_test: each axis
/// keeps >= 45 deg phase margin with 30 ms lag plus 25 ms delay; the planar
/// reproduction's k_vz = 1.8 would leave under 30 deg).
struct VehicleGains {
  double k_vxy_Nspm = 0.18;           ///< horizontal velocity force gain
  double k_vz_Nspm = 0.6;             ///< vertical velocity force gain
  double k_p_per_s = 0.5;             ///< position gain of the tracking loop
  double max_speed_mps = 1.0;         ///< bound on the tracking loop's v_d
  double k_yaw_Nmprad = 0.002;        ///< yaw proportional gain
  double k_yaw_rate_Nmsprad = 0.004;  ///< yaw rate (derivative) gain
  /// Share of the believed drag at the reference velocity fed forward by
  /// the tracking loop (0: the paper's controller, drag left to feedback).
  double drag_feedforward = 1.0;
};

struct VehicleParams {
  VehicleBody body;
  Buoyancy buoyancy;
  BalloonShape balloon;
  GondolaShape gondola;
  VehicleDrag drag;
  AddedMass added_mass;
  XFrameGeometry geometry;
  VehicleRotors rotors;
  VehicleGains gains;
  AllocationPolicy allocation = AllocationPolicy::kPrioritized;
};

// ------------------------------------------------------ parameter tables ---

/// One scalar parameter: declared once with name, unit, range and a line of
/// doc. `ref` reaches the field in a parameter struct, so loaders, sweeps
/// and validation never repeat the list (and a table for a struct that
/// holds another reuses the inner table's rows). Configuration time only,
/// never in a control step.
template <typename P>
struct ParamSpec {
  const char* name;  ///< dotted, e.g. "drag.x_Nspm"
  const char* unit;  ///< e.g. "N s/m"
  double min;        ///< inclusive lower bound
  double max;        ///< inclusive upper bound
  const char* doc;
  std::function<double&(P&)> ref;
  double get(const P& p) const { return ref(const_cast<P&>(p)); }
};

/// Every scalar parameter of each struct (enums and flags excluded).
const std::vector<ParamSpec<PlanarParams>>& PlanarParamTable();
const std::vector<ParamSpec<VehicleParams>>& VehicleParamTable();

/// Looks a parameter up by its dotted name; nullptr when unknown.
template <typename P>
const ParamSpec<P>* FindParam(const std::vector<ParamSpec<P>>& table, const std::string& name) {
  for (const auto& spec : table)
    if (name == spec.name) return &spec;
  return nullptr;
}

/// A validation failure: which field, and a sentence a user can act on.
struct ParamError {
  std::string field;
  std::string message;
};

/// Every problem with the parameters (empty when valid): non-finite or
/// out-of-range fields, and cross-field rules (u_min < u_max, f_b vs m g
/// is NOT an error: losing height is a legitimate experiment).
std::vector<ParamError> Validate(const PlanarParams& p);
std::vector<ParamError> Validate(const VehicleParams& p);

/// Joins errors into one message, "field: message; field: message".
std::string Describe(const std::vector<ParamError>& errors);

/// Lamb's added-mass coefficients k_i of an ellipsoid with semi-axes a,b,c
/// (added mass along body axis i is k_i rho V). 0.5 for a sphere.
Eigen::Vector3d EllipsoidAddedMassCoefficients(double a_m, double b_m, double c_m);

/// Volume of the balloon ellipsoid, m^3.
double BalloonVolume_m3(const BalloonShape& b);

}  // namespace sblimp::core
