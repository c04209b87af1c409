#pragma once
/// @file
/// Connection: what cflib's Crazyflie class does once a link is open, over
/// any link::CrtpLink (Crazyradio or UDP/CrazySim).
///
/// The caller (the bridge's per-link thread) calls Poll(now_ns) in a loop,
/// at least every 5 ms, with its own steady clock. Poll never blocks for
/// more than a few ms: it waits on the link at most options.receive_wait_ms
/// per Receive and drains at most options.max_packets_per_poll packets.
/// Nothing here reads a clock (see set_clock() for the one exception).
///
/// State machine
///   kConnecting  link open; in order: protocol version probe (platform port
///                13 ch 1, resent every request_timeout_ms, request_retries
///                times), log TOC info then items (skipped when the TOC
///                cache holds that CRC), param TOC likewise, param writes
///                (stabilizer.controller when options.controller >= 0, then
///                options.param_writes; looked up by name, typed per the
///                TOC), log reset, then the log blocks, each created from
///                variable NAMES (ids from the TOC) and started:
///                  imu        acc.{x,y,z} g, gyro.{x,y,z} deg/s
///                  position   stateEstimate.{x,y,z} m, .{vx,vy,vz} m/s
///                  quaternion stateEstimate.{qx,qy,qz,qw}
///                  battery    pm.vbat V
///                A block whose variables are missing (or that the firmware
///                refuses: any errno but 0 / 17 EEXIST) is skipped with a
///                reason in status().warnings; the rest go on.
///   kConnected   LogData is decoded into ImuSample / EstimateSample /
///                BatterySample callbacks (called from inside Poll). The
///                setpoint given to SendSetpoint is re-sent every
///                setpoint_resend_ms while it is valid. When nothing was sent
///                for keepalive_ms, a null packet goes out (on a link
///                without acks, UDP, one also goes out every 500 ms: its
///                echo measures the link). When the downlink
///                has been quiet for link_timeout_ms / 2, a protocol version
///                request goes out (a ping): its answer proves the peer
///                alive even with no log block running.
///                Note: the firmware's 5-minute power-off on battery
///                (pm_stm32f4.c) counts time since the last *setpoint*
///                (commanderGetInactivityTime), so null packets alone do not
///                hold it off; only the agent's setpoints do.
///   kLost        link->lost(), no downlink packet for link_timeout_ms, no
///                log record for log_stall_ms while blocks are active (a
///                Crazyflie that rebooted answers pings but has no blocks),
///                or a connect step out of retries: the link is closed; after
///                reconnect_backoff_ms (doubling per failed attempt up to
///                reconnect_backoff_max_ms) the factory reopens it and
///                kConnecting starts again (TOCs then come from the cache).
///
/// Not thread-safe: Poll, the Send* calls and status() belong to one thread.

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "sblimp/connection/toc.h"
#include "sblimp/crtp/messages.h"
#include "sblimp/link/crtp_link.h"
#include "sblimp/link/uri.h"

namespace sblimp::connection {

enum class State : std::uint8_t { kConnecting, kConnected, kLost };
const char* ToString(State state);  ///< "connecting" / "connected" / "lost"

/// Every knob of a Connection. Validate() before use; the Connection
/// constructor throws std::invalid_argument with Validate()'s text.
struct ConnectionOptions {
  /// stabilizer.controller written while connecting; -1 leaves it alone.
  /// Range -1..5 (0 auto, 1 PID, 2 Mellinger, 3 INDI, 4 Brescianini, 5 Lee).
  int controller = -1;
  /// Further params written after the controller, in order: ("group.name",
  /// value). The value is converted to the TOC's type (integers must be whole
  /// and fit). A missing or read-only name is a warning, not a failure.
  std::vector<std::pair<std::string, double>> param_writes;

  /// Log block periods, ms. Range 10..2550; sent as period_ms / 10
  /// (truncated, as cflib does).
  int imu_period_ms = 10;
  int estimate_period_ms = 50;  ///< position and quaternion blocks
  int battery_period_ms = 500;
  bool log_imu = true;       ///< create the imu block
  bool log_estimate = true;  ///< create the position and quaternion blocks
  bool log_battery = true;   ///< create the battery block

