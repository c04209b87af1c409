#pragma once
/// @file
/// Radio budget: can each Crazyradio carry the packets its vehicles need?
/// Pure arithmetic, checked before flying (config load) and while flying
/// (link health from counter differences). No I/O, no clock.
///
/// Model (docs/crtp.md "Crazyradio USB"): a Crazyradio sends one packet at a time
/// and every downlink packet rides on the ack of an uplink one. Per vehicle:
///   unicast = setpoint_hz + extpose_hz (extpose only when sent per vehicle)
///   polls   = max(0, downlink_hz - unicast)   null packets that fetch the rest
///   vehicle = unicast + polls
/// With packed extpose broadcasts (localization ch 1 EXT_POSE_PACKED, up to
/// 2 poses per packet, no acks, so no downlink rides on them) the radio adds
///   broadcast = ceil(vehicles with mocap / 2) * max(mocap_hz)
/// and the radio's load is the sum. It must not exceed its capacity: default
/// 450 packets/s for a Crazyradio PA, 1000 for a Crazyradio 2.0 (planning
/// figures, not measured here: set capacity_pkt_s from a measured
/// RadioLink::mean_latency_s(), capacity ~ 1 / latency).
///
/// CheckRadioBudget() returns ok/not with the arithmetic spelled out, e.g.
///   radio 0 (Crazyradio PA, 450 pkt/s): vehicle 3: 100 setpoint + 100 extpose
///   + max(0, 142 downlink - 200) polls = 200; vehicle 4: ...; total 400 <= 450 ok

#include <cstdint>
#include <string>
#include <vector>

#include "sblimp/link/crazyradio.h"
#include "sblimp/link/crtp_link.h"

namespace sblimp::link {

/// How mocap poses reach the vehicles of one radio.
enum class ExtposeMode : std::uint8_t {
  kPerVehicle,       ///< one EXT_POSE packet per vehicle per frame (acked, carries downlink)
  kPackedBroadcast,  ///< EXT_POSE_PACKED broadcasts, 2 poses per packet, shared by all
};

struct VehicleRates {
  int vehicle_id = 0;
  double setpoint_hz = 0.0;  ///< unicast setpoints (and other commands), packets/s
  double mocap_hz = 0.0;     ///< poses forwarded to this vehicle, Hz (0: none)
  double downlink_hz = 0.0;  ///< log blocks summed: downlink packets/s wanted
};

struct RadioPlan {
  int radio_index = 0;
  RadioModel model = RadioModel::kCrazyradioPA;
  double capacity_pkt_s = 0.0;  ///< packets/s the radio carries; 0: the model's default
  ExtposeMode extpose = ExtposeMode::kPerVehicle;
  std::vector<VehicleRates> vehicles;
};

/// Default capacity, packets/s: 450 (Crazyradio PA), 1000 (Crazyradio 2.0).
double DefaultCapacityPktPerS(RadioModel model);

struct RadioLoad {
  int radio_index = 0;
  double load_pkt_s = 0.0;
  double capacity_pkt_s = 0.0;
  bool ok = false;
  std::string explanation;  ///< one line of arithmetic
};

struct BudgetReport {
  bool ok = false;                ///< every radio within capacity, every rate valid
  std::vector<RadioLoad> radios;  ///< in input order
  std::string explanation;        ///< the radios' lines joined with '\n'
};

/// Checks every radio. A negative or non-finite rate or capacity makes the
/// report not ok, with a line naming the value.
BudgetReport CheckRadioBudget(const std::vector<RadioPlan>& radios);

/// Thresholds of the run-time check.
struct LinkHealthLimits {
  double min_ack_rate = 0.90;    ///< acked / attempts over the window
  double max_latency_s = 0.010;  ///< round-trip time of one exchange, s
};

/// Warnings for one link over a window: ack rate below the limit (from the
/// differences of two counter snapshots; a link without acks, UDP, is held
/// to its null-packet echo rate instead, when its peer echoes), latency above it, Send() failures,
/// or no transmissions at all. Empty when healthy. `name` prefixes each
/// warning (the link's URI).
std::vector<std::string> CheckLinkHealth(const std::string& name, const LinkCounters& before,
                                         const LinkCounters& after, double latency_s,
                                         const LinkHealthLimits& limits = {});

}  // namespace sblimp::link
