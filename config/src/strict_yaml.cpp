#include "sblimp/config/strict_yaml.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace sblimp::config {

namespace {

// Walks the whole tree once, depth first, before any loader reads it:
//  - a key given twice in one mapping is an error at its second place;
//  - a tree deeper than kMaxConfigDepth is refused. An alias used inside
//    its own anchor (`a: &x {b: *x}`) makes yaml-cpp build a cycle, which
//    is infinitely deep: this is where it stops, so no loader recurses on it;
//  - a tree of more than kMaxConfigNodes nodes is refused: aliases of
//    aliases expand exponentially (a "billion laughs" file of 1 KiB).
// `path` is the dotted key path of `node` ("" at the top).
struct TreeWalk {
  const std::string& source;
  std::size_t nodes = 0;

  [[noreturn]] void Refuse(const YAML::Node& node, const std::string& path,
                           const std::string& why) const {
    std::ostringstream msg;
    const YAML::Mark mark = node.Mark();
    msg << source << ":";
    if (mark.line >= 0) msg << mark.line + 1 << ":" << mark.column + 1 << ":";
    msg << " " << (path.empty() ? "(top)" : path) << ": " << why;
    throw ConfigError(msg.str());
  }

  void Visit(const YAML::Node& node, const std::string& path, int depth) {
    if (depth > kMaxConfigDepth)
      Refuse(node, path, "nests deeper than " + std::to_string(kMaxConfigDepth) +
                             " levels (an alias used inside its own anchor?)");
    if (++nodes > kMaxConfigNodes)
      Refuse(node, path, "the file expands to more than " + std::to_string(kMaxConfigNodes) +
                             " values (aliases of aliases?)");
    if (node.IsSequence()) {
      for (std::size_t i = 0; i < node.size(); ++i)
        Visit(node[i], path + "[" + std::to_string(i) + "]", depth + 1);
      return;
    }
    if (!node.IsMap()) return;
    std::map<std::string, int> first_line;
    for (const auto& item : node) {
      const std::string key = item.first.IsScalar() ? item.first.Scalar() : "?";
      const std::string at = path.empty() ? key : path + "." + key;
      const YAML::Mark mark = item.first.Mark();
      const auto [it, added] = first_line.emplace(key, mark.line + 1);
      if (!added) {
        std::ostringstream msg;
        msg << source << ":" << mark.line + 1 << ":" << mark.column + 1 << ": " << at
            << ": is given twice (first on line " << it->second << ")";
        throw ConfigError(msg.str());
      }
      Visit(item.second, at, depth + 1);
    }
  }
};

}  // namespace

YAML::Node ParseYaml(const std::string& text, const std::string& source) {
  // Text from anywhere (a file, a test, a fuzzer) obeys the files' limit.
  if (text.size() > kMaxConfigBytes)
    throw ConfigError(source + ": is " + std::to_string(text.size()) + " bytes, more than the " +
                      std::to_string(kMaxConfigBytes) + " a config file may have");
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    std::ostringstream msg;
    msg << source << ":" << e.mark.line + 1 << ":" << e.mark.column + 1 << ": " << e.msg;
    throw ConfigError(msg.str());
  }
  TreeWalk{source}.Visit(root, "", 0);
  return root;
}

std::string ReadFile(const std::string& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) throw ConfigError(path + ": cannot be read");
  if (!std::filesystem::is_regular_file(status))
    throw ConfigError(path + ": is not a regular file");
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (!ec && size > kMaxConfigBytes)
    throw ConfigError(path + ": is " + std::to_string(size) + " bytes, more than the " +
                      std::to_string(kMaxConfigBytes) + " a config file may have");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw ConfigError(path + ": cannot be read");
  std::string text(static_cast<std::size_t>(kMaxConfigBytes) + 1, '\0');
  f.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(f.gcount()));
  if (text.size() > kMaxConfigBytes)  // it grew while being read
    throw ConfigError(path + ": is more than the " + std::to_string(kMaxConfigBytes) +
                      " bytes a config file may have");
  return text;
}

StrictMap::StrictMap(const YAML::Node& node, std::string path, const std::string& source)
    : node_(node), path_(std::move(path)), source_(source) {
  if (!node_.IsMap()) Fail(node_, path_.empty() ? "(top)" : path_, "must be a mapping");
}

