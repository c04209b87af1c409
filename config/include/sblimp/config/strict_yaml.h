#pragma once
/// @file
/// StrictMap: a YAML mapping read strictly, for every config file sblimp
/// loads (worlds, swarms). Each key is taken once by the code that knows
/// it; Finish() then rejects every key nobody took. Every error is a
/// ConfigError whose text starts with "SOURCE:LINE:COLUMN: KEY:" (the
/// dotted path of the key), so a user can go straight to the mistake.

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <functional>
#include <initializer_list>
#include <set>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace sblimp::config {

struct ConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// [bytes] The largest config file read: a swarm of a thousand blimps is
/// well under it; anything larger is a mistake (a log, /dev/zero).
inline constexpr std::uintmax_t kMaxConfigBytes = 1u << 20;
/// [levels] The deepest nesting a config may have; sblimp's own files use 5.
inline constexpr int kMaxConfigDepth = 64;
/// [values] The most scalars, lists and mappings a config may expand to,
/// aliases expanded: a thousand-blimp swarm is about 30,000.
inline constexpr std::size_t kMaxConfigNodes = 200000;

/// Parses YAML text; syntax errors become ConfigErrors naming source:line,
/// and so does a key given twice in one mapping ("source:LINE:COLUMN:
/// path.key: is given twice (first on line N)"), which YAML parsers keep
/// silently. Text longer than kMaxConfigBytes is refused as a file is, and
/// so is a tree deeper than kMaxConfigDepth (an alias inside its own anchor
/// is a cycle) or larger than kMaxConfigNodes once aliases are expanded.
YAML::Node ParseYaml(const std::string& text, const std::string& source);
/// Reads a whole file; a ConfigError when it is unreadable, not a regular
/// file (a folder, a device, a pipe) or larger than kMaxConfigBytes.
std::string ReadFile(const std::string& path);

class StrictMap {
 public:
  /// `path` is the dotted key of this mapping ("" at the top); `source`
  /// names the file in errors and must outlive the StrictMap.
  StrictMap(const YAML::Node& node, std::string path, const std::string& source);

  [[noreturn]] void Fail(const YAML::Node& at, const std::string& key, const std::string& why) const;
  /// "SOURCE:LINE:COLUMN: KEY", the prefix every error starts with.
  std::string Where(const YAML::Node& at, const std::string& key) const;

  bool Has(const std::string& key) const { return static_cast<bool>(node_[key]); }
  /// The node under `key` (required), marked as known.
  YAML::Node Take(const std::string& key);
  /// Marks `key` as known without reading it (optional keys read elsewhere).
  void Accept(const std::string& key) { taken_.insert(key); }

  double Number(const std::string& key, double min, double max);
  double Number(const std::string& key, double min, double max, double fallback);
  Eigen::Vector3d Vector(const std::string& key);
  Eigen::Vector3d Vector(const std::string& key, const Eigen::Vector3d& fallback);
  /// A vector whose every element lies in [min, max] (e.g. half extents,
  /// noise levels: quantities that cannot be negative).
  Eigen::Vector3d VectorIn(const std::string& key, double min, double max);
  Eigen::Vector3d VectorIn(const std::string& key, double min, double max,
                           const Eigen::Vector3d& fallback);
  std::string Text(const std::string& key);
  /// A string that must be one of `options`; `fallback` when the key is absent.
  std::string Choice(const std::string& key, std::initializer_list<const char*> options,
                     const char* fallback);
  StrictMap Map(const std::string& key);
  /// Rejects every key of the mapping that was not taken.
  void Finish() const;

  /// Walks a mapping whose leaves are named by dotted paths, nested
  /// ("drag: {x_Nspm: 1}") or written out ("drag.x_Nspm: 1"), calling
  /// on_leaf(owner, key, dotted_name) for each scalar leaf; the callback
  /// takes the key from `owner` (e.g. owner.Number(key, ...)) and may
  /// owner.Fail on it. Nested mappings are finished; a leaf that is neither
  /// scalar nor mapping is an error.
  using LeafFn =
      std::function<void(StrictMap& owner, const std::string& key, const std::string& name)>;
  void ForEachLeaf(const LeafFn& on_leaf, const std::string& prefix = "");

  double ToNumber(const YAML::Node& n, const std::string& key, double min, double max) const;
  /// [m] or whatever the key's unit: each element in [min, max] (default
  /// [-1e4, 1e4], a coordinate).
  Eigen::Vector3d ToVector(const YAML::Node& n, const std::string& key, double min = -1e4,
                           double max = 1e4) const;

  std::string Key(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  const YAML::Node& node() const { return node_; }
  const std::string& path() const { return path_; }
  const std::string& source() const { return source_; }

 private:
  YAML::Node node_;
  std::string path_;
  const std::string& source_;
  std::set<std::string> taken_;
};

}  // namespace sblimp::config
