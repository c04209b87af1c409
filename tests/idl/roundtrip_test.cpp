// Every topic type survives write -> DDS -> take with every field intact:
// two participants in one process, the writer in the type's partition.

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <tuple>
#include <type_traits>

#include "dds_test_support.h"
#include "sblimp/dds/dds.h"

namespace sblimp::dds {
namespace {

using testing::kPatience;
using testing::TakeWithin;
using testing::TestDomain;
using testing::WaitUntil;

#define SBLIMP_ALL_TOPIC_TYPES                                                                 \
  sblimp_Tick, sblimp_MocapPose, sblimp_Imu, sblimp_Battery, sblimp_RotorCommand,              \
      sblimp_VelocitySetpoint, sblimp_FullStateSetpoint, sblimp_Mission, sblimp_EmergencyStop, \
      sblimp_StateEstimate, sblimp_OnboardEstimate, sblimp_VehicleStatus, sblimp_LinkStatus,   \
      sblimp_GroundTruth, sblimp_ContactEvent, sblimp_SimStatus, sblimp_CommandAck

using AllTopicTypes = std::tuple<SBLIMP_ALL_TOPIC_TYPES>;
static_assert(std::tuple_size_v<AllTopicTypes> == 17, "one round trip per topic type");

// Position of T in AllTopicTypes: the test case's domain offset.
template <typename T, typename Tuple>
struct IndexOf;
template <typename T, typename... Rest>
struct IndexOf<T, std::tuple<T, Rest...>> : std::integral_constant<int, 0> {};
template <typename T, typename First, typename... Rest>
struct IndexOf<T, std::tuple<First, Rest...>>
    : std::integral_constant<int, 1 + IndexOf<T, std::tuple<Rest...>>::value> {};

template <typename T, typename = void>
struct HasVehicleId : std::false_type {};
template <typename T>
struct HasVehicleId<T, std::void_t<decltype(T::vehicle_id)>> : std::true_type {};

constexpr std::uint16_t kVehicle = 3;

// Gives every field a distinct, non-zero value, so a field lost on the way
// cannot compare equal by chance.
class Filler {
 public:
  double real() { return next_real_ += 1.25; }
  std::uint64_t u64() { return 0x0100000000000000ull + next_int_++; }  // high bits set
  std::int64_t i64() { return -static_cast<std::int64_t>(u64() >> 1); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(0x01000000u + next_int_++); }
  std::uint16_t u16() { return static_cast<std::uint16_t>(0x0100u + next_int_++); }

  void fill(sblimp_Header& h) { h.stamp_ns = i64(); }  // seq: set by Writer::write
  void fill(sblimp_Vec3& v) {
    v.x = real();
    v.y = real();
    v.z = real();
  }
  void fill(sblimp_Quat& q) {
    q.w = real();
    q.x = real();
    q.y = real();
    q.z = real();
  }
  template <std::size_t N>
  void fill(double (&values)[N]) {
    for (double& v : values) v = real();
  }
  template <std::size_t N>
  void fill(char (&text)[N]) {
    // The full bound, so truncation would show.
    for (std::size_t i = 0; i + 1 < N; ++i) text[i] = static_cast<char>('a' + (i + next_int_) % 26);
    text[N - 1] = '\0';
    ++next_int_;
  }

