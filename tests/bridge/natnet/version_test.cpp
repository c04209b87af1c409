// LayoutFor, ParseVersion and FormatVersion (docs/natnet.md sect. 4: V3 = 3.0,
// 3.1, 4.0; V41 = 4.1+; nothing else is described).
#include "sblimp/natnet/version.h"

#include <gtest/gtest.h>

namespace sblimp::natnet {
namespace {

TEST(NatNetVersion, LayoutOfEachSupportedVersion) {
  EXPECT_EQ(LayoutFor({3, 0, 0, 0}), FrameLayout::kV3);
  EXPECT_EQ(LayoutFor({3, 1, 0, 0}), FrameLayout::kV3);
  EXPECT_EQ(LayoutFor({4, 0, 0, 0}), FrameLayout::kV3);
  EXPECT_EQ(LayoutFor({4, 0, 9, 9}), FrameLayout::kV3);  // build and revision do not matter
  EXPECT_EQ(LayoutFor({4, 1, 0, 0}), FrameLayout::kV41);
  EXPECT_EQ(LayoutFor({4, 2, 0, 0}), FrameLayout::kV41);
  EXPECT_EQ(LayoutFor({4, 3, 0, 0}), FrameLayout::kV41);
}

TEST(NatNetVersion, VersionsNatNetMdDoesNotDescribeAreUnsupported) {
  EXPECT_EQ(LayoutFor({0, 0, 0, 0}), FrameLayout::kUnsupported);  // "most current" in requests
  EXPECT_EQ(LayoutFor({2, 9, 0, 0}), FrameLayout::kUnsupported);
  EXPECT_EQ(LayoutFor({2, 11, 0, 0}), FrameLayout::kUnsupported);
  EXPECT_EQ(LayoutFor({5, 0, 0, 0}), FrameLayout::kUnsupported);
}

TEST(NatNetVersion, ParsesTwoToFourParts) {
  Version v;
  ASSERT_TRUE(ParseVersion("4.1", &v));
  EXPECT_EQ(v, (Version{4, 1, 0, 0}));
  ASSERT_TRUE(ParseVersion("3.0.1", &v));
  EXPECT_EQ(v, (Version{3, 0, 1, 0}));
  ASSERT_TRUE(ParseVersion("4.1.0.255", &v));
  EXPECT_EQ(v, (Version{4, 1, 0, 255}));
  ASSERT_TRUE(ParseVersion("004.001", &v));
  EXPECT_EQ(v, (Version{4, 1, 0, 0}));
}

TEST(NatNetVersion, RefusesAnythingElse) {
  Version v{9, 9, 9, 9};
  for (const char* bad : {"", "4", "4.", ".1", "4..1", "4.1.", "4.1.0.0.0", "4.256", "-4.1", "+4.1",
                          "4.1 ", " 4.1", "4,1", "v4.1", "4.1a", "1000.1", "0004.1"}) {
    EXPECT_FALSE(ParseVersion(bad, &v)) << '"' << bad << '"';
  }
  EXPECT_EQ(v, (Version{9, 9, 9, 9}));  // untouched
}

TEST(NatNetVersion, FormatsAllFourParts) {
  EXPECT_EQ(FormatVersion({4, 1, 0, 0}), "4.1.0.0");
  EXPECT_EQ(FormatVersion({255, 255, 255, 255}), "255.255.255.255");
}

}  // namespace
}  // namespace sblimp::natnet
