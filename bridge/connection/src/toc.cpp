#include "sblimp/connection/toc.h"

#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <system_error>

#include "sblimp/crtp/fixed.h"

namespace sblimp::connection {

namespace fs = std::filesystem;

const char* ToString(TocKind kind) { return kind == TocKind::kLog ? "log" : "param"; }

const TocItem* Toc::Find(const std::string& group, const std::string& name) const {
  for (const TocItem& item : items) {
    if (item.group == group && item.name == name) return &item;
  }
  return nullptr;
}

const TocItem* Toc::Find(const std::string& full_name) const {
  const auto dot = full_name.find('.');
  if (dot == std::string::npos) return nullptr;
  return Find(full_name.substr(0, dot), full_name.substr(dot + 1));
}

std::string DefaultTocCacheDir() {
  const char* xdg = std::getenv("XDG_CACHE_HOME");
  if (xdg != nullptr && xdg[0] == '/') return std::string(xdg) + "/sblimp/toc";
  const char* home = std::getenv("HOME");
  if (home != nullptr && home[0] != '\0') return std::string(home) + "/.cache/sblimp/toc";
  return "";
}

namespace {

constexpr const char* kMagic = "sblimp-toc";
constexpr int kFormatVersion = 1;

bool ValidName(const std::string& s) {
  crtp::Name n;
  return crtp::Name::Make(s, &n);
}

// Parses an unsigned decimal or 0x-hex number that must fit max.
bool ParseUnsigned(const std::string& s, unsigned long long max, unsigned long long* out) {
  if (s.empty() || s[0] == '-' || s[0] == '+') return false;
  errno = 0;
  char* end = nullptr;
  const unsigned long long v = std::strtoull(s.c_str(), &end, 0);
  if (errno != 0 || end == s.c_str() || *end != '\0' || v > max) return false;
  *out = v;
  return true;
}

}  // namespace

std::string TocCache::PathFor(TocKind kind, std::uint32_t crc) const {
  if (dir_.empty()) return "";
  char name[32];
  std::snprintf(name, sizeof(name), "%s-%08x.toc", ToString(kind), static_cast<unsigned>(crc));
  return (fs::path(dir_) / name).string();
}

std::optional<Toc> TocCache::Load(TocKind kind, std::uint32_t crc, bool* corrupt) const {
  if (corrupt != nullptr) *corrupt = false;
  if (dir_.empty()) return std::nullopt;
  std::ifstream in(PathFor(kind, crc));
  if (!in) return std::nullopt;
  auto bad = [corrupt]() -> std::optional<Toc> {
    if (corrupt != nullptr) *corrupt = true;
    return std::nullopt;
  };

  std::string line, key, value, extra;
  auto header_line = [&](const char* want_key, std::string* val) {
    if (!std::getline(in, line)) return false;
    std::istringstream ls(line);
    if (!(ls >> key >> *val) || key != want_key || (ls >> extra)) return false;
    return true;
  };
  unsigned long long n = 0;
  if (!header_line(kMagic, &value) || value != std::to_string(kFormatVersion)) return bad();
  if (!header_line("kind", &value) || value != ToString(kind)) return bad();
  if (!header_line("crc", &value) || !ParseUnsigned(value, 0xFFFFFFFFull, &n) || n != crc) {
    return bad();
  }
  unsigned long long count = 0;
  if (!header_line("count", &value) || !ParseUnsigned(value, 0xFFFFull, &count)) return bad();

  Toc toc;
  toc.crc = crc;
  toc.items.reserve(static_cast<std::size_t>(count));
  std::set<std::uint16_t> ids;
  for (unsigned long long i = 0; i < count; ++i) {
    if (!std::getline(in, line)) return bad();
    std::istringstream ls(line);
    std::string id_s, type_s;
    TocItem item;
    if (!(ls >> id_s >> type_s >> item.group >> item.name) || (ls >> extra)) return bad();
    unsigned long long id = 0, type = 0;
    if (!ParseUnsigned(id_s, 0xFFFFull, &id) || !ParseUnsigned(type_s, 0xFFull, &type)) {
      return bad();
    }
    if (!ValidName(item.group) || !ValidName(item.name)) return bad();
    item.id = static_cast<std::uint16_t>(id);
    item.type = static_cast<std::uint8_t>(type);
    if (!ids.insert(item.id).second) return bad();
    toc.items.push_back(std::move(item));
  }
  // Trailing garbage (other than blank lines) means the file is not ours.
  while (std::getline(in, line)) {
    if (line.find_first_not_of(" \t\r") != std::string::npos) return bad();
  }
  return toc;
}

bool TocCache::Store(TocKind kind, const Toc& toc, std::string* error) const {
  if (dir_.empty()) return true;
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) {
    if (error != nullptr) *error = "cannot create " + dir_ + ": " + ec.message();
    return false;
  }
  const std::string path = PathFor(kind, toc.crc);
  // Unique per writer so two bridge processes never interleave one temp file.
  const std::string tmp = path + ".tmp" + std::to_string(reinterpret_cast<std::uintptr_t>(this)) +
                          "." + std::to_string(static_cast<long long>(::getpid()));
  {
    std::ofstream out(tmp, std::ios::trunc);
    if (!out) {
      if (error != nullptr) *error = "cannot write " + tmp;
      return false;
    }
    char crc_hex[16];
    std::snprintf(crc_hex, sizeof(crc_hex), "0x%08x", static_cast<unsigned>(toc.crc));
    out << kMagic << ' ' << kFormatVersion << '\n'
        << "kind " << ToString(kind) << '\n'
        << "crc " << crc_hex << '\n'
        << "count " << toc.items.size() << '\n';
    for (const TocItem& item : toc.items) {
      out << item.id << ' ' << static_cast<unsigned>(item.type) << ' ' << item.group << ' '
          << item.name << '\n';
    }
    out.flush();
    if (!out) {
      if (error != nullptr) *error = "cannot write " + tmp;
      fs::remove(tmp, ec);
      return false;
    }
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    if (error != nullptr) *error = "cannot rename to " + path + ": " + ec.message();
    fs::remove(tmp, ec);
    return false;
  }
  return true;
}

}  // namespace sblimp::connection