  /// Re-send period of a valid setpoint, ms. Range 10..450: it must stay
  /// under the firmware's 500 ms setpoint watchdog.
  int setpoint_resend_ms = 100;
  /// Idle time after which a null packet is sent, ms. Range 10..60000.
  int keepalive_ms = 250;
  /// No downlink packet for this long = lost, ms. Range 50..600000.
  int link_timeout_ms = 1000;
  /// Connected with log blocks active but no log record for this long =
  /// lost, ms (a reboot drops the blocks while the link still answers);
  /// 0 = off. Range 0..600000, and (when on) at least twice the longest
  /// enabled block period, so a slow block is not taken for a stall.
  int log_stall_ms = 1000;
  /// First wait before reopening a lost link, ms; doubles per failed
  /// attempt up to reconnect_backoff_max_ms. Range 0..600000.
  int reconnect_backoff_ms = 500;
  /// Longest wait between reopen attempts, ms. Range reconnect_backoff_ms..600000.
  int reconnect_backoff_max_ms = 4000;
  /// Wait for a reply before re-sending a request, ms (cflib: 200).
  /// Range 5..10000.
  int request_timeout_ms = 200;
  /// Re-sends of one request before the connect attempt counts as failed.
  /// Range 0..1000.
  int request_retries = 10;
  /// Longest single wait on the link inside Poll, ms. Range 0..5.
  int receive_wait_ms = 1;
  /// Most downlink packets handled per Poll. Range 1..10000.
  int max_packets_per_poll = 16;
  /// With set_clock(): Poll stops draining the link after this long, ms.
  /// Range 1..100.
  int poll_budget_ms = 3;

  /// Use the on-disk TOC cache.
  bool toc_cache = true;
  /// Cache directory; "" = DefaultTocCacheDir().
  std::string toc_cache_dir;

