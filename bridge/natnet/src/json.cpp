#include "sblimp/natnet/json.h"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <utility>

#include "sblimp/common/json_string.h"

namespace sblimp::natnet {

namespace {

using common::AppendJsonString;

// Shortest round-trip text (std::to_chars), null when not finite.
template <typename T>
void AppendNumber(std::string* out, T v) {
  if (!std::isfinite(v)) {
    *out += "null";
    return;
  }
  if (v == 0) v = 0;  // print -0 as 0
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out->append(buf, r.ptr);
}

template <typename T>
void AppendInteger(std::string* out, T v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out->append(buf, r.ptr);
}

void AppendBool(std::string* out, bool b) { *out += b ? "true" : "false"; }

void Key(std::string* out, const char* key) {
  *out += '"';
  *out += key;
  *out += "\":";
}

template <typename T, std::size_t N>
void AppendArray(std::string* out, const std::array<T, N>& a) {
  *out += '[';
  for (std::size_t i = 0; i < N; ++i) {
    if (i) *out += ',';
    AppendNumber(out, a[i]);
  }
  *out += ']';
}

const char* LayoutName(FrameLayout layout) {
  switch (layout) {
    case FrameLayout::kV3:
      return "3.0-4.0";
    case FrameLayout::kV41:
      return "4.1+";
    case FrameLayout::kUnsupported:
      break;
  }
  return "unsupported";
}

// The frame's clock: camera ticks, the latency they give, the precision stamp.
void AppendTiming(std::string* out, const Frame& f, const FrameJsonOptions& options) {
  Key(out, "ticks");
  *out += '{';
  Key(out, "mid_exposure");
  AppendInteger(out, f.mid_exposure_ticks);
  *out += ',';
  Key(out, "data_received");
  AppendInteger(out, f.data_received_ticks);
  *out += ',';
  Key(out, "transmit");
  AppendInteger(out, f.transmit_ticks);
  *out += "},";
  if (options.clock_frequency_hz) {
    Key(out, "latency");
    if (const auto l = ComputeLatency(f, *options.clock_frequency_hz)) {
      *out += '{';
      Key(out, "software_s");
      AppendNumber(out, l->software_s);
      *out += ',';
      Key(out, "system_s");
      if (l->has_system) {
        AppendNumber(out, l->system_s);
      } else {
        *out += "null";
      }
      *out += "},";
    } else {
      *out += "null,";
    }
  }
  if (f.has_precision_timestamp) {
    Key(out, "precision_timestamp");
    *out += '{';
    Key(out, "s");
    AppendInteger(out, f.precision_timestamp_s);
    *out += ',';
    Key(out, "fraction");
    AppendInteger(out, f.precision_timestamp_fraction);
    *out += "},";
  }
}

// The frame's flags and its counts of each kind of data.
void AppendParamsAndCounts(std::string* out, const Frame& f) {
  Key(out, "params");
  *out += '{';
  Key(out, "recording");
  AppendBool(out, f.recording());
  *out += ',';
  Key(out, "model_list_changed");
  AppendBool(out, f.model_list_changed());
  *out += ',';
  Key(out, "edit_mode");
  AppendBool(out, f.edit_mode());
  *out += ',';
  Key(out, "bitstream_changed");
  AppendBool(out, f.bitstream_changed());
  *out += "},";
  Key(out, "counts");
  *out += '{';
  const std::pair<const char*, std::int32_t> counts[] = {
      {"marker_sets", f.counts.marker_sets},
      {"unlabeled_markers", f.counts.unlabeled_markers},
      {"rigid_bodies", static_cast<std::int32_t>(f.rigid_body_count)},
      {"skeletons", f.counts.skeletons},
      {"assets", f.counts.assets},
      {"labeled_markers", f.counts.labeled_markers},
      {"force_plates", f.counts.force_plates},
      {"devices", f.counts.devices}};
  bool first = true;
  for (const auto& [name, n] : counts) {
    if (!first) *out += ',';
    first = false;
    Key(out, name);
    AppendInteger(out, n);
  }
  *out += "},";
}

void AppendRigidBody(std::string* out, const RigidBody& b, const FrameJsonOptions& options) {
  *out += '{';
  Key(out, "id");
  AppendInteger(out, b.id);
  *out += ',';
  Key(out, "p_m");
  AppendArray(out, b.p_M_m);
  *out += ',';
  Key(out, "q_wxyz");
  AppendArray(out, b.q_MB_wxyz);
  *out += ',';
  Key(out, "tracking_valid");
  AppendBool(out, b.tracking_valid);
  *out += ',';
  Key(out, "mean_error_m");
  AppendNumber(out, b.mean_error_m);
  *out += ',';
  Key(out, "issue");
  AppendJsonString(out, ToString(b.issue));
  if (options.world_up) {
    const WorldPose w = ToWorld(*options.world_up, b);
    *out += ',';
    Key(out, "p_W_m");
    AppendArray(out, std::array<double, 3>{w.p_W_m.x(), w.p_W_m.y(), w.p_W_m.z()});
    *out += ',';
    Key(out, "q_WB_wxyz");
    AppendArray(out, std::array<double, 4>{w.q_WB.w(), w.q_WB.x(), w.q_WB.y(), w.q_WB.z()});
  }
  *out += '}';
}

}  // namespace

std::string FormatFrameJson(const Frame& f, const FrameJsonOptions& options) {
  std::string out;
  out.reserve(512 + 256 * f.rigid_body_count);
  out += '{';
  Key(&out, "natnet");
  AppendJsonString(&out, FormatVersion(options.version));
  out += ',';
  Key(&out, "frame_number");
  AppendInteger(&out, f.frame_number);
  out += ',';
  Key(&out, "timestamp_s");
  AppendNumber(&out, f.timestamp_s);
  out += ',';
  Key(&out, "timecode");
  AppendInteger(&out, f.timecode);
  out += ',';
  Key(&out, "timecode_subframe");
  AppendInteger(&out, f.timecode_subframe);
  out += ',';
  AppendTiming(&out, f, options);
  AppendParamsAndCounts(&out, f);
  Key(&out, "rigid_bodies");
  out += '[';
  for (std::size_t i = 0; i < f.rigid_body_count && i < kMaxRigidBodies; ++i) {
    if (i) out += ',';
    AppendRigidBody(&out, f.rigid_bodies[i], options);
  }
  out += "]}";
  return out;
}

std::string FormatServerInfoJson(const ServerInfo& info) {
  std::string out = "{";
  Key(&out, "message");
  out += "\"server_info\",";
  Key(&out, "application");
  const char* name = info.application_name.data();
  const void* nul = std::memchr(name, 0, info.application_name.size());
  AppendJsonString(
      &out,
      std::string_view(name, nul ? static_cast<std::size_t>(static_cast<const char*>(nul) - name)
                                 : info.application_name.size()));
  out += ',';
  Key(&out, "application_version");
  AppendJsonString(&out, FormatVersion(info.application_version));
  out += ',';
  Key(&out, "natnet");
  AppendJsonString(&out, FormatVersion(info.natnet_version));
  out += ',';
  Key(&out, "frame_layout");
  AppendJsonString(&out, LayoutName(LayoutFor(info.natnet_version)));
  if (info.has_connection_info) {
    out += ',';
    Key(&out, "clock_frequency_hz");
    AppendInteger(&out, info.clock_frequency_hz);
    out += ',';
    Key(&out, "data_port");
    AppendInteger(&out, info.data_port);
    out += ',';
    Key(&out, "multicast");
    AppendBool(&out, info.multicast);
    out += ',';
    Key(&out, "multicast_group");
    char group[16];
    std::snprintf(group, sizeof group, "%u.%u.%u.%u", unsigned{info.multicast_group[0]},
                  unsigned{info.multicast_group[1]}, unsigned{info.multicast_group[2]},
                  unsigned{info.multicast_group[3]});
    AppendJsonString(&out, group);
  }
  out += '}';
  return out;
}

}  // namespace sblimp::natnet
