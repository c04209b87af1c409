// sblimp-mocap run end to end over DDS: the binary, fed a replay CSV or
// NatNet datagrams sent to 127.0.0.1 (unicast), writes per real vehicle,
// in its partition, a MocapPose per frame and then the Tick listing it,
// and nothing for a simulated vehicle; SIGTERM ends it with a summary.
// Swarm: tests/bridge/natnet/swarms/two_real_one_sim.yaml (vehicle 1 =
// rigid body 5, vehicle 2 = rigid body 2, vehicle 3 simulated, vehicle 6 a
// virtual Crazyflie that sblimp-sim's world flies).
// DDS domains 230..232 (SBLIMP_TEST_DOMAIN plus the case's offset).
#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "../../idl/dds_test_support.h"
#include "natnet_writer.h"
#include "sblimp/dds/dds.h"

extern char** environ;

namespace sblimp {
namespace {

using namespace std::chrono_literals;
using dds::testing::TestDomain;
using dds::testing::WaitUntil;

// 230 + 2 = 232 is Cyclone's largest domain id.
enum Offset : int { kReplayOffset = 0, kLiveOffset = 1, kServerOffset = 2 };

const std::string kSwarm = std::string(SBLIMP_NATNET_SWARMS_DIR) + "/two_real_one_sim.yaml";

std::int64_t RealtimeNs() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// sblimp-mocap as a child process, stdout to a file.
class MocapProcess {
 public:
  MocapProcess(const std::vector<std::string>& args, const std::string& out_path)
      : out_path_(out_path) {
    std::vector<std::string> all = {SBLIMP_MOCAP_PATH, "run"};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                     0644);
    spawned_ = posix_spawn(&pid_, argv[0], &actions, nullptr, argv.data(), environ) == 0;
    posix_spawn_file_actions_destroy(&actions);
  }
  ~MocapProcess() {
    if (spawned_ && !waited_) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  bool spawned() const { return spawned_; }
  void Terminate() { kill(pid_, SIGTERM); }
  // Exit code, or -1 if it did not exit by itself within `timeout`.
  int Wait(std::chrono::seconds timeout) {
    const auto give_up = std::chrono::steady_clock::now() + timeout;
    int status = 0;
    while (waitpid(pid_, &status, WNOHANG) == 0) {
      if (std::chrono::steady_clock::now() > give_up) return -1;
      std::this_thread::sleep_for(10ms);
    }
    waited_ = true;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  std::string Stdout() const { return ReadFile(out_path_); }

 private:
  std::string out_path_;
  pid_t pid_ = 0;
  bool spawned_ = false;
  bool waited_ = false;
};

// Readers of one vehicle partition, keeping every sample until taken.
struct VehicleReaders {
  VehicleReaders(const dds::Participant& p, std::uint16_t id,
                 const dds::Topic<sblimp_MocapPose>& mocap_topic,
                 const dds::Topic<sblimp_Tick>& tick_topic)
      : sub(p, dds::VehiclePartition(id)),
        mocap(sub, mocap_topic, KeepAll(dds::TopicQos<sblimp_MocapPose>(dds::RunMode::kLockstep))),
        ticks(sub, tick_topic, KeepAll(dds::TopicQos<sblimp_Tick>(dds::RunMode::kLockstep))) {}
  static dds::Qos KeepAll(dds::Qos q) {
    dds_qset_history(q.get(), DDS_HISTORY_KEEP_ALL, 0);
    return q;
  }
  void Drain() {
    dds::SampleBuffer<sblimp_MocapPose> pb(64);
    while (mocap.take(pb) > 0 || pb.invalid_size() > 0)
      for (const auto& s : pb) poses.push_back(s);
    dds::SampleBuffer<sblimp_Tick> tb(64);
    while (ticks.take(tb) > 0 || tb.invalid_size() > 0) {
      for (const auto& t : tb) {
        TickCopy c;
        c.tick = t;
        c.refs.assign(t.samples._buffer, t.samples._buffer + t.samples._length);
        c.tick.samples = {};
        tick_copies.push_back(c);
      }
    }
  }
  struct TickCopy {
    sblimp_Tick tick;  // samples moved to refs: the buffer's storage is reused
    std::vector<sblimp_SampleRef> refs;
  };
  dds::Subscriber sub;
  dds::Reader<sblimp_MocapPose> mocap;
  dds::Reader<sblimp_Tick> ticks;
  std::vector<sblimp_MocapPose> poses;
  std::vector<TickCopy> tick_copies;
};

struct Readers {
  explicit Readers(dds_domainid_t domain)
      : participant(domain),
        mocap_topic(participant),
        tick_topic(participant),
        v1(participant, 1, mocap_topic, tick_topic),
        v2(participant, 2, mocap_topic, tick_topic),
        v3(participant, 3, mocap_topic, tick_topic),
        v6(participant, 6, mocap_topic, tick_topic) {}
  void Drain() {
    v1.Drain();
    v2.Drain();
    v3.Drain();
    v6.Drain();
  }
  dds::Participant participant;
  dds::Topic<sblimp_MocapPose> mocap_topic;
  dds::Topic<sblimp_Tick> tick_topic;
  VehicleReaders v1, v2, v3, v6;
};

// The lockstep contract, one vehicle: tick k follows its pose and lists its
// seq; stamps agree; tick indices count frames from 0.
// dt_ns: every tick's period but the first, first_dt_ns (no timestamp
// before it: the router's default).
void ExpectPoseThenTick(const VehicleReaders& v, std::size_t frames, std::int64_t first_dt_ns,
                        std::int64_t dt_ns,
                        std::size_t frame_without_body = std::numeric_limits<std::size_t>::max()) {
  ASSERT_EQ(v.tick_copies.size(), frames);
  std::size_t pose = 0;
  for (std::size_t k = 0; k < frames; ++k) {
    const auto& t = v.tick_copies[k];
    EXPECT_EQ(t.tick.tick_index, k);
    EXPECT_EQ(t.tick.t_ns, t.tick.header.stamp_ns);
    EXPECT_EQ(t.tick.dt_ns, k == 0 ? first_dt_ns : dt_ns) << "tick " << k;
    if (k > 0) {
      EXPECT_GT(t.tick.t_ns, v.tick_copies[k - 1].tick.t_ns);
    }
    if (k == frame_without_body) {
      EXPECT_TRUE(t.refs.empty()) << "tick " << k;
      continue;
    }
    ASSERT_EQ(t.refs.size(), 1u) << "tick " << k;
    ASSERT_LT(pose, v.poses.size());
    EXPECT_EQ(t.refs[0].kind, sblimp_SAMPLE_KIND_MOCAP_POSE);
    EXPECT_EQ(t.refs[0].seq, v.poses[pose].header.seq);
    EXPECT_EQ(t.tick.header.stamp_ns, v.poses[pose].header.stamp_ns);
    ++pose;
  }
  EXPECT_EQ(pose, v.poses.size());
}

TEST(MocapRun, ReplayWritesPoseThenTickPerRealVehicle) {
  const dds_domainid_t domain = TestDomain(kReplayOffset);
  const std::string csv_path = std::string(SBLIMP_NATNET_WORK_DIR) + "/replay_run.csv";
  {
    // 20 frames: body 5 walks along x_M, body 2 misses frame 10 and is
    // untracked in frame 3, body 77 is no one's.
    std::ofstream csv(csv_path);
    csv << "t_s,rigid_body_id,x,y,z,qw,qx,qy,qz,tracking_valid\n";
    for (int i = 0; i < 20; ++i) {
      const double t = 0.5 + 0.02 * i;  // recorded at 50 Hz; played at --rate-hz 100
      csv << t << ",5," << 0.1 * i << ",1,0.5,1,0,0,0,1\n";
      if (i != 10) csv << t << ",2,0,1.5,-2,1,0,0,0," << (i == 3 ? 0 : 1) << "\n";
      csv << t << ",77,9,9,9,1,0,0,0,1\n";
    }
  }
  Readers readers(domain);
  const std::int64_t before_ns = RealtimeNs();
  MocapProcess mocap({"--swarm", kSwarm, "--replay", csv_path, "--rate-hz", "100", "--mode",
                      "lockstep", "--domain", std::to_string(domain), "--wait-readers", "20"},
                     std::string(SBLIMP_NATNET_WORK_DIR) + "/replay_run.out");
  ASSERT_TRUE(mocap.spawned());
  ASSERT_EQ(mocap.Wait(60s), 0) << mocap.Stdout();
  const std::int64_t after_ns = RealtimeNs();
  ASSERT_TRUE(WaitUntil([&] {
    readers.Drain();
    return readers.v1.tick_copies.size() >= 20 && readers.v2.tick_copies.size() >= 20;
  })) << "v1 " << readers.v1.tick_copies.size() << " v2 " << readers.v2.tick_copies.size();
  std::this_thread::sleep_for(100ms);
  readers.Drain();

  // --rate-hz 100: every period 10 ms, the first one too.
  ExpectPoseThenTick(readers.v1, 20, 10'000'000, 10'000'000);
  ExpectPoseThenTick(readers.v2, 20, 10'000'000, 10'000'000, 10);
  EXPECT_TRUE(readers.v3.poses.empty());  // simulated: the world's job
  EXPECT_TRUE(readers.v3.tick_copies.empty());
  EXPECT_TRUE(readers.v6.poses.empty());  // virtual: the world's job too
  EXPECT_TRUE(readers.v6.tick_copies.empty());

  ASSERT_EQ(readers.v1.poses.size(), 20u);
  for (std::size_t i = 0; i < readers.v1.poses.size(); ++i) {
    const sblimp_MocapPose& p = readers.v1.poses[i];
    EXPECT_EQ(p.vehicle_id, 1);
    EXPECT_EQ(p.frame_number, i);
    // Y-up stream (the default --up-axis): x_W = x_M, y_W = -z_M, z_W = y_M.
    EXPECT_NEAR(p.p_WB.x, 0.1 * static_cast<double>(i), 1e-6);
    EXPECT_NEAR(p.p_WB.y, -0.5, 1e-6);
    EXPECT_NEAR(p.p_WB.z, 1.0, 1e-6);
    EXPECT_EQ(p.q_WB.w, 1.0);
    EXPECT_TRUE(p.tracking_valid);
    // Host clock, and the default 10 ms latency (a replay measures none).
    EXPECT_GE(p.header.stamp_ns, before_ns);
    EXPECT_LE(p.header.stamp_ns, after_ns);
    EXPECT_EQ(p.header.stamp_ns - p.capture_ns, 10'000'000);
  }
  ASSERT_EQ(readers.v2.poses.size(), 19u);
  EXPECT_FALSE(readers.v2.poses[3].tracking_valid);
  EXPECT_TRUE(readers.v2.poses[4].tracking_valid);
  EXPECT_NEAR(readers.v2.poses[0].p_WB.y, 2.0, 1e-6);

  const std::string out = mocap.Stdout();
  EXPECT_NE(out.find("20 frames"), std::string::npos) << out;
  EXPECT_NE(out.find("vehicle 1 (rigid body 5): 20 poses (0 untracked), 0 missing"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("vehicle 2 (rigid body 2): 19 poses (1 untracked), 1 missing"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("unknown bodies: 20"), std::string::npos) << out;
  EXPECT_NE(out.find("latency p50 n/a"), std::string::npos) << out;
}

// A port free right now on 127.0.0.1 (the kernel's pick, then released).
std::uint16_t FreeUdpPort() {
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  close(fd);
  return ntohs(a.sin_port);
}

TEST(MocapRun, LiveUnicastFramesThenSigterm) {
  const dds_domainid_t domain = TestDomain(kLiveOffset);
  const std::uint16_t port = FreeUdpPort();
  Readers readers(domain);
  // The server clock at 1 MHz: each frame's system latency is 6.5 ms.
  MocapProcess mocap({"--swarm", kSwarm, "--unicast", "--local-ip", "127.0.0.1", "--data-port",
                      std::to_string(port), "--natnet-version", "4.1", "--clock-hz", "1000000",
                      "--up-axis", "z", "--mode", "lockstep", "--domain", std::to_string(domain),
                      "--wait-readers", "20"},
                     std::string(SBLIMP_NATNET_WORK_DIR) + "/live_run.out");
  ASSERT_TRUE(mocap.spawned());
  // Its writers are up, so its socket is bound (it opens that first). Our
  // side of discovery may finish before its side: --wait-readers holds its
  // receive loop (the datagrams wait in the socket) until it sees us.
  ASSERT_TRUE(WaitUntil(
      [&] {
        return readers.v1.ticks.matched_writers() > 0 && readers.v1.mocap.matched_writers() > 0 &&
               readers.v2.ticks.matched_writers() > 0 && readers.v2.mocap.matched_writers() > 0;
      },
      20s));

  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  to.sin_port = htons(port);
  constexpr int kFrames = 10;
  for (int i = 0; i < kFrames; ++i) {
    natnet::testing::WireFrame f;
    f.frame_number = 1000 + i;
    f.timestamp_s = 100.0 + 0.01 * i;
    f.mid_exposure = 1000;
    f.data_received = 5000;
    f.transmit = 7500;
    natnet::testing::WireRigidBody b5;
    b5.id = 5;
    b5.x = static_cast<float>(i);
    b5.z = 1;
    natnet::testing::WireRigidBody b2;
    b2.id = 2;
    if (i == 4) b2.x = std::numeric_limits<float>::quiet_NaN();  // rejected
    natnet::testing::WireRigidBody b6;  // the virtual vehicle's id: no one's here
    b6.id = 6;
    f.rigid_bodies = {b5, b2, b6};
    const auto w = natnet::testing::WriteFrame(f, true);
    ASSERT_EQ(sendto(fd, w.bytes.data(), w.bytes.size(), 0, reinterpret_cast<sockaddr*>(&to),
                     sizeof to),
              static_cast<ssize_t>(w.bytes.size()));
    // A cut frame between frames is counted, not fatal.
    if (i == 2) {
      const std::uint8_t cut[] = {7, 0, 4, 0, 1, 0, 0, 0};
      sendto(fd, cut, sizeof cut, 0, reinterpret_cast<sockaddr*>(&to), sizeof to);
    }
    std::this_thread::sleep_for(10ms);
  }
  close(fd);
  ASSERT_TRUE(WaitUntil([&] {
    readers.Drain();
    return readers.v1.tick_copies.size() >= kFrames && readers.v2.tick_copies.size() >= kFrames;
  })) << "v1 " << readers.v1.tick_copies.size() << " v2 " << readers.v2.tick_copies.size();
  mocap.Terminate();
  ASSERT_EQ(mocap.Wait(20s), 0) << mocap.Stdout();
  readers.Drain();

  // The first period is the 120 Hz default, then the frames' 10 ms steps.
  ExpectPoseThenTick(readers.v1, kFrames, 8'333'333, 10'000'000);
  ExpectPoseThenTick(readers.v2, kFrames, 8'333'333, 10'000'000, 4);
  ASSERT_EQ(readers.v1.poses.size(), static_cast<std::size_t>(kFrames));
  for (int i = 0; i < kFrames; ++i) {
    const sblimp_MocapPose& p = readers.v1.poses[static_cast<std::size_t>(i)];
    EXPECT_EQ(p.frame_number, static_cast<std::uint32_t>(1000 + i));
    EXPECT_EQ(p.p_WB.x, static_cast<double>(i));
    EXPECT_EQ(p.p_WB.z, 1.0);  // z-up stream: W = M
    EXPECT_EQ(p.header.stamp_ns - p.capture_ns, 6'500'000);  // measured, not assumed
  }
  const std::string out = mocap.Stdout();
  EXPECT_NE(out.find("10 frames"), std::string::npos) << out;
  EXPECT_NE(out.find("rejects: 1 (non-finite 1"), std::string::npos) << out;
  EXPECT_NE(out.find("unknown bodies: 10"), std::string::npos) << out;
  EXPECT_TRUE(readers.v6.tick_copies.empty());
  EXPECT_NE(out.find("latency p50 6.500 ms, p99 6.500 ms"), std::string::npos) << out;
  EXPECT_NE(out.find("undecodable frames 1"), std::string::npos) << out;
}

TEST(MocapRun, AsksTheServerForItsVersionAndClock) {
  const dds_domainid_t domain = TestDomain(kServerOffset);
  // The test plays Motive: a command socket on 127.0.0.1.
  const int server = socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(bind(server, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  socklen_t len = sizeof addr;
  getsockname(server, reinterpret_cast<sockaddr*>(&addr), &len);
  timeval tv{20, 0};
  setsockopt(server, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);

  Readers readers(domain);
  // No --natnet-version: the frames' layout comes from NAT_SERVERINFO.
  MocapProcess mocap({"--swarm", kSwarm, "--unicast", "--local-ip", "127.0.0.1", "--data-port",
                      std::to_string(FreeUdpPort()), "--server", "127.0.0.1", "--command-port",
                      std::to_string(ntohs(addr.sin_port)), "--up-axis", "z", "--mode",
                      "lockstep", "--domain", std::to_string(domain), "--wait-readers", "20"},
                     std::string(SBLIMP_NATNET_WORK_DIR) + "/server_run.out");
  ASSERT_TRUE(mocap.spawned());

  // NAT_CONNECT ("Ping") from its command socket.
  std::uint8_t connect[64] = {};
  sockaddr_in client{};
  socklen_t client_len = sizeof client;
  const ssize_t n = recvfrom(server, connect, sizeof connect, 0,
                             reinterpret_cast<sockaddr*>(&client), &client_len);
  ASSERT_EQ(n, 9);
  EXPECT_EQ(connect[0], 0);  // NAT_CONNECT
  EXPECT_EQ(connect[4], 'P');

  // SERVERINFO (NatNet 4.1, 10 MHz clock), then frames, in order on the
  // one socket: a unicast server may send frames to the command socket.
  natnet::testing::WireServerInfo info;
  info.clock_hz = 10'000'000;
  info.multicast = 0;
  const std::vector<std::uint8_t> reply = natnet::testing::WriteServerInfo(info);
  sendto(server, reply.data(), reply.size(), 0, reinterpret_cast<sockaddr*>(&client), client_len);
  constexpr int kFrames = 5;
  for (int i = 0; i < kFrames; ++i) {
    natnet::testing::WireFrame f;
    f.frame_number = i;
    f.timestamp_s = 1.0 + 0.005 * i;
    f.mid_exposure = 1000;
    f.data_received = 5000;
    f.transmit = 7500;  // 6500 ticks at 10 MHz: 0.65 ms
    natnet::testing::WireRigidBody b5;
    b5.id = 5;
    natnet::testing::WireRigidBody b2;
    b2.id = 2;
    f.rigid_bodies = {b5, b2};
    const auto w = natnet::testing::WriteFrame(f, true);
    sendto(server, w.bytes.data(), w.bytes.size(), 0, reinterpret_cast<sockaddr*>(&client),
           client_len);
  }
  ASSERT_TRUE(WaitUntil([&] {
    readers.Drain();
    return readers.v1.tick_copies.size() >= kFrames && readers.v2.tick_copies.size() >= kFrames;
  })) << "v1 " << readers.v1.tick_copies.size() << " v2 " << readers.v2.tick_copies.size();
  mocap.Terminate();
  ASSERT_EQ(mocap.Wait(20s), 0) << mocap.Stdout();
  close(server);
  readers.Drain();

  ExpectPoseThenTick(readers.v1, kFrames, 8'333'333, 5'000'000);
  ExpectPoseThenTick(readers.v2, kFrames, 8'333'333, 5'000'000);
  for (const sblimp_MocapPose& p : readers.v1.poses)
    EXPECT_EQ(p.header.stamp_ns - p.capture_ns, 650'000);
  const std::string out = mocap.Stdout();
  EXPECT_NE(out.find("latency p50 0.650 ms"), std::string::npos) << out;
  EXPECT_NE(out.find("server info 1"), std::string::npos) << out;
  EXPECT_NE(out.find("frames before the version was known 0"), std::string::npos) << out;
}

}  // namespace
}  // namespace sblimp
