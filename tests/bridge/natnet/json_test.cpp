// FormatFrameJson / FormatServerInfoJson: what sblimp-mocap prints.
#include "sblimp/natnet/json.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <string>

#include "test_frames.h"

namespace sblimp::natnet {
namespace {

TEST(NatNetJson, HandWrittenV30FrameExactly) {
  const auto b = testing::LoadHexFrame("natnet30_one_body.hex");
  auto f = std::make_unique<Frame>();
  ASSERT_TRUE(DecodeFrame(b.data(), b.size(), {3, 0, 0, 0}, f.get()));
  FrameJsonOptions o;
  o.version = {3, 0, 0, 0};
  EXPECT_EQ(FormatFrameJson(*f, o),
            "{\"natnet\":\"3.0.0.0\",\"frame_number\":42,\"timestamp_s\":1.5,"
            "\"timecode\":0,\"timecode_subframe\":0,"
            "\"ticks\":{\"mid_exposure\":1000,\"data_received\":2000,\"transmit\":3000},"
            "\"params\":{\"recording\":false,\"model_list_changed\":false,\"edit_mode\":false,"
            "\"bitstream_changed\":false},"
            "\"counts\":{\"marker_sets\":0,\"unlabeled_markers\":0,\"rigid_bodies\":1,"
            "\"skeletons\":0,\"assets\":0,\"labeled_markers\":0,\"force_plates\":0,\"devices\":0},"
            "\"rigid_bodies\":[{\"id\":1,\"p_m\":[1,2,0.5],\"q_wxyz\":[1,0,0,0],"
            "\"tracking_valid\":true,\"mean_error_m\":0.001,\"issue\":\"none\"}]}");
}

TEST(NatNetJson, V41FrameWithWorldPoseAndLatency) {
  const auto b = testing::LoadHexFrame("natnet41_asset.hex");
  auto f = std::make_unique<Frame>();
  ASSERT_TRUE(DecodeFrame(b.data(), b.size(), {4, 1, 0, 0}, f.get()));
  FrameJsonOptions o;
  o.version = {4, 1, 0, 0};
  o.world_up = UpAxis::kY;
  o.clock_frequency_hz = 1000;
  const std::string json = FormatFrameJson(*f, o);
  EXPECT_NE(json.find("\"precision_timestamp\":{\"s\":305419896,\"fraction\":2147483648}"),
            std::string::npos)
      << json;
  EXPECT_NE(json.find("\"latency\":{\"software_s\":1,\"system_s\":2}"), std::string::npos) << json;
  EXPECT_NE(json.find("\"bitstream_changed\":true"), std::string::npos) << json;
  EXPECT_NE(json.find("\"assets\":1"), std::string::npos) << json;
  // y-up (0.5, 1, 3) -> world (0.5, -3, 1); 90 deg about y_M -> yaw 90 deg about z_W.
  EXPECT_NE(json.find("\"p_m\":[0.5,1,3]"), std::string::npos) << json;
  EXPECT_NE(json.find("\"p_W_m\":[0.5,-3,1]"), std::string::npos) << json;
  EXPECT_NE(json.find("\"q_WB_wxyz\":[0.7071067690849304,0,0,0.7071067690849304]"),
            std::string::npos)
      << json;
}

TEST(NatNetJson, LatencyNullWithoutAnAnswer) {
  Frame f;
  FrameJsonOptions o;
  o.clock_frequency_hz = 0;
  EXPECT_NE(FormatFrameJson(f, o).find("\"latency\":null,"), std::string::npos);
  o.clock_frequency_hz = 100;
  f.data_received_ticks = 1;
  f.transmit_ticks = 2;
  EXPECT_NE(FormatFrameJson(f, o).find("\"latency\":{\"software_s\":0.01,\"system_s\":null}"),
            std::string::npos);
}

TEST(NatNetJson, NonFiniteNumbersPrintAsNull) {
  Frame f;
  f.rigid_body_count = 1;
  f.rigid_bodies[0].p_M_m = {std::numeric_limits<float>::quiet_NaN(), 1.0f,
                             -std::numeric_limits<float>::infinity()};
  MarkBodyIssues(&f);
  const std::string json = FormatFrameJson(f, FrameJsonOptions());
  EXPECT_NE(json.find("\"p_m\":[null,1,null]"), std::string::npos) << json;
  EXPECT_NE(json.find("\"issue\":\"non-finite\""), std::string::npos) << json;
}

TEST(NatNetJson, EmptyFrameHasAnEmptyBodyList) {
  const std::string json = FormatFrameJson(Frame(), FrameJsonOptions());
  EXPECT_NE(json.find("\"rigid_bodies\":[]}"), std::string::npos) << json;
}

TEST(NatNetJson, ServerInfo) {
  const auto b = testing::LoadHexFrame("serverinfo_motive31.hex");
  ServerInfo info;
  ASSERT_TRUE(DecodeServerInfo(b.data(), b.size(), &info));
  EXPECT_EQ(FormatServerInfoJson(info),
            "{\"message\":\"server_info\",\"application\":\"Motive\","
            "\"application_version\":\"3.1.0.0\",\"natnet\":\"4.1.0.0\",\"frame_layout\":\"4.1+\","
            "\"clock_frequency_hz\":10000000,\"data_port\":1511,\"multicast\":true,"
            "\"multicast_group\":\"239.255.42.99\"}");
  info.has_connection_info = false;
  info.natnet_version = {2, 9, 0, 0};
  EXPECT_EQ(FormatServerInfoJson(info),
            "{\"message\":\"server_info\",\"application\":\"Motive\","
            "\"application_version\":\"3.1.0.0\",\"natnet\":\"2.9.0.0\","
            "\"frame_layout\":\"unsupported\"}");
}

}  // namespace
}  // namespace sblimp::natnet
