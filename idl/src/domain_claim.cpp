#include "sblimp/dds/domain_claim.h"

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <sstream>
#include <thread>

namespace sblimp::dds {
namespace {

constexpr std::string_view kTag = "sblimp-claim ";

// Every SimStatus writer matches: best effort and volatile ask the least.
Qos ListenerQos() {
  Qos q = TopicQos<sblimp_SimStatus>(RunMode::kLockstep);
  dds_qset_reliability(q.get(), DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_durability(q.get(), DDS_DURABILITY_VOLATILE);
  return q;
}

Qos ClaimQos(const RunClaim& claim) {
  Qos q = TopicQos<sblimp_SimStatus>(RunMode::kLockstep);
  const std::string data = std::string(kTag) + claim.Text();
  dds_qset_userdata(q.get(), data.data(), data.size());
  return q;
}

dds_guid_t ParticipantGuid(const Participant& p) {
  dds_guid_t guid{};
  CheckReturn(dds_get_guid(p.handle(), &guid), "dds_get_guid");
  return guid;
}

bool SameGuid(const dds_guid_t& a, const dds_guid_t& b) {
  return std::memcmp(a.v, b.v, sizeof a.v) == 0;
}

}  // namespace

std::string RunClaim::Text() const {
  return std::to_string(start_ns) + " " + std::to_string(pid) + " " + program;
}

std::optional<RunClaim> RunClaim::Parse(std::string_view text) {
  std::istringstream in{std::string(text)};
  RunClaim c;
  if (!(in >> c.start_ns >> c.pid >> c.program) || c.start_ns <= 0 || c.pid <= 0)
    return std::nullopt;
  return c;
}

RunClaim RunClaim::New(const std::string& program) {
  timespec now{};
  ::clock_gettime(CLOCK_REALTIME, &now);
  RunClaim c;
  c.start_ns = static_cast<std::int64_t>(now.tv_sec) * 1'000'000'000 + now.tv_nsec;
  c.pid = ::getpid();
  c.program = program;
  return c;
}

std::optional<RunClaim> RunClaim::FromEnvironment() {
  const char* text = std::getenv(kRunClaimEnv);
  return text == nullptr ? std::nullopt : Parse(text);
}

std::string Rival::Describe() const {
  if (!claim) return "a world that does not say when it started";
  char when[16] = "?";
  const std::time_t t = static_cast<std::time_t>(claim->start_ns / 1'000'000'000);
  std::tm local{};
  if (::localtime_r(&t, &local) != nullptr) std::strftime(when, sizeof when, "%H:%M:%S", &local);
  return claim->program + " pid " + std::to_string(claim->pid) + ", started " + when;
}

DomainClaim::DomainClaim(const Participant& participant, RunClaim claim)
    : domain_(static_cast<int>(participant.domain())),
      self_(ParticipantGuid(participant)),
      claim_(std::move(claim)),
      topic_(participant),
      claim_publisher_(participant, kClaimPartition),
      claim_writer_(claim_publisher_, topic_, ClaimQos(claim_)),
      subscriber_(participant, std::vector<std::string>{kClaimPartition, kSwarmPartition}),
      reader_(subscriber_, topic_, ListenerQos()) {}

std::vector<Rival> DomainClaim::Rivals() const {
  std::vector<dds_instance_handle_t> handles(
      static_cast<std::size_t>(std::max(reader_.matched_writers(), 0)) + 8);
  const dds_return_t n = dds_get_matched_publications(reader_.handle(), handles.data(), handles.size());
  std::vector<Rival> rivals;
  for (std::size_t i = 0; i < std::min(static_cast<std::size_t>(std::max(n, 0)), handles.size()); ++i) {
    dds_builtintopic_endpoint_t* e = dds_get_matched_publication_data(reader_.handle(), handles[i]);
    if (e == nullptr) continue;  // unmatched meanwhile
    std::optional<RunClaim> claim;
    void* data = nullptr;
    size_t size = 0;
    if (e->qos != nullptr && dds_qget_userdata(e->qos, &data, &size) && data != nullptr) {
      const std::string_view text(static_cast<const char*>(data), size);
      if (text.substr(0, kTag.size()) == kTag) claim = RunClaim::Parse(text.substr(kTag.size()));
      dds_free(data);
    }
    const dds_guid_t who = e->participant_key;
    dds_builtintopic_free_endpoint(e);
    if (SameGuid(who, self_)) continue;
    // One entry per participant: its claim writer and its world's writer.
    auto it = std::find_if(rivals.begin(), rivals.end(),
                           [&](const Rival& r) { return SameGuid(r.participant, who); });
    if (it == rivals.end()) it = rivals.insert(rivals.end(), Rival{who, std::nullopt});
    if (claim) it->claim = claim;
  }
  rivals.erase(std::remove_if(rivals.begin(), rivals.end(),
                              [&](const Rival& r) { return r.claim && r.claim->SameRun(claim_); }),
               rivals.end());
  return rivals;
}

std::optional<Rival> DomainClaim::Winner(bool unclaimed_wins) const {
  for (const Rival& r : Rivals())
    if ((!r.claim && unclaimed_wins) || (r.claim && r.claim->OlderThan(claim_))) return r;
  return std::nullopt;
}

std::optional<Rival> DomainClaim::WaitForWinner(std::chrono::milliseconds window,
                                                const std::atomic<bool>* stop) const {
  const auto deadline = std::chrono::steady_clock::now() + window;
  while (true) {
    if (auto w = Winner()) return w;
    if (std::chrono::steady_clock::now() >= deadline || (stop != nullptr && stop->load()))
      return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

std::string DomainTakenMessage(int domain, const Rival& holder) {
  return "DDS domain " + std::to_string(domain) + " already has a run (" + holder.Describe() +
         "), and two runs on one domain mix their vehicles: give this run a domain of its own "
         "with --domain N (0..232) or $SBLIMP_DOMAIN";
}

}  // namespace sblimp::dds
