// Software in the loop, end to end and in real time: sblimp-launch starts
// the world (which hosts a virtual Crazyflie on UDP), the agent, the
// recorder and sblimp-bridge. The agent's velocity setpoints go through the
// bridge as velocity_world packets, the world's motion capture as extpose;
// the firmware's on-board SBlimp controller sets the blimp's rotors; its
// IMU, estimate and battery come back through the bridge. Each case has its
// own DDS domain and its own UDP port.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "cpu_share.h"
#include "sblimp.h"
#include "sblimp/record/record_db.h"
#include "sblimp/report/report.h"

namespace {

namespace fs = std::filesystem;

int Domain(int offset) {
  const char* base = std::getenv("SBLIMP_TEST_DOMAIN");
  return (base != nullptr ? std::atoi(base) : 150) + offset;
}

fs::path Fly(const std::string& name, double duration_s, int domain) {
  const fs::path dir = fs::path(SBLIMP_SIL_WORK) / name;
  fs::remove_all(dir);
  fs::create_directories(dir.parent_path());
  std::ostringstream cmd;
  // The bridge's TOC cache under the run, not in the user's ~/.cache.
  cmd << "XDG_CACHE_HOME=" << (dir.string() + "-cache") << " " << SBLIMP_LAUNCH_PATH << " " << SBLIMP_SIL_DIR << "/" << name << ".yaml"
      << " --headless --mode realtime --duration " << duration_s << " --domain " << domain
      << " --out " << dir << " > " << dir.string() << ".log 2>&1";
  EXPECT_EQ(std::system(cmd.str().c_str()), 0) << "sblimp-launch failed; see " << dir << ".log";
  return dir;
}

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The number after "key": in a one-line JSON summary (first occurrence).
double JsonNumber(const std::string& json, const std::string& key) {
  const auto at = json.find("\"" + key + "\": ");
  if (at == std::string::npos) return NAN;
  return std::atof(json.c_str() + at + key.size() + 4);
}

TEST(SoftwareInTheLoop, VirtualCrazyflieFliesTheCircleThroughTheBridge) {
  SBLIMP_SKIP_WHEN_TOO_BUSY_FOR_REALTIME();
  constexpr double kDuration_s = 40;
  const fs::path dir = Fly("sil_circle", kDuration_s, Domain(0));

  // Flight: the paper's circle threshold (0.1 m/s: mean error <= 0.05 m).
  sblimp::record::RecordDb db((dir / "recording.sqlite").string());
  const sblimp::report::RunScore score = sblimp::report::ScoreRecording(db, {});
  ASSERT_EQ(score.vehicles.size(), 1u);
  const auto& v = score.vehicles[0];
  EXPECT_LE(v.mean_position_error_m, 0.05);
  EXPECT_GT(v.samples, 3000);
  EXPECT_NEAR(v.max_speed_mps, 0.1, 0.03) << "it did not fly the circle's speed";

  // Uplink: the agent sent velocity setpoints, not rotor commands; the
  // world flew the blimp from the firmware's actuation every tick.
  EXPECT_EQ(db.CountRows("RotorCommand"), 0);
  EXPECT_GT(static_cast<double>(db.CountRows("VelocitySetpoint", 1)), 0.9 * 100 * kDuration_s);
  const std::string sim = ReadFile(dir / "sim_summary.json");
  EXPECT_NE(sim.find("\"firmware_stage\": \"flying\""), std::string::npos) << sim;
  EXPECT_EQ(JsonNumber(sim, "rejected_commands"), 0);

  // The bridge: connected, every setpoint and pose forwarded, telemetry back.
  const std::string bridge = ReadFile(dir / "bridge_summary.json");
  ASSERT_FALSE(bridge.empty()) << "no bridge_summary.json";
  EXPECT_NE(bridge.find("\"state\": \"connected\""), std::string::npos) << bridge;
  EXPECT_EQ(JsonNumber(bridge, "protocol_version"), 12);
  EXPECT_GT(JsonNumber(bridge, "setpoints_forwarded"), 0.9 * 100 * kDuration_s);
  EXPECT_GT(JsonNumber(bridge, "poses_forwarded"), 0.9 * 100 * kDuration_s);
  EXPECT_EQ(JsonNumber(bridge, "decode_errors"), 0);
  EXPECT_LT(JsonNumber(bridge, "setpoint_latency_p50_us"), 2000);

  // Downlink on the bridge's own topics: the IMU at its log block's 100 Hz
  // (the world's own 500 Hz IMU is not published for this vehicle), the
  // on-board estimate at 20 Hz, the battery at 2 Hz, link status at 10 Hz.
  const double imu = static_cast<double>(db.CountRows("Imu", 1));
  EXPECT_GT(imu, 0.8 * 100 * kDuration_s);
  EXPECT_LT(imu, 1.2 * 100 * kDuration_s);
  EXPECT_GT(static_cast<double>(db.CountRows("OnboardEstimate", 1)), 0.8 * 20 * kDuration_s);
  EXPECT_GT(static_cast<double>(db.CountRows("Battery", 1)), 0.8 * 2 * kDuration_s);
  EXPECT_GT(static_cast<double>(db.CountRows("LinkStatus", 1)), 0.8 * 10 * kDuration_s);
  // The firmware's estimate agrees with the world's truth.
  double last_x = NAN, last_z = NAN;
  db.ForEachRow("OnboardEstimate", 1, {"p_WB_x", "p_WB_z"}, [&](const std::vector<double>& r) {
    last_x = r[0];
    last_z = r[1];
    return true;
  });
  double truth_x = NAN, truth_z = NAN;
  db.ForEachRow("GroundTruth", 1, {"p_WB_x", "p_WB_z"}, [&](const std::vector<double>& r) {
    truth_x = r[0];
    truth_z = r[1];
    return true;
  });
  EXPECT_NEAR(last_x, truth_x, 0.05);
  EXPECT_NEAR(last_z, truth_z, 0.05);
}

TEST(SoftwareInTheLoop, EmergencyStopReachesTheFirmware) {
  SBLIMP_SKIP_WHEN_TOO_BUSY_FOR_REALTIME();
  const int domain = Domain(1);
  std::thread operator_thread([&] {
    std::this_thread::sleep_for(std::chrono::seconds(8));
    const std::string cmd = std::string(SBLIMP_CMD_PATH) + " --domain " + std::to_string(domain) +
                            " estop --all --reason sil-test >/dev/null";
    EXPECT_EQ(std::system(cmd.c_str()), 0);
  });
  const fs::path dir = Fly("sil_estop", 14, domain);
  operator_thread.join();
  const std::string bridge = ReadFile(dir / "bridge_summary.json");
  EXPECT_GE(JsonNumber(bridge, "emergency_stops"), 1) << bridge;
  const std::string sim = ReadFile(dir / "sim_summary.json");
  EXPECT_NE(sim.find("\"firmware_stage\": \"emergency_stop\""), std::string::npos) << sim;
  // The motors stayed off: the blimp, neutrally buoyant, barely moved.
  sblimp::record::RecordDb db((dir / "recording.sqlite").string());
  double last_state = -1;
  db.ForEachRow("VehicleStatus", 1, {"state"}, [&](const std::vector<double>& r) {
    last_state = r[0];
    return true;
  });
  EXPECT_EQ(last_state, static_cast<double>(sblimp_SUPERVISOR_STATE_EMERGENCY_STOP));
}

}  // namespace
