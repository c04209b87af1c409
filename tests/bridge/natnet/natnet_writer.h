#pragma once
// Test-side NatNet writer: builds NAT_FRAMEOFDATA and NAT_SERVERINFO
// datagrams byte by byte as docs/natnet.md sect. 3-4 lays them out, independently
// of the decoder (it shares no code with it). It records the datagram offset
// of every count and byte-count field under the decoder's field names, so a
// test can corrupt one field and check that the decoder names it.
#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <map>
#include <string>
#include <vector>

namespace sblimp::natnet::testing {

class ByteWriter {
 public:
  std::vector<std::uint8_t> bytes;

  std::size_t size() const { return bytes.size(); }
  void U8(std::uint8_t v) { bytes.push_back(v); }
  void Little(std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) bytes.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void U16(std::uint16_t v) { Little(v, 2); }
  void I16(std::int16_t v) { Little(static_cast<std::uint16_t>(v), 2); }
  void I32(std::int32_t v) { Little(static_cast<std::uint32_t>(v), 4); }
  void U32(std::uint32_t v) { Little(v, 4); }
  void U64(std::uint64_t v) { Little(v, 8); }
  void F32(float f) {
    std::uint32_t u;
    std::memcpy(&u, &f, 4);
    U32(u);
  }
  void F64(double d) {
    std::uint64_t u;
    std::memcpy(&u, &d, 8);
    U64(u);
  }
  void Str(const std::string& s) {
    bytes.insert(bytes.end(), s.begin(), s.end());
    bytes.push_back(0);
  }
  void PatchI32(std::size_t at, std::int32_t v) {
    const auto u = static_cast<std::uint32_t>(v);
    for (int i = 0; i < 4; ++i) bytes[at + i] = static_cast<std::uint8_t>(u >> (8 * i));
  }
};

inline void PatchI32(std::vector<std::uint8_t>* b, std::size_t at, std::int32_t v) {
  const auto u = static_cast<std::uint32_t>(v);
  for (int i = 0; i < 4; ++i) (*b)[at + i] = static_cast<std::uint8_t>(u >> (8 * i));
}
inline void PatchU16(std::vector<std::uint8_t>* b, std::size_t at, std::uint16_t v) {
  (*b)[at] = static_cast<std::uint8_t>(v);
  (*b)[at + 1] = static_cast<std::uint8_t>(v >> 8);
}
/// Sets the header's payload byte count to what the datagram holds.
inline void FixHeaderCount(std::vector<std::uint8_t>* b) {
  PatchU16(b, 2, static_cast<std::uint16_t>(b->size() - 4));
}

struct WireRigidBody {
  std::int32_t id = 0;
  float x = 0, y = 0, z = 0;
  float qx = 0, qy = 0, qz = 0, qw = 1;
  float mean_error = 0;
  std::int16_t params = 1;  // tracking valid
};

struct WireMarkerSet {
  std::string name;
  std::vector<std::array<float, 3>> markers;
};

struct WireSkeleton {
  std::int32_t id = 0;
  std::vector<WireRigidBody> bones;
};

struct WireMarker {  // labeled and asset markers, 26 bytes
  std::int32_t id = 0;
  float x = 0, y = 0, z = 0, size = 0;
  std::int16_t params = 0;
  float residual = 0;
};

struct WireAsset {
  std::int32_t id = 0;
  std::vector<WireRigidBody> bodies;
  std::vector<WireMarker> markers;
};

struct WireAnalog {  // force plates and devices
  std::int32_t id = 0;
  std::vector<std::vector<float>> channels;
};

struct WireFrame {
  std::int32_t frame_number = 0;
  std::vector<WireMarkerSet> marker_sets;
  std::vector<std::array<float, 3>> unlabeled_markers;
  std::vector<WireRigidBody> rigid_bodies;
  std::vector<WireSkeleton> skeletons;
  std::vector<WireAsset> assets;  // written in 4.1+ only
  std::vector<WireMarker> labeled_markers;
  std::vector<WireAnalog> force_plates;
  std::vector<WireAnalog> devices;
  std::uint32_t timecode = 0, timecode_subframe = 0;
  double timestamp_s = 0;
  std::uint64_t mid_exposure = 0, data_received = 0, transmit = 0;
  std::uint32_t precision_s = 0, precision_fraction = 0;  // 4.1+ only
  std::uint16_t params = 0;
  std::int32_t end_of_data = 0;
};

struct Written {
  std::vector<std::uint8_t> bytes;
  /// Datagram offset of each count field, keyed like the decoder's fields
  /// ("rigid_bodies.count", "rigid_bodies.bytes", "end_of_data", ...).
  std::map<std::string, std::size_t> at;
};

class FrameWriter {
 public:
  explicit FrameWriter(bool v41) : v41_(v41) {}

