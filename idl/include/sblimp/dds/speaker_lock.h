#pragma once
/// @file
/// SpeakerLock: the one participant allowed to speak for a vehicle (its
/// agent), so that no other participant on the domain can fly it.
///
/// The speaker is the participant of the first VehicleStatus writer heard
/// for the vehicle (an agent announces itself before it commands), and
/// stays the speaker while that writer is matched; a writer of another
/// participant meanwhile is refused. Once the writer is gone (the agent
/// ended or was restarted) the next one heard takes over. Commands on any
/// topic are then taken only from a writer of the speaker's participant
/// (FromSpeaker, one lookup per new writer, then cached).
/// A participant that announces itself before the real agent does takes
/// the vehicle: DDS without its security plugins cannot tell who is who.
/// Thread-safe (a mutex): listeners call it from Cyclone's receive thread.

#include <dds/dds.h>

#include <cstring>
#include <mutex>

#include "sblimp/dds/reader.h"

namespace sblimp::dds {

class SpeakerLock {
 public:
  /// A status from `writer` on `status_reader`: true when it is the
  /// speaker's (or now becomes it), false when another speaker holds the
  /// vehicle. `*changed` says whether the speaker changed (a new agent).
  bool Claim(dds_entity_t status_reader, dds_instance_handle_t writer, bool* changed = nullptr) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (changed != nullptr) *changed = false;
    if (writer != status_writer_ || writer == 0) {
      dds_guid_t old{};
      if (status_writer_ != 0 && MatchedWriterParticipant(status_reader, status_writer_, &old))
        return false;  // the speaker's writer lives: another participant cannot speak
      status_writer_ = writer;
      command_writer_ = 0;
      known_ = false;
      if (changed != nullptr) *changed = true;
    }
    // Looked up until discovery has it (a status may come first).
    if (!known_) known_ = MatchedWriterParticipant(status_reader, writer, &participant_);
    return true;
  }

  /// The speaker's status writer (0: none heard yet).
  dds_instance_handle_t status_writer() {
    std::lock_guard<std::mutex> lock(mutex_);
    return status_writer_;
  }

  /// True when `writer`, seen on `reader`, belongs to the speaker's participant.
  bool FromSpeaker(dds_entity_t reader, dds_instance_handle_t writer) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (writer == command_writer_ && writer != 0) return true;
    dds_guid_t participant{};
    if (!known_ || reader <= 0 || !MatchedWriterParticipant(reader, writer, &participant) ||
        std::memcmp(&participant, &participant_, sizeof participant) != 0)
      return false;
    command_writer_ = writer;  // the common case: one command writer per agent
    return true;
  }

 private:
  std::mutex mutex_;
  dds_instance_handle_t status_writer_ = 0;
  dds_instance_handle_t command_writer_ = 0;
  dds_guid_t participant_{};
  bool known_ = false;
};

}  // namespace sblimp::dds
