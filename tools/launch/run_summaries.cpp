#include "run_summaries.h"

#include <cstdio>
#include <filesystem>
#include <sstream>

#include "sblimp/report/report.h"

namespace sblimp::launch {
namespace {

using report::Json;

std::int64_t Int(const Json& o, const char* key) {
  std::int64_t v = 0;
  report::ReadNumber(o, key, v);
  return v;
}
std::uint64_t Uint(const Json& o, const char* key) {
  std::uint64_t v = 0;
  report::ReadNumber(o, key, v);
  return v;
}
double Real(const Json& o, const char* key) {
  double v = 0;
  report::ReadNumber(o, key, v);
  return v;
}
std::string Str(const Json& o, const char* key) {
  std::string v;
  report::ReadString(o, key, v);
  return v;
}
bool Bool(const Json& o, const char* key) {
  bool v = false;
  report::ReadBool(o, key, v);
  return v;
}
// A number as its writer wrote it (the bridge prints its floats with
// ostream's defaults in both its text and its JSON).
std::string NumberText(const Json& o, const char* key) {
  const Json* v = o.Get(key);
  return v != nullptr && v->kind == Json::Kind::kNumber ? v->text : "0";
}
const std::vector<Json>& Items(const Json& o, const char* key) {
  static const std::vector<Json> kNone;
  const Json* v = o.Get(key);
  return v != nullptr && v->kind == Json::Kind::kArray ? v->items : kNone;
}

void SimVehicleLine(const Json& v, std::ostringstream& o) {
  const Json* stage = v.Get("firmware_stage");  // written for a virtual Crazyflie only
  const std::string firmware =
      stage != nullptr ? " (virtual Crazyflie: " + Str(v, "firmware_stage") + ")" : "";
  char line[512];
  std::snprintf(line, sizeof line, "  %7u  %8lld  %8lld  %6lld  %4lld  %8lld  %5s  %s%s%s\n",
                static_cast<unsigned>(Uint(v, "id")), static_cast<long long>(Int(v, "contacts")),
                static_cast<long long>(Int(v, "commands")),
                static_cast<long long>(Int(v, "missed_ticks")),
                static_cast<long long>(Int(v, "late_commands")),
                static_cast<long long>(Int(v, "rejected_commands")),
                Bool(v, "ready_at_end") ? "yes" : "no", Str(v, "watchdog").c_str(),
                Bool(v, "late_join") ? " (joined late)" : "", firmware.c_str());
  o << line;
}

void BridgeVehicleLines(const Json& v, std::ostringstream& o) {
  char line[512];
  std::snprintf(line, sizeof line,
                "  %7u  %-10s  %5d  %8llu  %9llu  %5llu  %6llu  %6llu  %5llu  %9llu  %7llu  "
                "%10llu  %8.3f  %s\n",
                static_cast<unsigned>(Uint(v, "id")), Str(v, "state").c_str(),
                static_cast<int>(Int(v, "protocol_version")),
                static_cast<unsigned long long>(Uint(v, "connects")),
                static_cast<unsigned long long>(Uint(v, "setpoints_forwarded")),
                static_cast<unsigned long long>(Uint(v, "stops")),
                static_cast<unsigned long long>(Uint(v, "emergency_stops")),
                static_cast<unsigned long long>(Uint(v, "poses_forwarded")),
                static_cast<unsigned long long>(Uint(v, "imu")),
                static_cast<unsigned long long>(Uint(v, "estimates")),
                static_cast<unsigned long long>(Uint(v, "batteries")),
                static_cast<unsigned long long>(Uint(v, "decode_errors")), Real(v, "ack_rate"),
                Str(v, "uri").c_str());
  o << line;
  const std::string reason = Str(v, "reason");
  if (Str(v, "state") != "connected" && !reason.empty()) o << "           " << reason << "\n";
  for (const Json& w : Items(v, "warnings"))
    if (w.kind == Json::Kind::kString) o << "           warning: " << w.text << "\n";
}

}  // namespace

std::string SimSummaryText(const Json& s) {
  std::ostringstream o;
  char line[1024];
  std::snprintf(line, sizeof line,
                "sblimp-sim %s, world %s, seed %llu%s\n"
                "  %llu ticks, %lld physics steps, %.2f s sim in %.2f s wall: %.2fx real time\n"
                "  missed ticks %lld, contacts %lld, commands for unknown vehicles %lld\n"
                "  ground truth digest %s; lockstep answer latency p50 %.0f us, p99 %.0f us\n",
                Str(s, "mode").c_str(), Str(s, "world").c_str(),
                static_cast<unsigned long long>(Uint(s, "seed")),
                Bool(s, "interrupted") ? " (interrupted)" : "",
                static_cast<unsigned long long>(Uint(s, "ticks")),
                static_cast<long long>(Int(s, "physics_steps")), Real(s, "sim_time_s"),
                Real(s, "wall_time_s"), Real(s, "real_time_factor"),
                static_cast<long long>(Int(s, "missed_ticks")),
                static_cast<long long>(Int(s, "contacts")),
                static_cast<long long>(Int(s, "unknown_vehicle_commands")),
                Str(s, "truth_digest").c_str(), Real(s, "answer_latency_p50_us"),
                Real(s, "answer_latency_p99_us"));
  o << line;
  o << "  vehicle  contacts  commands  missed  late  rejected  ready  watchdog\n";
  for (const Json& v : Items(s, "vehicles"))
    if (v.kind == Json::Kind::kObject) SimVehicleLine(v, o);
  return o.str();
}

std::string BridgeSummaryText(const Json& s) {
  std::ostringstream o;
  o << "sblimp-bridge: " << Items(s, "vehicles").size() << " vehicles, "
    << NumberText(s, "wall_time_s") << " s" << (Bool(s, "interrupted") ? " (interrupted)" : "")
    << "\n";
  o << "  setpoint latency (DDS in -> packet out): p50 " << NumberText(s, "setpoint_latency_p50_us")
    << " us, p99 " << NumberText(s, "setpoint_latency_p99_us") << " us over "
    << NumberText(s, "latency_count") << "\n";
  o << "  vehicle  state       proto  connects  setpoints  stops  estops  poses   imu    "
       "estimates  battery  decode_err  ack_rate  uri\n";
  for (const Json& v : Items(s, "vehicles"))
    if (v.kind == Json::Kind::kObject) BridgeVehicleLines(v, o);
  return o.str();
}

std::optional<std::string> SummaryFileText(const std::string& path,
                                           std::string (*format)(const Json&)) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return std::nullopt;
  try {
    return format(report::ReadJsonObject(path));
  } catch (const report::ReportError& e) {
    return std::string("sblimp-launch: ") + e.what() + "\n";
  }
}

}  // namespace sblimp::launch