 private:
  double next_real_ = 0.5;
  std::uint64_t next_int_ = 1;
};

// Storage for sequence members of the sample being written.
sblimp_SampleRef g_sample_refs[sblimp_MAX_SAMPLES_PER_TICK];
sblimp_Waypoint g_waypoints[sblimp_MAX_WAYPOINTS];

void Fill(sblimp_Tick& s, Filler& f) {
  s.tick_index = f.u64();
  s.t_ns = f.i64();
  s.dt_ns = f.i64();
  for (std::uint32_t i = 0; i < sblimp_MAX_SAMPLES_PER_TICK; ++i) {
    g_sample_refs[i].kind = i % 2 ? sblimp_SAMPLE_KIND_BATTERY : sblimp_SAMPLE_KIND_IMU;
    g_sample_refs[i].seq = f.u64();
  }
  BorrowSequence(s.samples, g_sample_refs, sblimp_MAX_SAMPLES_PER_TICK);
}
void Fill(sblimp_MocapPose& s, Filler& f) {
  s.capture_ns = f.i64();
  s.frame_number = f.u32();
  f.fill(s.p_WB);
  f.fill(s.q_WB);
  s.tracking_valid = true;
  s.marker_error_m = f.real();
}
void Fill(sblimp_Imu& s, Filler& f) {
  f.fill(s.gyro_B);
  f.fill(s.accel_B);
}
void Fill(sblimp_Battery& s, Filler& f) {
  s.voltage_V = f.real();
  s.state_of_charge = f.real();
  s.charging = true;
}
void Fill(sblimp_RotorCommand& s, Filler& f) {
  s.tick = f.u64();
  f.fill(s.thrust_N);
  s.armed = true;
}
void Fill(sblimp_VelocitySetpoint& s, Filler& f) {
  f.fill(s.v_WB_W);
  s.yaw_rad = f.real();
  s.yaw_rate_radps = f.real();
}
void Fill(sblimp_FullStateSetpoint& s, Filler& f) {
  f.fill(s.p_WB);
  f.fill(s.v_WB_W);
  f.fill(s.a_WB_W);
  f.fill(s.q_WB);
  f.fill(s.w_WB_B);
}
void Fill(sblimp_Mission& s, Filler& f) {
  s.mission_id = f.u32();
  s.kind = sblimp_MISSION_KIND_STOP;
  f.fill(s.centre_W);
  f.fill(s.normal_W);
  s.radius_m = f.real();
  s.speed_start_mps = f.real();
  s.speed_end_mps = f.real();
  s.height_start_m = f.real();
  s.height_end_m = f.real();
  s.duration_s = f.real();
  s.yaw_rad = f.real();
  for (sblimp_Waypoint& w : g_waypoints) {
    f.fill(w.p_W);
    w.yaw_rad = f.real();
    w.hold_s = f.real();
  }
  BorrowSequence(s.waypoints, g_waypoints, sblimp_MAX_WAYPOINTS);
}
void Fill(sblimp_EmergencyStop& s, Filler& f) {
  s.engaged = true;
  f.fill(s.issuer);
  f.fill(s.reason);
}
void Fill(sblimp_CommandAck& s, Filler& f) {
  s.kind = sblimp_COMMAND_KIND_EMERGENCY_STOP;
  s.command_id = f.u32();
  s.command_stamp_ns = f.i64();
  s.applied = true;
  f.fill(s.field);
  f.fill(s.reason);
}
void Fill(sblimp_StateEstimate& s, Filler& f) {
  s.tick = f.u64();
  f.fill(s.p_WB);
  f.fill(s.v_WB_W);
  f.fill(s.q_WB);
  f.fill(s.w_WB_B);
  f.fill(s.gyro_bias_B);
  s.buoyancy_N = f.real();
  f.fill(s.covariance_diag);
  s.status = sblimp_ESTIMATOR_STATUS_DIVERGED;
}
void Fill(sblimp_OnboardEstimate& s, Filler& f) {
  s.firmware_time_ms = f.u32();
  f.fill(s.p_WB);
  f.fill(s.v_WB_W);
  f.fill(s.q_WB);
  f.fill(s.w_WB_B);
}
void Fill(sblimp_VehicleStatus& s, Filler& f) {
  s.state = sblimp_SUPERVISOR_STATE_EMERGENCY_STOP;
  s.ready = true;
  s.last_tick = f.u64();
  s.mission_id = f.u32();
  sblimp_RejectionCounters& r = s.rejections;
  r.non_finite_input = f.u32();
  r.stale_input = f.u32();
  r.out_of_range = f.u32();
  r.unknown_vehicle = f.u32();
  r.wrong_tick = f.u32();
  r.sequence_gap = f.u32();
  r.tracking_invalid = f.u32();
  r.foreign_writer = f.u32();
  r.out_of_window = f.u32();
  r.out_of_order = f.u32();
  r.duplicate = f.u32();
  r.missions_rejected = f.u32();
  for (bool& rotor : s.saturation.rotor) rotor = true;
  s.saturation.yaw_reduced = true;
  s.saturation.horizontal_force_reduced = true;
  s.saturation.vertical_force_reduced = true;
  f.fill(s.reason);
}
void Fill(sblimp_LinkStatus& s, Filler& f) {
  s.link_up = true;
  s.ack_rate = f.real();
  s.radio_acks = true;
  s.retries = f.u32();
  s.latency_s = f.real();
  s.tx_packets_per_s = f.real();
  s.rx_packets_per_s = f.real();
  s.decode_errors = f.u32();
  f.fill(s.uri);
}
void Fill(sblimp_GroundTruth& s, Filler& f) {
  f.fill(s.p_WB);
  f.fill(s.q_WB);
  f.fill(s.v_WB_W);
  f.fill(s.w_WB_B);
  f.fill(s.a_WB_W);
  f.fill(s.thrust_N);
  s.buoyancy_N = f.real();
  f.fill(s.wind_W);
}
void Fill(sblimp_ContactEvent& s, Filler& f) {
  s.contact_id = f.u64();
  s.body_a = {sblimp_BODY_KIND_VEHICLE, kVehicle};
  s.body_b = {sblimp_BODY_KIND_GROUND, f.u32()};
  f.fill(s.point_W);
  f.fill(s.normal_W);
  s.normal_speed_mps = f.real();
  s.impulse_Ns = f.real();
  s.part_a = sblimp_VEHICLE_PART_GONDOLA;
  s.part_b = sblimp_VEHICLE_PART_NONE;
}
void Fill(sblimp_SimStatus& s, Filler& f) {
  s.mode = sblimp_SIM_MODE_FREERUN;
  s.sim_time_ns = f.i64();
  s.step_count = f.u64();
  s.real_time_factor = f.real();
  s.missed_steps = f.u64();
  s.vehicle_count = f.u16();
  s.ready_count = f.u16();
  s.seed = f.u64();
  f.fill(s.world);
}

// Byte equality of two samples that both started zeroed (padding included),
// with sequence members compared by content, not by buffer address.
template <typename T>
::testing::AssertionResult SameBytes(const T& a, const T& b) {
  if (std::memcmp(&a, &b, sizeof(T)) == 0) return ::testing::AssertionSuccess();
  auto failure = ::testing::AssertionFailure();
  failure << "samples differ at byte offsets:";
  const auto* bytes_a = reinterpret_cast<const unsigned char*>(&a);
  const auto* bytes_b = reinterpret_cast<const unsigned char*>(&b);
  for (std::size_t i = 0; i < sizeof(T); ++i)
    if (bytes_a[i] != bytes_b[i])
      failure << " " << i << " (" << int{bytes_a[i]} << " vs " << int{bytes_b[i]} << ")";
  return failure;
}

template <typename T, typename Sequence>
::testing::AssertionResult SameWithSequence(const T& a, const T& b, Sequence T::*member) {
  const Sequence& seq_a = a.*member;
  const Sequence& seq_b = b.*member;
  if (seq_a._length != seq_b._length)
    return ::testing::AssertionFailure()
           << "sequence length " << seq_a._length << " vs " << seq_b._length;
  if (std::memcmp(seq_a._buffer, seq_b._buffer, seq_a._length * sizeof(*seq_a._buffer)) != 0)
    return ::testing::AssertionFailure() << "sequence elements differ";
  T copy_a, copy_b;
  std::memcpy(&copy_a, &a, sizeof(T));
  std::memcpy(&copy_b, &b, sizeof(T));
  std::memset(&(copy_a.*member), 0, sizeof(Sequence));
  std::memset(&(copy_b.*member), 0, sizeof(Sequence));
  return SameBytes(copy_a, copy_b);
}

template <typename T>
::testing::AssertionResult SameSample(const T& a, const T& b) {
  return SameBytes(a, b);
}
::testing::AssertionResult SameSample(const sblimp_Tick& a, const sblimp_Tick& b) {
  return SameWithSequence(a, b, &sblimp_Tick::samples);
}
::testing::AssertionResult SameSample(const sblimp_Mission& a, const sblimp_Mission& b) {
  return SameWithSequence(a, b, &sblimp_Mission::waypoints);
}

template <typename T>
class RoundTrip : public ::testing::Test {};

using TopicTypes = ::testing::Types<SBLIMP_ALL_TOPIC_TYPES>;
TYPED_TEST_SUITE(RoundTrip, TopicTypes);

TYPED_TEST(RoundTrip, EveryFieldSurvives) {
  using T = TypeParam;
  const dds_domainid_t domain = TestDomain(IndexOf<T, AllTopicTypes>::value);
  const std::string partition =
      HasVehicleId<T>::value ? VehiclePartition(kVehicle) : kSwarmPartition;
  // Lockstep: the reliable variant of every profile, so one write is enough.
  const Qos qos = TopicQos<T>(RunMode::kLockstep);

  Participant writer_side(domain);
  Participant reader_side(domain);
  Topic<T> writer_topic(writer_side);
  Topic<T> reader_topic(reader_side);
  Publisher publisher(writer_side, partition);
  Subscriber subscriber(reader_side, partition);
  Writer<T> writer(publisher, writer_topic, qos);
  Reader<T> reader(subscriber, reader_topic, qos);
  ASSERT_TRUE(WaitUntil([&] { return writer.matched_readers() == 1; }))
      << "no discovery within " << kPatience.count() << " s";

  T sent;
  std::memset(&sent, 0, sizeof sent);  // padding too, for the byte comparison
  Filler filler;
  filler.fill(sent.header);
  if constexpr (HasVehicleId<T>::value) sent.vehicle_id = kVehicle;
  Fill(sent, filler);
  ASSERT_EQ(writer.write(sent), DDS_RETCODE_OK);
  EXPECT_EQ(sent.header.seq, 1u) << "the writer stamps its first sample 1";

  SampleBuffer<T> received(4);
  ASSERT_EQ(TakeWithin(reader_side, reader, received), 1u);
  EXPECT_EQ(received[0].header.seq, 1u);
  EXPECT_EQ(received[0].header.stamp_ns, sent.header.stamp_ns);
  EXPECT_TRUE(received.info(0).valid_data);
  EXPECT_TRUE(SameSample(sent, received[0]));
}

}  // namespace
}  // namespace sblimp::dds
