#pragma once
/// @file
/// TocFetcher: fetches one table of contents (log or param) during the
/// connect sequence, as cflib's toc.py TocFetcher does, using the on-disk
/// TocCache (toccache.py) to skip the item download when the CRC is known.
///
/// Input: the TOC info reply (count, CRC) and the item replies, in order.
/// Output: the next request to send (an item request) or "done"; the Toc
/// and its TocStatus. State: the item being asked for. Sends nothing
/// itself: the Connection sends what it returns and times the retries.

#include <cstdint>
#include <string>
#include <vector>

#include "sblimp/connection/connection.h"
#include "sblimp/connection/toc.h"
#include "sblimp/crtp/messages.h"

namespace sblimp::connection::detail {

class TocFetcher {
 public:
  /// cache outlives the fetcher (both belong to one Connection).
  TocFetcher(TocKind kind, const TocCache& cache) : kind_(kind), cache_(&cache) {}

  /// Forgets the TOC: a new connection asks again.
  void Reset();

  /// The request that starts the fetch (LogTocInfoRequest / ParamTocInfoRequest).
  crtp::Message InfoRequest() const;
  const char* InfoRequestName() const;  ///< for "no reply to ..." reasons
  const char* ItemRequestName() const;

  /// The info reply came. True when the TOC is complete (from the cache, or
  /// empty); else *next is the first item request. A corrupt cache file or a
  /// failed store adds a line to *warnings.
  bool OnInfo(std::uint16_t count, std::uint32_t crc, std::vector<std::string>* warnings,
              crtp::Message* next);

  enum class ItemOutcome : std::uint8_t {
    kIgnored,  ///< not the item asked for (a late duplicate; cflib ignores it too)
    kNext,     ///< stored; *next is the following item request
    kDone,     ///< stored; the TOC is complete (and written to the cache)
  };
  ItemOutcome OnItem(std::uint16_t id, std::uint8_t type, const crtp::Name& group,
                     const crtp::Name& name, std::vector<std::string>* warnings,
                     crtp::Message* next);

  /// The Connection re-sent the current item request after a timeout.
  void CountItemResend() { ++status_.items_requested; }

  const Toc& toc() const { return toc_; }
  const TocStatus& status() const { return status_; }

 private:
  crtp::Message ItemRequest();
  void Store(std::vector<std::string>* warnings);

  TocKind kind_;
  const TocCache* cache_;
  Toc toc_;
  TocStatus status_;
  std::uint16_t next_index_ = 0;  // the item being requested
};

}  // namespace sblimp::connection::detail
