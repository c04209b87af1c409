#pragma once
/// @file
/// JSON renderings of decoded messages, for the sblimp-mocap debugging tool
/// (and anything else that wants to log a frame as one line).
///
/// Frame JSON (one line, keys in this order):
///   {"natnet":"4.1.0.0","frame_number":N,"timestamp_s":T,
///    "timecode":U,"timecode_subframe":U,
///    "ticks":{"mid_exposure":U,"data_received":U,"transmit":U},
///    ["latency":{"software_s":S,"system_s":S|null},]          (with a clock)
///    ["precision_timestamp":{"s":U,"fraction":U},]          (4.1+ only)
///    "params":{"recording":B,"model_list_changed":B,"edit_mode":B,"bitstream_changed":B},
///    "counts":{"marker_sets":N,...,"devices":N},
///    "rigid_bodies":[{"id":N,"p_m":[x,y,z],"q_wxyz":[w,x,y,z],
///                     "tracking_valid":B,"mean_error_m":E,"issue":"none"
///                     [,"p_W_m":[...],"q_WB_wxyz":[...]]}, ...]}
/// p_m and q_wxyz are the mocap-frame values as streamed. With an up axis
/// given, each body also carries its pose in sblimp's world frame W
/// (frame_convert.h). Numbers use the shortest text that reads back to the
/// same f32/f64 (-0 as 0); a non-finite number prints as null (JSON has no
/// NaN).

#include <optional>
#include <string>
#include <string_view>

#include "sblimp/natnet/decoder.h"
#include "sblimp/natnet/frame.h"
#include "sblimp/natnet/frame_convert.h"
#include "sblimp/natnet/version.h"

namespace sblimp::natnet {

struct FrameJsonOptions {
  Version version;                 ///< printed as "natnet"
  std::optional<UpAxis> world_up;  ///< when set, add p_W_m and q_WB_wxyz
  /// When set (NAT_SERVERINFO's clock), add
  /// "latency":{"software_s":S,"system_s":S|null} after "ticks" (or
  /// "latency":null when ComputeLatency() has no answer).
  std::optional<std::uint64_t> clock_frequency_hz;
};

std::string FormatFrameJson(const Frame& frame, const FrameJsonOptions& options);

/// {"message":"server_info","application":"Motive","application_version":"3.1.0.0",
///  "natnet":"4.1.0.0","frame_layout":"4.1+",["clock_frequency_hz":U,"data_port":U,
///  "multicast":B,"multicast_group":"239.255.42.99"]}
std::string FormatServerInfoJson(const ServerInfo& info);


}  // namespace sblimp::natnet
