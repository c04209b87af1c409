// sblimp-launch's summaries: what it prints from sim_summary.json and
// bridge_summary.json is what sblimp-sim and sblimp-bridge print at their
// end (the pairs below are one run's files and log text).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "run_summaries.h"

namespace sblimp::launch {
namespace {

TEST(LaunchSummaries, SimTextFromItsJsonIsWhatTheSimPrinted) {
  const std::string json = R"({
  "mode": "lockstep",
  "world": "empty",
  "seed": 1,
  "ticks": 500,
  "physics_steps": 5000,
  "sim_time_s": 5,
  "wall_time_s": 0.44412206,
  "real_time_factor": 11.2581663,
  "missed_ticks": 0,
  "unknown_vehicle_commands": 0,
  "contacts": 0,
  "interrupted": false,
  "truth_digest": "1da929fd9161223d",
  "answer_latency_p50_us": 270.635,
  "answer_latency_p99_us": 6381.293,
  "vehicles": [
    {"id": 1, "contacts": 0, "commands": 500, "missed_ticks": 0, "late_commands": 0, "rejected_commands": 0, "foreign_commands": 0, "foreign_statuses": 0, "ready_at_end": true, "late_join": false, "watchdog": "commanded", "events": [{"t_s": 0, "what": "agent ready"}], "events_dropped": 0},
    {"id": 2, "contacts": 3, "commands": 41, "missed_ticks": 2, "late_commands": 1, "rejected_commands": 4, "ready_at_end": false, "late_join": true, "watchdog": "locked", "firmware_stage": "stopped", "events": [], "events_dropped": 0}
  ]
}
)";
  EXPECT_EQ(SimSummaryText(report::ParseJson(json)),
            "sblimp-sim lockstep, world empty, seed 1\n"
            "  500 ticks, 5000 physics steps, 5.00 s sim in 0.44 s wall: 11.26x real time\n"
            "  missed ticks 0, contacts 0, commands for unknown vehicles 0\n"
            "  ground truth digest 1da929fd9161223d; lockstep answer latency p50 271 us, p99 6381 us\n"
            "  vehicle  contacts  commands  missed  late  rejected  ready  watchdog\n"
            "        1         0       500       0     0         0    yes  commanded\n"
            "        2         3        41       2     1         4     no  locked (joined late)"
            " (virtual Crazyflie: stopped)\n");
}

TEST(LaunchSummaries, InterruptedSimSaysSo) {
  const std::string text =
      SimSummaryText(report::ParseJson(R"({"mode": "realtime", "world": "room", "seed": 7,
                                           "interrupted": true, "vehicles": []})"));
  EXPECT_EQ(text.substr(0, text.find('\n')), "sblimp-sim realtime, world room, seed 7 (interrupted)");
}

TEST(LaunchSummaries, BridgeTextFromItsJsonIsWhatTheBridgePrinted) {
  const std::string json =
      R"({"wall_time_s": 40.6778, "interrupted": true, "setpoint_latency_p50_us": 145.027, )"
      R"("setpoint_latency_p99_us": 685.434, "latency_count": 3988, "vehicles": [{"id": 1, )"
      R"("uri": "udp://127.0.0.1:19950", "state": "connected", "reason": "connected, protocol )"
      R"(12, 4 log blocks", "protocol_version": 12, "connects": 1, "reconnects": 0, )"
      R"("setpoints_forwarded": 3988, "stops": 0, "emergency_stops": 0, "poses_forwarded": 4253, )"
      R"("imu": 3988, "estimates": 797, "batteries": 79, "decode_errors": 0, "ack_rate": -1, )"
      R"("rtt_s": 0.00161606, "warnings": []}, {"id": 2, "uri": "radio://0/80/2M/E7E7E7E702", )"
      R"("state": "lost", "reason": "no downlink packet for 1000 ms", "protocol_version": -1, )"
      R"("connects": 0, "ack_rate": 0.25, "warnings": ["battery block skipped: not in the log TOC: pm.vbat"]}]})";
  EXPECT_EQ(BridgeSummaryText(report::ParseJson(json)),
            "sblimp-bridge: 2 vehicles, 40.6778 s (interrupted)\n"
            "  setpoint latency (DDS in -> packet out): p50 145.027 us, p99 685.434 us over 3988\n"
            "  vehicle  state       proto  connects  setpoints  stops  estops  poses   imu    "
            "estimates  battery  decode_err  ack_rate  uri\n"
            "        1  connected      12         1       3988      0       0    4253   3988  "
            "      797       79           0    -1.000  udp://127.0.0.1:19950\n"
            "        2  lost           -1         0          0      0       0       0      0  "
            "        0        0           0     0.250  radio://0/80/2M/E7E7E7E702\n"
            "           no downlink packet for 1000 ms\n"
            "           warning: battery block skipped: not in the log TOC: pm.vbat\n");
}

TEST(LaunchSummaries, MissingFileIsNothingAndABadOneSaysSo) {
  const auto dir = std::filesystem::temp_directory_path() / "sblimp_launch_summaries_test";
  std::filesystem::create_directories(dir);
  const std::string missing = (dir / "missing.json").string();
  std::filesystem::remove(missing);
  EXPECT_FALSE(SummaryFileText(missing, SimSummaryText).has_value());
  const std::string bad = (dir / "bad.json").string();
  std::ofstream(bad) << "{\"mode\": ";
  const auto text = SummaryFileText(bad, SimSummaryText);
  ASSERT_TRUE(text.has_value());
  EXPECT_EQ(text->rfind("sblimp-launch: " + bad + ": JSON: ", 0), 0u) << *text;
}

}  // namespace
}  // namespace sblimp::launch