  /// "" when every field is in range, else "field_name: what is wrong".
  std::string Validate() const;
};

/// One imu block record. firmware_ms in every sample is the firmware's
/// 24-bit ms tick unwrapped to 64 bits; the unwrapping restarts with each
/// connection (the vehicle may have rebooted).
struct ImuSample {
  std::int64_t firmware_ms = 0;     ///< firmware tick, ms, unwrapped
  std::array<float, 3> accel_g{};   ///< acc.{x,y,z}, g, body frame
  std::array<float, 3> gyro_dps{};  ///< gyro.{x,y,z}, deg/s, body frame
  std::int64_t host_ns = 0;         ///< now_ns of the Poll that received it
};

/// The firmware's state estimate. Emitted when a quaternion block record
/// arrives, paired with the latest position block record; when only one of
/// the two blocks is running it is emitted on that block alone.
struct EstimateSample {
  std::int64_t firmware_ms = 0;             ///< of the record that triggered it
  std::array<float, 3> p_m{};               ///< stateEstimate.{x,y,z}, m, world
  std::array<float, 3> v_mps{};             ///< stateEstimate.{vx,vy,vz}, m/s, world
  std::array<float, 4> q_xyzw{0, 0, 0, 1};  ///< stateEstimate.{qx,qy,qz,qw}
  bool has_position = false;                ///< p_m/v_mps hold a received record
  bool has_quaternion = false;              ///< q_xyzw holds a received record
  std::int64_t position_firmware_ms = 0;    ///< firmware tick of the position record used
  std::int64_t host_ns = 0;
};

struct BatterySample {
  std::int64_t firmware_ms = 0;
  float vbat_V = 0;  ///< pm.vbat, volts
  std::int64_t host_ns = 0;
};

struct TocStatus {
  bool known = false;       ///< the TOC is complete for this connection
  std::uint16_t count = 0;  ///< items, per TOC info
  std::uint32_t crc = 0;
  bool from_cache = false;            ///< loaded from the cache, no items downloaded
  std::uint32_t items_requested = 0;  ///< item requests sent (re-sends included), this connection
};

struct BlockStatus {
  std::string name;  ///< "imu", "position", "quaternion", "battery"
  std::uint8_t block_id = 0;
  int period_ms = 0;
  bool active = false;      ///< created and started
  std::string reason;       ///< why not active ("" when active)
  std::uint64_t packets = 0;  ///< LogData records received, all connections
};

/// Cumulative over the Connection's life (all reconnects).
struct ConnectionCounters {
  std::uint64_t setpoints_sent = 0;     ///< SendSetpoint calls that sent
  std::uint64_t setpoint_resends = 0;   ///< re-sends by Poll while valid
  std::uint64_t setpoints_rejected = 0; ///< SendSetpoint/SendNow refused (encode error, no link)
  std::uint64_t sent_now = 0;           ///< SendNow / SendEmergencyStop packets
  std::uint64_t estop_resends = 0;      ///< e-stop packets Poll repeated on a link without acks
  std::uint64_t stops_sent = 0;         ///< StopMotors packets (the destructor's included)
  std::uint64_t keepalives = 0;         ///< null packets
  std::uint64_t echo_probes = 0;        ///< null packets sent on a link without acks to measure it
  std::uint64_t pings = 0;              ///< version requests sent because the downlink was quiet
  std::uint64_t log_packets = 0;        ///< LogData records decoded into samples
  std::uint64_t decode_errors = 0;      ///< downlink packets the codec (or a block layout) refused
  std::uint64_t ignored_packets = 0;    ///< well-formed downlink packets nobody waited for
  std::uint64_t send_errors = 0;        ///< Send() returned kError
  std::uint64_t request_resends = 0;    ///< connect-sequence requests re-sent after a timeout
  std::uint64_t connects = 0;           ///< times kConnected was reached
  std::uint64_t reconnect_attempts = 0; ///< factory calls after a loss or a failed open
  std::uint64_t reconnects = 0;         ///< times kConnected was reached again after a loss
  std::uint64_t log_stalls = 0;         ///< losses declared because log records stopped
};

/// What LinkQuality::ack_rate counts.
enum class AckSource : std::uint8_t {
  kNone,        ///< nothing measurable (ack_rate -1)
  kRadioAcks,   ///< the radio's per-transmission acks
  kNullEchoes,  ///< UDP: null packets the peer echoed (CrazySim's plugin does)
};

struct LinkQuality {
  /// Over the last full second of LinkCounters snapshots: a radio's
  /// d(acked)/d(attempts); over UDP, which has no acks, the share of null
  /// packets echoed (the Connection sends one every 500 ms there), once the
  /// peer has echoed at all. -1 when it cannot be measured: before the
  /// link's first second, nothing sent, or a UDP peer that never echoes.
  double ack_rate = -1;
  AckSource ack_source = AckSource::kNone;
  /// UDP: round trip of the last echoed null packet, s; -1 = none.
  double echo_rtt_s = -1;
  /// Uplink packets sent and downlink packets received per second, over
  /// the same window (echoes not counted). 0 before the first second.
  double tx_packets_per_s = 0;
  double rx_packets_per_s = 0;
  std::uint64_t retries = 0;        ///< link resends (attempts - packets_sent), cumulative, this link
  std::uint64_t retries_last_s = 0; ///< of which in the last full second
  std::uint64_t send_failures = 0;  ///< this link
  /// Round trip of the last request/reply pair (probe, TOC, param, log
  /// control, ping) that was answered without a re-send, seconds; -1 = none.
  double rtt_s = -1;
  link::LinkCounters counters;  ///< latest snapshot of the current link
};

struct Status {
  State state = State::kLost;
  int protocol_version = -1;  ///< -1 until probed (this connection)
  std::string uri;            ///< the current (or last) link's URI
  std::string reason;         ///< what is happening / why the state changed
  std::vector<std::string> warnings;  ///< skipped blocks, params not written
  TocStatus log_toc;
  TocStatus param_toc;
  std::vector<BlockStatus> blocks;
  int blocks_active = 0;
  ConnectionCounters counters;
  LinkQuality link;
  std::int64_t last_downlink_ns = 0;  ///< now_ns when the last downlink packet came
  std::string last_decode_error;      ///< the codec's reason for the last decode error
};

class Connection {
 public:
  using LinkFactory = std::function<link::OpenedLink()>;
  using ImuCallback = std::function<void(const ImuSample&)>;
  using EstimateCallback = std::function<void(const EstimateSample&)>;
  using BatteryCallback = std::function<void(const BatterySample&)>;
  using ConsoleCallback = std::function<void(std::string_view text)>;
  using StateCallback = std::function<void(State state, const std::string& reason)>;
  /// A steady clock, ns (same epoch as Poll's now_ns).
  using Clock = std::function<std::int64_t()>;

