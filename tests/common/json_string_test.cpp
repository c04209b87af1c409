// The JSON string literal: whatever the text (a name from a config file,
// a reason from a peer, bytes off the wire), the output is valid JSON.
#include "sblimp/common/json_string.h"

#include <gtest/gtest.h>

#include <string>

namespace sblimp::common {
namespace {

TEST(JsonString, QuotesBackslashesAndControlCharactersAreEscaped) {
  std::string out;
  AppendJsonString(&out, std::string("a\"b\\c\n\x01", 7));
  EXPECT_EQ(out, "\"a\\\"b\\\\c\\n\\u0001\"");
  EXPECT_EQ(JsonQuoted("\t\r\b\f\x1f"), "\"\\t\\r\\b\\f\\u001f\"");
  EXPECT_EQ(JsonQuoted(std::string("\0x", 2)), "\"\\u0000x\"") << "an embedded NUL is kept";
  EXPECT_EQ(JsonQuoted(""), "\"\"");
}

TEST(JsonString, ValidUtf8PassesThroughAndAnythingElseBecomesTheReplacementCharacter) {
  EXPECT_EQ(JsonQuoted("caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x8e\x88"),
            "\"caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x8e\x88\"");
  // A stray byte, a truncated sequence, an overlong NUL, a surrogate.
  EXPECT_EQ(JsonQuoted("\xff\xc3(\xe0\x80\x80\xed\xa0\x80"),
            "\"\\ufffd\\ufffd(\\ufffd\\ufffd\\ufffd\\ufffd\\ufffd\\ufffd\"");
  EXPECT_EQ(JsonQuoted("\xf4\x90\x80\x80"), "\"\\ufffd\\ufffd\\ufffd\\ufffd\"") << "above U+10FFFF";
}

TEST(JsonString, AppendsAfterWhatIsThere) {
  std::string out = "{\"k\":";
  AppendJsonString(&out, "v");
  out += '}';
  EXPECT_EQ(out, "{\"k\":\"v\"}");
}

}  // namespace
}  // namespace sblimp::common
