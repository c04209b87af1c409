#pragma once
/// @file
/// Topic samples as one-line JSON objects, from sample_fields.h:
///   {"topic":"GroundTruth","vehicle_id":3,"header":{"stamp_ns":..,"seq":..},
///    "p_WB":{"x":..,"y":..,"z":..},...,"thrust_N":[..]}
/// Doubles print with 17 significant digits (they read back exactly); a
/// NaN or infinity prints as null (JSON has neither). Enums print as their
/// integer value.

#include <cstdint>
#include <string>
#include <vector>

#include "sblimp/record/sample_fields.h"

namespace sblimp::record {

/// Appends JSON for the visited fields to `out`.
class JsonVisitor {
 public:
  explicit JsonVisitor(std::string* out) : out_(out) {}

  void begin_object() { open('{'); }
  void end_object() { close('}'); }

  void value(const char* name, double x);
  void value(const char* name, std::int64_t x);
  void value(const char* name, std::uint64_t x);
  void value(const char* name, std::uint32_t x) { value(name, static_cast<std::uint64_t>(x)); }
  void value(const char* name, std::uint16_t x) { value(name, static_cast<std::uint64_t>(x)); }
  void value(const char* name, bool x);
  void value(const char* name, const char* text);

  void begin_struct(const char* name) {
    key(name);
    open('{');
  }
  void end_struct() { close('}'); }
  void begin_array(const char* name) {
    key(name);
    open('[');
  }
  void end_array() { close(']'); }
  void begin_sequence(const char* name) { begin_array(name); }
  void end_sequence() { end_array(); }

 private:
  void key(const char* name);
  void open(char c);
  void close(char c);

  std::string* out_;
  std::vector<bool> first_;  // per open container: nothing written yet
};

/// The whole sample as one JSON object (no newline).
template <typename T>
std::string ToJson(const T& sample) {
  std::string out;
  JsonVisitor v(&out);
  v.begin_object();
  v.value("topic", TableName<T>());
  if constexpr (HasVehicleId<T>::value) v.value("vehicle_id", sample.vehicle_id);
  v.begin_struct("header");
  v.value("stamp_ns", sample.header.stamp_ns);
  v.value("seq", sample.header.seq);
  v.end_struct();
  VisitBody(sample, v);
  v.end_object();
  return out;
}

}  // namespace sblimp::record