  /// Opens nothing yet: the first Poll calls the factory. The state starts
  /// as kConnecting.
  Connection(ConnectionOptions options, LinkFactory factory);
  /// Starts from a link that is already open; the factory reopens it after
  /// a loss. A null link behaves like the constructor above.
  Connection(ConnectionOptions options, std::unique_ptr<link::CrtpLink> link,
             LinkFactory factory);
  ~Connection();
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  /// A factory that calls link::OpenLink(uri).
  static LinkFactory FactoryFor(link::LinkUri uri);

  /// Callbacks run inside Poll, on the caller's thread. Set before Poll.
  void set_imu_callback(ImuCallback cb);
  void set_estimate_callback(EstimateCallback cb);
  void set_battery_callback(BatteryCallback cb);
  void set_console_callback(ConsoleCallback cb);
  void set_state_callback(StateCallback cb);
  /// Optional: used only to time request/reply round trips inside one Poll.
  /// Without it, round trips are measured with Poll's now_ns (resolution:
  /// the Poll period).
  void set_clock(Clock clock);

  /// Runs the state machine once (see the file contract).
  void Poll(std::int64_t now_ns);

  /// Sends a setpoint now (encoded for the probed protocol version) and
  /// keeps re-sending it every setpoint_resend_ms until now_ns + valid_for_ns
  /// (valid_for_ns <= 0: sent once). A newer call replaces it. After it
  /// expires nothing is re-sent, so the firmware's own watchdog acts when
  /// the agent is gone. False (and nothing stored) when the protocol is not
  /// probed yet, there is no link, the message is not an uplink message, or
  /// the codec refuses it (e.g. NaN).
  bool SendSetpoint(const crtp::Message& m, std::int64_t now_ns, std::int64_t valid_for_ns);
  /// Stops re-sending the current setpoint.
  void ClearSetpoint();
  /// Motors off before letting go, as cflib's close_link does: clears the
  /// setpoint and sends one stop setpoint (generic commander type 0, `7C 00`)
  /// now. False when no link is open or the send failed. The destructor
  /// calls it when a link is open, so every way out of the process that
  /// unwinds (end of run, SIGINT/SIGTERM, an exception) stops the motors.
  /// A radio retries it until acked; over UDP (no acks) the datagram may be
  /// lost, so a caller with a clock repeats it for a while (the bridge: every
  /// 20 ms for 200 ms) before it lets go.
  bool StopMotors();
  /// Sends once, immediately (extpose, packed broadcasts, estop, ...).
  bool SendNow(const crtp::Message& m);
  /// Emergency stop for this firmware: supervisor port 9 (protocol >= 12) or
  /// the legacy localization packet; before the probe, both. Also clears
  /// the setpoint so it is not re-sent. On a link without acks (UDP), where
  /// a datagram may be lost, Poll repeats it every kEstopRepeat_ms for
  /// kEstopRepeatFor_ms; a radio retries it until acked.
  bool SendEmergencyStop();
  static constexpr int kEstopRepeat_ms = 20;
  static constexpr int kEstopRepeatFor_ms = 200;

  State state() const;
  int protocol_version() const;  ///< -1 until probed
  /// A copy of the status, with link quality as of the last Poll.
  Status status() const;
  /// The TOCs of the current connection (empty until downloaded or loaded).
  const Toc& log_toc() const;
  const Toc& param_toc() const;
  const ConnectionOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sblimp::connection
