#pragma once
/// @file
/// Entity ownership, the participant, and the publisher/subscriber that
/// carry partitions.
///
/// Contract of every class in sblimp::dds:
/// - It owns one Cyclone DDS entity; the destructor calls dds_delete, which
///   also deletes the entity's children. Objects are move-only; a moved-from
///   object owns nothing.
/// - Construction either succeeds or throws sblimp::dds::Error (a
///   std::runtime_error whose text includes dds_strretcode). Hot-path calls
///   (write, take, wait) return a dds_return_t instead of throwing.
/// - Destroy children before their parent (declare the Participant first).
///   If a parent goes first, the child's later dds_delete fails harmlessly.

#include <dds/dds.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace sblimp::dds {

/// A dds_* call failed while building an entity.
class Error : public std::runtime_error {
 public:
  Error(const std::string& what, dds_return_t code);
  /// The DDS_RETCODE_* of the failed call (negative).
  dds_return_t code() const noexcept { return code_; }

 private:
  dds_return_t code_;
};

/// Returns `result` when it is a valid entity handle or a non-negative
/// return code; throws Error naming `what` otherwise.
dds_entity_t CheckEntity(dds_entity_t result, const char* what);
void CheckReturn(dds_return_t result, const char* what);

/// Owns one DDS entity handle (0 = none) and deletes it on destruction.
class Entity {
 public:
  Entity() noexcept = default;
  /// Takes ownership of `handle` (> 0).
  explicit Entity(dds_entity_t handle) noexcept : handle_(handle) {}
  ~Entity() { reset(); }

  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  Entity(Entity&& other) noexcept : handle_(other.release()) {}
  Entity& operator=(Entity&& other) noexcept;

  dds_entity_t get() const noexcept { return handle_; }
  explicit operator bool() const noexcept { return handle_ > 0; }
  /// Deletes the entity (and its children) now; owns nothing afterwards.
  void reset() noexcept;
  /// Gives up ownership without deleting.
  dds_entity_t release() noexcept;

 private:
  dds_entity_t handle_ = 0;
};

/// Batches small writes of every writer in this process into fewer
/// packets (Cyclone's Internal/WriteBatch, process-wide): a write is then
/// sent only when its writer's batch is full or Writer::flush() is called,
/// so a process that enables it must flush every writer after each round
/// of writes (sblimp-sim does, once per vehicle per tick).
void SetWriteBatching(bool enable) noexcept;

/// The domain a process joins unless told otherwise: $SBLIMP_DOMAIN, or 0
/// when unset (the --domain default of sblimp-sim, -agent and -launch).
int DefaultDomain() noexcept;

/// The partition of one vehicle's samples: "v<id>", e.g. "v3".
std::string VehiclePartition(std::uint16_t vehicle_id);
/// Subscriber partition that matches every partition (each vehicle's,
/// "swarm" and the default one): for swarm-wide readers such as the
/// recorder, the launcher and echo.
inline constexpr const char* kAllPartitions = "*";
/// Partition of the samples that belong to no one vehicle (EmergencyStop,
/// SimStatus).
inline constexpr const char* kSwarmPartition = "swarm";

/// A domain participant: the root of a process's DDS entities.
class Participant {
 public:
  /// Joins `domain` (0..232), configured by CYCLONEDDS_URI if set.
  explicit Participant(dds_domainid_t domain);
  dds_entity_t handle() const noexcept { return entity_.get(); }
  dds_domainid_t domain() const noexcept { return domain_; }

 private:
  Entity entity_;
  dds_domainid_t domain_;
};

/// A publisher in one partition. A process writing for many vehicles holds
/// one Publisher (and its writers) per vehicle partition.
class Publisher {
 public:
  /// `partition` "" is the default partition.
  Publisher(const Participant& participant, std::string_view partition);
  dds_entity_t handle() const noexcept { return entity_.get(); }

 private:
  Entity entity_;
};

/// A subscriber in one or more partitions; names may hold the wildcards
/// '*' and '?' ("v?" matches v0..v9).
class Subscriber {
 public:
  Subscriber(const Participant& participant, std::string_view partition);
  /// E.g. {VehiclePartition(3), kSwarmPartition} for vehicle 3's agent.
  Subscriber(const Participant& participant, const std::vector<std::string>& partitions);
  dds_entity_t handle() const noexcept { return entity_.get(); }

 private:
  Entity entity_;
};

/// Whether `list` holds the participant (or endpoint) GUID `key`.
inline bool ContainsGuid(const std::vector<dds_guid_t>& list, const dds_guid_t& key) {
  return std::any_of(list.begin(), list.end(), [&](const dds_guid_t& g) {
    return std::memcmp(g.v, key.v, sizeof g.v) == 0;
  });
}

namespace detail {
/// The participants of the endpoints matched to `entity` right now, via
/// Cyclone's list call (dds_get_matched_publications/subscriptions) and
/// data call (..._publication_data/subscription_data); `matched` sizes the
/// list (the matched status' count, which may grow meanwhile).
template <typename List, typename Data>
std::vector<dds_guid_t> MatchedParticipants(dds_entity_t entity, std::int32_t matched, List list,
                                            Data data) {
  std::vector<dds_instance_handle_t> handles(static_cast<std::size_t>(std::max(matched, 0)) + 4);
  const dds_return_t n = list(entity, handles.data(), handles.size());
  const auto listed = std::min(static_cast<std::size_t>(std::max(n, 0)), handles.size());
  std::vector<dds_guid_t> participants;
  for (std::size_t i = 0; i < listed; ++i) {
    dds_builtintopic_endpoint_t* e = data(entity, handles[i]);
    if (e == nullptr) continue;  // unmatched meanwhile
    participants.push_back(e->participant_key);
    dds_builtintopic_free_endpoint(e);
  }
  return participants;
}
}  // namespace detail

}  // namespace sblimp::dds
