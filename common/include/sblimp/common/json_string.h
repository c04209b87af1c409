#pragma once
/// @file
/// JSON string literals for the hand-written JSON of summaries, echo and
/// the debugging tools: whatever the text holds (a name from a config
/// file, a reason from a peer, bytes off the wire), the output is valid
/// JSON.
#include <string>
#include <string_view>

namespace sblimp::common {

/// Appends s as a JSON string literal: quotes and backslashes escaped,
/// control characters as \n, \t, \r, \b, \f or \u00XX, well-formed UTF-8
/// passed through, any other byte as \ufffd.
void AppendJsonString(std::string* out, std::string_view s);

/// s as a JSON string literal (AppendJsonString's).
std::string JsonQuoted(std::string_view s);

}  // namespace sblimp::common
