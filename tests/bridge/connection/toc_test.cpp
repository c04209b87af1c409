// TocCache: the on-disk TOC files round-trip, and anything that is not
// exactly such a file is refused (so the caller downloads and rewrites it).

#include "sblimp/connection/toc.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace sblimp::connection {
namespace {

namespace fs = std::filesystem;

class TocCacheTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = (fs::path(::testing::TempDir()) /
            (std::string("sblimp_toc_") +
             ::testing::UnitTest::GetInstance()->current_test_info()->name()))
               .string();
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  static Toc Sample() {
    Toc t;
    t.crc = 0xDEADBEEF;
    t.items = {{0, 7, "acc", "x"}, {1, 0x17, "stateEstimate", "qw"}, {2, 2, "pm", "vbatMV"}};
    return t;
  }
  void Write(const std::string& text) {
    fs::create_directories(dir_);
    std::ofstream(TocCache(dir_).PathFor(TocKind::kLog, 0xDEADBEEF), std::ios::trunc) << text;
  }
  bool LoadsCorrupt() {
    bool corrupt = false;
    const auto t = TocCache(dir_).Load(TocKind::kLog, 0xDEADBEEF, &corrupt);
    return !t && corrupt;
  }

  std::string dir_;
};

TEST_F(TocCacheTest, RoundTrips) {
  const TocCache cache(dir_);
  ASSERT_TRUE(cache.Store(TocKind::kLog, Sample()));
  EXPECT_EQ(fs::path(cache.PathFor(TocKind::kLog, 0xDEADBEEF)).filename(), "log-deadbeef.toc");
  bool corrupt = true;
  const auto t = cache.Load(TocKind::kLog, 0xDEADBEEF, &corrupt);
  ASSERT_TRUE(t.has_value());
  EXPECT_FALSE(corrupt);
  EXPECT_EQ(t->crc, 0xDEADBEEFu);
  ASSERT_EQ(t->items.size(), 3u);
  EXPECT_EQ(t->items[1].id, 1);
  EXPECT_EQ(t->items[1].type, 0x17);
  EXPECT_EQ(t->items[1].group, "stateEstimate");
  EXPECT_EQ(t->items[1].name, "qw");
  ASSERT_NE(t->Find("pm.vbatMV"), nullptr);
  EXPECT_EQ(t->Find("pm.vbatMV")->id, 2);
  EXPECT_EQ(t->Find("pm", "vbat"), nullptr);
  EXPECT_EQ(t->Find("novariable"), nullptr);
  // Log and param TOCs with the same CRC do not share a file.
  EXPECT_FALSE(cache.Load(TocKind::kParam, 0xDEADBEEF).has_value());
  // No temporary files left behind.
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir_)) files += e.is_regular_file() ? 1 : 0;
  EXPECT_EQ(files, 1);
}

TEST_F(TocCacheTest, MissingFileIsAMissNotCorrupt) {
  bool corrupt = true;
  EXPECT_FALSE(TocCache(dir_).Load(TocKind::kLog, 1, &corrupt).has_value());
  EXPECT_FALSE(corrupt);
}

TEST_F(TocCacheTest, DisabledCacheNeverHits) {
  const TocCache cache("");
  EXPECT_TRUE(cache.Store(TocKind::kLog, Sample()));
  EXPECT_FALSE(cache.Load(TocKind::kLog, 0xDEADBEEF).has_value());
  EXPECT_EQ(cache.PathFor(TocKind::kLog, 1), "");
}

TEST_F(TocCacheTest, RefusesAnythingButAnExactFile) {
  const std::string head = "sblimp-toc 1\nkind log\ncrc 0xdeadbeef\n";
  const char* bad[] = {
      "",
      "garbage\n",
      "sblimp-toc 2\nkind log\ncrc 0xdeadbeef\ncount 0\n",
      "sblimp-toc 1\nkind param\ncrc 0xdeadbeef\ncount 0\n",
      "sblimp-toc 1\nkind log\ncrc 0xdeadbeee\ncount 0\n",
      "sblimp-toc 1\nkind log\ncrc 0xdeadbeef\ncount 2\n0 7 acc x\n",  // too few items
      "sblimp-toc 1\nkind log\ncrc 0xdeadbeef\ncount 1\n0 7 acc\n",    // no name
      "sblimp-toc 1\nkind log\ncrc 0xdeadbeef\ncount 1\n0 7 acc x y\n",
      "sblimp-toc 1\nkind log\ncrc 0xdeadbeef\ncount 1\n-1 7 acc x\n",
      "sblimp-toc 1\nkind log\ncrc 0xdeadbeef\ncount 1\n70000 7 acc x\n",
      "sblimp-toc 1\nkind log\ncrc 0xdeadbeef\ncount 1\n0 256 acc x\n",
      "sblimp-toc 1\nkind log\ncrc 0xdeadbeef\ncount 2\n0 7 acc x\n0 7 acc y\n",  // dup id
      "sblimp-toc 1\nkind log\ncrc 0xdeadbeef\ncount 1\n0 7 acc x\n1 7 acc y\n",  // extra
      "sblimp-toc 1\nkind log\ncrc 0xdeadbeef\ncount 1\n0 7 acc xxxxxxxxxxxxxxxxxxxxxxxxxxx\n",
  };
  for (const char* text : bad) {
    Write(text);
    EXPECT_TRUE(LoadsCorrupt()) << text;
  }
  Write(head + "count 1\n0 7 acc x\n\n");
  EXPECT_FALSE(LoadsCorrupt());
}

TEST_F(TocCacheTest, StoreRewritesACorruptFile) {
  Write("junk\n");
  ASSERT_TRUE(LoadsCorrupt());
  ASSERT_TRUE(TocCache(dir_).Store(TocKind::kLog, Sample()));
  EXPECT_TRUE(TocCache(dir_).Load(TocKind::kLog, 0xDEADBEEF).has_value());
}

TEST(TocCacheDirTest, DefaultFollowsXdgThenHome) {
  const char* xdg = std::getenv("XDG_CACHE_HOME");
  const bool had_xdg = xdg != nullptr;
  const std::string saved_xdg = had_xdg ? xdg : "";
  ::setenv("XDG_CACHE_HOME", "/x/cache", 1);
  EXPECT_EQ(DefaultTocCacheDir(), "/x/cache/sblimp/toc");
  ::unsetenv("XDG_CACHE_HOME");
  const char* home = std::getenv("HOME");
  if (home != nullptr && home[0] != '\0') {
    EXPECT_EQ(DefaultTocCacheDir(), std::string(home) + "/.cache/sblimp/toc");
  }
  if (had_xdg) ::setenv("XDG_CACHE_HOME", saved_xdg.c_str(), 1);
}

}  // namespace
}  // namespace sblimp::connection
