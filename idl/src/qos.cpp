#include "sblimp/dds/qos.h"

#include <utility>

#include "sblimp/dds/entity.h"

namespace sblimp::dds {

Qos::Qos() : qos_(dds_create_qos()) {}
Qos::~Qos() {
  if (qos_ != nullptr) dds_delete_qos(qos_);
}
Qos::Qos(const Qos& other) : qos_(dds_create_qos()) { dds_copy_qos(qos_, other.qos_); }
Qos& Qos::operator=(const Qos& other) {
  if (this != &other) dds_copy_qos(qos_, other.qos_);
  return *this;
}
Qos::Qos(Qos&& other) noexcept : qos_(std::exchange(other.qos_, nullptr)) {}
Qos& Qos::operator=(Qos&& other) noexcept {
  std::swap(qos_, other.qos_);
  return *this;
}

Qos Qos::Of(dds_entity_t entity) {
  Qos qos;
  CheckReturn(dds_get_qos(entity, qos.get()), "dds_get_qos");
  return qos;
}

namespace {

dds_duration_t ToDuration(std::chrono::nanoseconds d) {
  return static_cast<dds_duration_t>(d.count());
}

Qos Profile(dds_reliability_kind_t reliability, dds_durability_kind_t durability,
            std::int32_t depth) {
  Qos qos;
  dds_qset_reliability(qos.get(), reliability, ToDuration(kMaxBlockingTime));
  dds_qset_durability(qos.get(), durability);
  dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, depth);
  return qos;
}

}  // namespace

Qos SensorQos(RunMode mode, std::int32_t depth) {
  // Real time: a retransmitted old sample is worth less than the next one.
  const auto reliability =
      mode == RunMode::kLockstep ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT;
  return Profile(reliability, DDS_DURABILITY_VOLATILE, depth);
}

Qos CommandQos(std::chrono::nanoseconds deadline) {
  Qos qos = Profile(DDS_RELIABILITY_RELIABLE, DDS_DURABILITY_VOLATILE, 1);
  dds_qset_deadline(qos.get(), ToDuration(deadline));
  return qos;
}

Qos StateQos() { return Profile(DDS_RELIABILITY_RELIABLE, DDS_DURABILITY_VOLATILE, 1); }

Qos LatchedQos() { return Profile(DDS_RELIABILITY_RELIABLE, DDS_DURABILITY_TRANSIENT_LOCAL, 1); }

Qos RecorderQos(const Qos& writer_profile) {
  Qos qos;
  dds_reliability_kind_t reliability = DDS_RELIABILITY_BEST_EFFORT;
  dds_duration_t max_blocking = ToDuration(kMaxBlockingTime);
  if (dds_qget_reliability(writer_profile.get(), &reliability, &max_blocking))
    dds_qset_reliability(qos.get(), reliability, max_blocking);
  dds_durability_kind_t durability = DDS_DURABILITY_VOLATILE;
  if (dds_qget_durability(writer_profile.get(), &durability))
    dds_qset_durability(qos.get(), durability);
  dds_qset_history(qos.get(), DDS_HISTORY_KEEP_ALL, 0);
  return qos;
}

Qos WriterQos(const Qos& profile) {
  Qos qos(profile);
  dds_reliability_kind_t reliability = DDS_RELIABILITY_BEST_EFFORT;
  dds_duration_t max_blocking = 0;
  if (!dds_qget_reliability(profile.get(), &reliability, &max_blocking) ||
      reliability != DDS_RELIABILITY_RELIABLE)
    return qos;
  dds_history_kind_t history = DDS_HISTORY_KEEP_LAST;
  std::int32_t depth = 1;
  if (!dds_qget_history(profile.get(), &history, &depth)) depth = 1;
  dds_qset_history(qos.get(), DDS_HISTORY_KEEP_ALL, DDS_LENGTH_UNLIMITED);
  dds_durability_kind_t durability = DDS_DURABILITY_VOLATILE;
  if (dds_qget_durability(profile.get(), &durability) &&
      durability != DDS_DURABILITY_VOLATILE && history == DDS_HISTORY_KEEP_LAST)
    // What a late joiner gets stays the profile's last `depth` per instance.
    dds_qset_durability_service(qos.get(), 0, DDS_HISTORY_KEEP_LAST, depth, DDS_LENGTH_UNLIMITED,
                                DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  return qos;
}

Qos ProfileQos(QosUse use, RunMode mode) {
  switch (use) {
    case QosUse::kSensor:
      return SensorQos(mode);
    case QosUse::kCommand:
      return CommandQos();
    case QosUse::kState:
      return StateQos();
    case QosUse::kLatched:
      return LatchedQos();
  }
  return Qos();
}

}  // namespace sblimp::dds
