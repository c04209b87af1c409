#pragma once
/// @file
/// Toc and TocCache: a Crazyflie's log or param table of contents, and the
/// on-disk cache that lets a reconnect skip the item download.
///
/// Contract
/// - A Toc is what TOC_INFO_V2 and TOC_ITEM_V2 replies carry: a CRC, a count
///   and `count` items (id, type byte, group, name). Lookups are by
///   "group.name"; ids come from the firmware and are never assumed.
/// - TocCache keeps one text file per (kind, CRC) in a directory:
///   `log-<crc as 8 hex digits>.toc` / `param-<crc>.toc`. Format, one record
///   a line (names are printable ASCII without spaces, so fields split on
///   spaces):
///       sblimp-toc 1
///       kind log
///       crc 0x1234abcd
///       count 3
///       <id> <type byte, decimal> <group> <name>     (count lines)
///   Load() refuses (returns nullopt) a file that is missing or does not
///   parse exactly (wrong kind/CRC/count, bad numbers, bad names, duplicate
///   ids): the caller then downloads the items and Store()s them again,
///   which rewrites the bad file. Store() writes a temporary file and
///   renames it, so a reader in another process never sees half a file.
/// - Like cflib's toccache.py the key is the CRC; unlike it, log and param
///   TOCs never share a file.
/// - DefaultTocCacheDir(): $XDG_CACHE_HOME/sblimp/toc, else
///   $HOME/.cache/sblimp/toc, else "" (no cache).

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace sblimp::connection {

enum class TocKind : std::uint8_t { kLog, kParam };
const char* ToString(TocKind kind);  ///< "log" / "param"

struct TocItem {
  std::uint16_t id = 0;
  std::uint8_t type = 0;  ///< log: type & 0x0F is a crtp::LogType; param: metadata byte
  std::string group;
  std::string name;
};

struct Toc {
  std::uint32_t crc = 0;
  std::vector<TocItem> items;  ///< in download order (index order)

  /// The item named "group.name", or null.
  const TocItem* Find(const std::string& group, const std::string& name) const;
  const TocItem* Find(const std::string& full_name) const;  ///< "group.name"
};

/// The default cache directory (see the file contract); "" when neither
/// XDG_CACHE_HOME nor HOME is set.
std::string DefaultTocCacheDir();

class TocCache {
 public:
  /// dir "" disables the cache (Load misses, Store does nothing).
  explicit TocCache(std::string dir) : dir_(std::move(dir)) {}

  const std::string& dir() const { return dir_; }
  /// The file a (kind, crc) pair lives in ("" when disabled).
  std::string PathFor(TocKind kind, std::uint32_t crc) const;
  /// The cached TOC, or nullopt when missing or corrupt (see contract);
  /// *corrupt (if given) is set when a file exists but did not parse.
  std::optional<Toc> Load(TocKind kind, std::uint32_t crc, bool* corrupt = nullptr) const;
  /// Writes (or rewrites) the file; false with *error set on I/O failure.
  bool Store(TocKind kind, const Toc& toc, std::string* error = nullptr) const;

 private:
  std::string dir_;
};

}  // namespace sblimp::connection
