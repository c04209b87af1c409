#include "sblimp/link/radio_budget.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace sblimp::link {
namespace {

// Rates are printed as people write them: 100, 142, 33.33.
std::string Num(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", v);
  return text;
}

bool ValidRate(double v) { return std::isfinite(v) && v >= 0.0; }

// A rate field that is not a rate, or "" when all are.
std::string BadRate(const VehicleRates& v) {
  const std::string who = "vehicle " + std::to_string(v.vehicle_id) + ": ";
  if (!ValidRate(v.setpoint_hz)) return who + "setpoint_hz " + Num(v.setpoint_hz) + " is not a rate >= 0";
  if (!ValidRate(v.mocap_hz)) return who + "mocap_hz " + Num(v.mocap_hz) + " is not a rate >= 0";
  if (!ValidRate(v.downlink_hz)) return who + "downlink_hz " + Num(v.downlink_hz) + " is not a rate >= 0";
  return {};
}

RadioLoad CheckRadio(const RadioPlan& plan) {
  RadioLoad load;
  load.radio_index = plan.radio_index;
  load.capacity_pkt_s =
      plan.capacity_pkt_s == 0.0 ? DefaultCapacityPktPerS(plan.model) : plan.capacity_pkt_s;
  std::string line = "radio " + std::to_string(plan.radio_index) + " (" + ToString(plan.model) +
                     ", " + Num(load.capacity_pkt_s) + " pkt/s): ";
  if (!std::isfinite(load.capacity_pkt_s) || load.capacity_pkt_s <= 0.0) {
    load.explanation = line + "capacity " + Num(load.capacity_pkt_s) + " pkt/s is not > 0";
    return load;
  }
  const bool packed = plan.extpose == ExtposeMode::kPackedBroadcast;
  double total = 0.0;
  int with_mocap = 0;
  double max_mocap_hz = 0.0;
  std::string parts;
  for (const VehicleRates& v : plan.vehicles) {
    if (std::string bad = BadRate(v); !bad.empty()) {
      load.explanation = line + bad;
      return load;
    }
    const double extpose = packed ? 0.0 : v.mocap_hz;
    const double unicast = v.setpoint_hz + extpose;
    const double polls = std::max(0.0, v.downlink_hz - unicast);
    const double vehicle = unicast + polls;
    total += vehicle;
    if (v.mocap_hz > 0.0) {
      ++with_mocap;
      max_mocap_hz = std::max(max_mocap_hz, v.mocap_hz);
    }
    parts += "vehicle " + std::to_string(v.vehicle_id) + ": " + Num(v.setpoint_hz) + " setpoint";
    if (!packed) parts += " + " + Num(extpose) + " extpose";
    parts += " + max(0, " + Num(v.downlink_hz) + " downlink - " + Num(unicast) + ") polls = " +
             Num(vehicle) + "; ";
  }
  if (packed && with_mocap > 0) {
    const int packets_per_frame = (with_mocap + 1) / 2;  // 2 poses per EXT_POSE_PACKED packet
    const double broadcast = packets_per_frame * max_mocap_hz;
    total += broadcast;
    parts += "extpose broadcast: ceil(" + std::to_string(with_mocap) + "/2) = " +
             std::to_string(packets_per_frame) + " packets x " + Num(max_mocap_hz) +
             " Hz = " + Num(broadcast) + "; ";
  }
  if (plan.vehicles.empty()) parts += "no vehicles; ";
  load.load_pkt_s = total;
  load.ok = total <= load.capacity_pkt_s;
  load.explanation = line + parts + "total " + Num(total) + (load.ok ? " <= " : " > ") +
                     Num(load.capacity_pkt_s) + (load.ok ? " ok" : " over capacity");
  return load;
}

}  // namespace

double DefaultCapacityPktPerS(RadioModel model) {
  return model == RadioModel::kCrazyradio2 ? 1000.0 : 450.0;
}

BudgetReport CheckRadioBudget(const std::vector<RadioPlan>& radios) {
  BudgetReport report;
  report.ok = true;
  for (const RadioPlan& plan : radios) {
    report.radios.push_back(CheckRadio(plan));
    const RadioLoad& load = report.radios.back();
    report.ok = report.ok && load.ok;
    if (!report.explanation.empty()) report.explanation += '\n';
    report.explanation += load.explanation;
  }
  return report;
}

std::vector<std::string> CheckLinkHealth(const std::string& name, const LinkCounters& before,
                                         const LinkCounters& after, double latency_s,
                                         const LinkHealthLimits& limits) {
  std::vector<std::string> warnings;
  // Counters only grow; a reset (new link) reads as an empty window.
  const auto delta = [](std::uint64_t a, std::uint64_t b) { return b >= a ? b - a : 0; };
  const std::uint64_t attempts = delta(before.attempts, after.attempts);
  const std::uint64_t acked = delta(before.acked, after.acked);
  const std::uint64_t failures = delta(before.send_failures, after.send_failures);
  if (attempts == 0) {
    warnings.push_back(name + ": no transmissions in the window (link not driven)");
  } else if (!after.has_acks) {
    // UDP: no acks to count; the null-packet echoes, when the peer echoes.
    const std::uint64_t requests = delta(before.echo_requests, after.echo_requests);
    const std::uint64_t replies = delta(before.echo_replies, after.echo_replies);
    if (after.echo_replies > 0 && requests > 0) {
      const double rate = std::min(1.0, static_cast<double>(replies) / static_cast<double>(requests));
      if (rate < limits.min_ack_rate) {
        warnings.push_back(name + ": echo rate " + Num(rate) + " (" + std::to_string(replies) +
                           " of " + std::to_string(requests) + " null packets) < " +
                           Num(limits.min_ack_rate));
      }
    }
  } else {
    const double rate = static_cast<double>(acked) / static_cast<double>(attempts);
    if (rate < limits.min_ack_rate) {
      warnings.push_back(name + ": ack rate " + Num(rate) + " (" + std::to_string(acked) +
                         " of " + std::to_string(attempts) + ") < " + Num(limits.min_ack_rate));
    }
  }
  if (!(latency_s <= limits.max_latency_s)) {  // NaN warns too
    warnings.push_back(name + ": latency " + Num(latency_s * 1e3) + " ms > " +
                       Num(limits.max_latency_s * 1e3) + " ms");
  }
  if (failures > 0) {
    warnings.push_back(name + ": " + std::to_string(failures) +
                       " packets not delivered (retries spent)");
  }
  return warnings;
}

}  // namespace sblimp::link