std::string StrictMap::Where(const YAML::Node& at, const std::string& key) const {
  std::ostringstream msg;
  const YAML::Mark mark = at.Mark();
  msg << source_ << ":";
  if (mark.line >= 0) msg << mark.line + 1 << ":" << mark.column + 1 << ":";
  msg << " " << key;
  return msg.str();
}

void StrictMap::Fail(const YAML::Node& at, const std::string& key, const std::string& why) const {
  throw ConfigError(Where(at, key) + ": " + why);
}

YAML::Node StrictMap::Take(const std::string& key) {
  taken_.insert(key);
  const YAML::Node n = node_[key];
  if (!n) Fail(node_, Key(key), "is required");
  return n;
}

double StrictMap::Number(const std::string& key, double min, double max) {
  return ToNumber(Take(key), Key(key), min, max);
}

double StrictMap::Number(const std::string& key, double min, double max, double fallback) {
  if (Has(key)) return Number(key, min, max);
  taken_.insert(key);
  return fallback;
}

Eigen::Vector3d StrictMap::Vector(const std::string& key) { return ToVector(Take(key), Key(key)); }

Eigen::Vector3d StrictMap::Vector(const std::string& key, const Eigen::Vector3d& fallback) {
  if (Has(key)) return Vector(key);
  taken_.insert(key);
  return fallback;
}

Eigen::Vector3d StrictMap::VectorIn(const std::string& key, double min, double max) {
  return ToVector(Take(key), Key(key), min, max);
}

Eigen::Vector3d StrictMap::VectorIn(const std::string& key, double min, double max,
                                    const Eigen::Vector3d& fallback) {
  if (Has(key)) return VectorIn(key, min, max);
  taken_.insert(key);
  return fallback;
}

std::string StrictMap::Text(const std::string& key) {
  const YAML::Node n = Take(key);
  if (!n.IsScalar()) Fail(n, Key(key), "must be a string");
  return n.Scalar();
}

std::string StrictMap::Choice(const std::string& key, std::initializer_list<const char*> options,
                              const char* fallback) {
  if (!Has(key)) {
    taken_.insert(key);
    return fallback;
  }
  const std::string value = Text(key);
  std::string list;  // "a, b or c"
  std::size_t i = 0;
  for (const char* option : options) {
    if (value == option) return value;
    list += (i == 0 ? "" : i + 1 == options.size() ? " or " : ", ") + std::string(option);
    ++i;
  }
  Fail(node_[key], Key(key), "must be " + list);
}

void StrictMap::ForEachLeaf(const LeafFn& on_leaf, const std::string& prefix) {
  for (const auto& item : node_) {
    const std::string key = item.first.Scalar();
    if (item.second.IsMap()) {
      StrictMap inner = Map(key);
      inner.ForEachLeaf(on_leaf, prefix + key + ".");
      inner.Finish();
    } else if (item.second.IsScalar()) {
      on_leaf(*this, key, prefix + key);
    } else {
      Fail(item.first, Key(key), "must be a number or a mapping");
    }
  }
}

StrictMap StrictMap::Map(const std::string& key) { return StrictMap(Take(key), Key(key), source_); }

void StrictMap::Finish() const {
  for (const auto& item : node_) {
    const std::string key = item.first.Scalar();
    if (!taken_.count(key)) Fail(item.first, Key(key), "is not a known key");
  }
}

double StrictMap::ToNumber(const YAML::Node& n, const std::string& key, double min,
                           double max) const {
  if (!n.IsScalar()) Fail(n, key, "must be a number");
  double v = 0;
  if (!YAML::convert<double>::decode(n, v)) Fail(n, key, "'" + n.Scalar() + "' is not a number");
  if (!std::isfinite(v) || v < min || v > max) {
    std::ostringstream why;
    why << "= " << n.Scalar() << " is outside [" << min << ", " << max << "]";
    Fail(n, key, why.str());
  }
  return v;
}

Eigen::Vector3d StrictMap::ToVector(const YAML::Node& n, const std::string& key, double min,
                                    double max) const {
  if (!n.IsSequence() || n.size() != 3) Fail(n, key, "must be a list of 3 numbers");
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i)
    v[i] = ToNumber(n[static_cast<std::size_t>(i)], key + "[" + std::to_string(i) + "]", min, max);
  return v;
}

}  // namespace sblimp::config
