#pragma once
/// @file
/// Json: the small JSON reader sblimp's tools share (sblimp-report reads
/// sim_summary.json and launch.json with it, sblimp-launch prints the
/// world's and the bridge's summaries from theirs).
///
/// ParseJson throws ReportError ("JSON: what at offset N"); ReadJsonObject
/// reads a whole file that must hold one object (ReportError names it).
/// The Read* helpers leave `out` alone when the key is missing or of
/// another kind, so a reader keeps its defaults for fields a writer lacks.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace sblimp::report {

// The smallest JSON reader that is still a parser: the sim summary is ours
// and simple, but a reader that skips what it does not know keeps working
// when the sim adds fields. Numbers keep their text so 64-bit integers
// (seed) are read exactly.
struct Json {
  enum class Kind { kNull, kBool, kNumber, kString, kArray, kObject } kind = Kind::kNull;
  std::string text;  // number text or string value
  bool boolean = false;
  std::vector<Json> items;
  std::map<std::string, Json> members;

  const Json* Get(const std::string& key) const {
    const auto it = members.find(key);
    return it == members.end() ? nullptr : &it->second;
  }
};

Json ParseJson(const std::string& text);
Json ReadJsonObject(const std::string& path);

void ReadNumber(const Json& o, const char* key, double& out);
void ReadNumber(const Json& o, const char* key, std::int64_t& out);
void ReadNumber(const Json& o, const char* key, std::uint64_t& out);
void ReadString(const Json& o, const char* key, std::string& out);
void ReadBool(const Json& o, const char* key, bool& out);

}  // namespace sblimp::report