  Written Write(const WireFrame& f) {
    w_ = ByteWriter();
    at_.clear();
    w_.U16(7);
    w_.U16(0);  // payload count, patched below
    Mark("frame_number");
    w_.I32(f.frame_number);
    Section("marker_sets", f.marker_sets.size(), [&] {
      for (const auto& ms : f.marker_sets) {
        w_.Str(ms.name);
        w_.I32(static_cast<std::int32_t>(ms.markers.size()));
        for (const auto& m : ms.markers) Xyz(m);
      }
    });
    Section("unlabeled_markers", f.unlabeled_markers.size(), [&] {
      for (const auto& m : f.unlabeled_markers) Xyz(m);
    });
    Section("rigid_bodies", f.rigid_bodies.size(), [&] {
      for (const auto& b : f.rigid_bodies) Body(b);
    });
    Section("skeletons", f.skeletons.size(), [&] {
      for (const auto& s : f.skeletons) {
        w_.I32(s.id);
        w_.I32(static_cast<std::int32_t>(s.bones.size()));
        for (const auto& b : s.bones) Body(b);
      }
    });
    if (v41_) {
      Section("assets", f.assets.size(), [&] {
        for (const auto& a : f.assets) {
          w_.I32(a.id);
          w_.I32(static_cast<std::int32_t>(a.bodies.size()));
          for (const auto& b : a.bodies) Body(b);
          w_.I32(static_cast<std::int32_t>(a.markers.size()));
          for (const auto& m : a.markers) Marker(m);
        }
      });
    }
    Section("labeled_markers", f.labeled_markers.size(), [&] {
      for (const auto& m : f.labeled_markers) Marker(m);
    });
    Section("force_plates", f.force_plates.size(), [&] { Analog(f.force_plates); });
    Section("devices", f.devices.size(), [&] { Analog(f.devices); });
    Mark("timecode");
    w_.U32(f.timecode);
    w_.U32(f.timecode_subframe);
    Mark("timestamp");
    w_.F64(f.timestamp_s);
    w_.U64(f.mid_exposure);
    w_.U64(f.data_received);
    w_.U64(f.transmit);
    if (v41_) {
      w_.U32(f.precision_s);
      w_.U32(f.precision_fraction);
    }
    Mark("params");
    w_.U16(f.params);
    Mark("end_of_data");
    w_.I32(f.end_of_data);
    Written out{w_.bytes, at_};
    FixHeaderCount(&out.bytes);
    return out;
  }

 private:
  void Mark(const std::string& field) { at_[field] = w_.size(); }
  void Xyz(const std::array<float, 3>& m) {
    for (float c : m) w_.F32(c);
  }
  void Body(const WireRigidBody& b) {
    w_.I32(b.id);
    for (float c : {b.x, b.y, b.z, b.qx, b.qy, b.qz, b.qw, b.mean_error}) w_.F32(c);
    w_.I16(b.params);
  }
  void Marker(const WireMarker& m) {
    w_.I32(m.id);
    for (float c : {m.x, m.y, m.z, m.size}) w_.F32(c);
    w_.I16(m.params);
    w_.F32(m.residual);
  }
  void Analog(const std::vector<WireAnalog>& list) {
    for (const auto& a : list) {
      w_.I32(a.id);
      w_.I32(static_cast<std::int32_t>(a.channels.size()));
      for (const auto& ch : a.channels) {
        w_.I32(static_cast<std::int32_t>(ch.size()));
        for (float v : ch) w_.F32(v);
      }
    }
  }
  template <typename Body>
  void Section(const std::string& name, std::size_t count, Body&& body) {
    Mark(name + ".count");
    w_.I32(static_cast<std::int32_t>(count));
    std::size_t bytes_at = 0;
    if (v41_) {
      Mark(name + ".bytes");
      bytes_at = w_.size();
      w_.I32(0);
    }
    const std::size_t start = w_.size();
    body();
    if (v41_) w_.PatchI32(bytes_at, static_cast<std::int32_t>(w_.size() - start));
  }

  bool v41_;
  ByteWriter w_;
  std::map<std::string, std::size_t> at_;
};

inline Written WriteFrame(const WireFrame& f, bool v41) { return FrameWriter(v41).Write(f); }

struct WireServerInfo {
  std::string application = "Motive";
  std::array<std::uint8_t, 4> app_version{3, 1, 0, 0};
  std::array<std::uint8_t, 4> natnet_version{4, 1, 0, 0};
  bool connection_info = true;  // the 3.0+ tail: clock, port, multicast
  std::uint64_t clock_hz = 10000000;
  std::uint16_t data_port = 1511;
  std::uint8_t multicast = 1;
  std::array<std::uint8_t, 4> group{239, 255, 42, 99};
};

inline std::vector<std::uint8_t> WriteServerInfo(const WireServerInfo& s) {
  ByteWriter w;
  w.U16(1);
  w.U16(0);
  std::array<std::uint8_t, 256> name{};
  std::memcpy(name.data(), s.application.data(), std::min(s.application.size(), name.size()));
  for (std::uint8_t c : name) w.U8(c);
  for (std::uint8_t c : s.app_version) w.U8(c);
  for (std::uint8_t c : s.natnet_version) w.U8(c);
  if (s.connection_info) {
    w.U64(s.clock_hz);
    w.U16(s.data_port);
    w.U8(s.multicast);
    for (std::uint8_t c : s.group) w.U8(c);
  }
  FixHeaderCount(&w.bytes);
  return w.bytes;
}

}  // namespace sblimp::natnet::testing
