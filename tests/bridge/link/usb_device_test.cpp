// OpenCrazyradio on a machine without a dongle: the error names the USB id
// people search for (1915:7777). Skipped where a real Crazyradio is plugged in.

#include "sblimp/link/usb_device.h"

#include <gtest/gtest.h>

#include <string>

#include "sblimp/link/crtp_link.h"
#include "sblimp/link/uri.h"

namespace sblimp::link {
namespace {

TEST(OpenCrazyradio, WithoutDongleNamesTheUsbId) {
  OpenedUsbDevice opened = OpenCrazyradio(0);
  if (opened.device) GTEST_SKIP() << "a Crazyradio is plugged in (serial " << opened.device->serial() << ")";
  EXPECT_NE(opened.error.find("1915:7777"), std::string::npos) << opened.error;
}

TEST(OpenCrazyradio, MissingHigherIndexNamesTheUsbId) {
  OpenedUsbDevice opened = OpenCrazyradio(15);
  if (opened.device) GTEST_SKIP() << "16 Crazyradios plugged in";
  EXPECT_NE(opened.error.find("1915:7777"), std::string::npos) << opened.error;
}

TEST(OpenCrazyradio, NegativeIndexIsRefused) {
  OpenedUsbDevice opened = OpenCrazyradio(-1);
  EXPECT_EQ(opened.device, nullptr);
  EXPECT_NE(opened.error.find(">= 0"), std::string::npos) << opened.error;
}

TEST(OpenLink, RadioUriWithoutDongleNamesTheUsbId) {
  if (OpenCrazyradio(0).device) GTEST_SKIP() << "a Crazyradio is plugged in";
  const UriResult uri = ParseUri("radio://0/80/2M/E7E7E7E701");
  ASSERT_TRUE(uri.ok);
  const OpenedLink opened = OpenLink(uri.uri);
  EXPECT_EQ(opened.link, nullptr);
  EXPECT_NE(opened.error.find("1915:7777"), std::string::npos) << opened.error;
  EXPECT_NE(opened.error.find("radio://0/80/2M/E7E7E7E701"), std::string::npos) << opened.error;
}

}  // namespace
}  // namespace sblimp::link
