#pragma once
/// @file
/// One run per DDS domain. A run (sblimp-launch and the processes it
/// starts, or a world started alone) claims its domain: a SimStatus writer
/// in partition kClaimPartition that never writes, whose user data is the
/// claim, "sblimp-claim START_NS PID PROGRAM". Every world also writes
/// SimStatus in "swarm". DomainClaim lists the other runs on the domain
/// from discovery alone: each participant but its own with a SimStatus
/// writer in either partition, and its claim if it has one.
///
/// Who stays is decided the same way on every side, so of two runs started
/// at the same moment exactly one refuses: the older claim stays (START_NS,
/// then PID); a world with no claim (an older binary) counts as older than
/// any claim. The processes of one run share its claim (the launcher hands
/// it to its children in $SBLIMP_RUN_CLAIM): a launcher and its world are
/// one run, not rivals.
///
/// Discovery takes time: a run that looks for rivals before it starts
/// waits kClaimWindow for them, and keeps looking while it runs (a dead
/// run stays listed until its lease ends, 5 s with loopback.xml).

#include <dds/dds.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "sblimp/dds/entity.h"
#include "sblimp/dds/reader.h"
#include "sblimp/dds/topics.h"
#include "sblimp/dds/writer.h"

namespace sblimp::dds {

/// Partition of the claims; no one reads data there.
inline constexpr const char* kClaimPartition = "sblimp-claim";
/// The environment variable that carries a run's claim to its processes.
inline constexpr const char* kRunClaimEnv = "SBLIMP_RUN_CLAIM";
/// How long a run looks for rivals before it starts: loopback discovery
/// takes 10-60 ms here, idle or busy.
inline constexpr std::chrono::milliseconds kClaimWindow{600};

struct RunClaim {
  std::int64_t start_ns = 0;  ///< [ns] wall clock (CLOCK_REALTIME) when made
  std::int64_t pid = 0;       ///< of the process that made it
  std::string program;        ///< e.g. "sblimp-launch", "sblimp-sim"

  /// "START_NS PID PROGRAM", what Parse reads.
  std::string Text() const;
  static std::optional<RunClaim> Parse(std::string_view text);
  /// Made by this process, now.
  static RunClaim New(const std::string& program);
  /// $SBLIMP_RUN_CLAIM, or none (unset or malformed).
  static std::optional<RunClaim> FromEnvironment();
  /// One run: the same maker and time (the program may differ).
  bool SameRun(const RunClaim& other) const noexcept {
    return start_ns == other.start_ns && pid == other.pid;
  }
  bool OlderThan(const RunClaim& other) const noexcept {
    return start_ns != other.start_ns ? start_ns < other.start_ns : pid < other.pid;
  }
};

/// Another run on the domain, as discovery shows it.
struct Rival {
  dds_guid_t participant{};
  std::optional<RunClaim> claim;  ///< none: a world without a claim
  /// E.g. "sblimp-launch pid 4242, started 20:03:05".
  std::string Describe() const;
};

class DomainClaim {
 public:
  /// Claims `participant`'s domain for `claim`'s run. Throws Error.
  DomainClaim(const Participant& participant, RunClaim claim);
  const RunClaim& claim() const noexcept { return claim_; }
  int domain() const noexcept { return domain_; }
  /// The other runs seen right now.
  std::vector<Rival> Rivals() const;
  /// A rival that stays over this run (an older claim, or, unless
  /// `unclaimed_wins` is false, a world without one), if any is seen now.
  std::optional<Rival> Winner(bool unclaimed_wins = true) const;
  /// Winner(), polled for up to `window` (or until `stop`); the first one seen.
  std::optional<Rival> WaitForWinner(std::chrono::milliseconds window,
                                     const std::atomic<bool>* stop = nullptr) const;

 private:
  int domain_;
  dds_guid_t self_{};
  RunClaim claim_;
  Topic<sblimp_SimStatus> topic_;
  Publisher claim_publisher_;
  Writer<sblimp_SimStatus> claim_writer_;
  Subscriber subscriber_;
  Reader<sblimp_SimStatus> reader_;
};

/// The refusal, naming the domain, the run that holds it and the way out.
std::string DomainTakenMessage(int domain, const Rival& holder);

/// A process refused to run because its domain holds another run
/// (sblimp-sim and sblimp-agent exit with code 2).
class DomainConflict : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace sblimp::dds
