#include "toc_fetcher.h"

#include <optional>
#include <utility>

namespace sblimp::connection::detail {

void TocFetcher::Reset() {
  toc_ = Toc{};
  status_ = TocStatus{};
  next_index_ = 0;
}

crtp::Message TocFetcher::InfoRequest() const {
  if (kind_ == TocKind::kLog) return crtp::LogTocInfoRequest{};
  return crtp::ParamTocInfoRequest{};
}

const char* TocFetcher::InfoRequestName() const {
  return kind_ == TocKind::kLog ? "the log TOC info request" : "the param TOC info request";
}

const char* TocFetcher::ItemRequestName() const {
  return kind_ == TocKind::kLog ? "a log TOC item request" : "a param TOC item request";
}

crtp::Message TocFetcher::ItemRequest() {
  ++status_.items_requested;
  if (kind_ == TocKind::kLog) return crtp::LogTocItemRequest{next_index_};
  return crtp::ParamTocItemRequest{next_index_};
}

bool TocFetcher::OnInfo(std::uint16_t count, std::uint32_t crc,
                        std::vector<std::string>* warnings, crtp::Message* next) {
  status_.count = count;
  status_.crc = crc;
  toc_ = Toc{};
  toc_.crc = crc;
  bool corrupt = false;
  std::optional<Toc> cached = cache_->Load(kind_, crc, &corrupt);
  if (cached && cached->items.size() != count) {
    cached.reset();
    corrupt = true;
  }
  if (corrupt) {
    warnings->push_back(std::string(ToString(kind_)) + " TOC cache file " +
                        cache_->PathFor(kind_, crc) + " was corrupt; downloading again");
  }
  if (cached) {
    toc_ = std::move(*cached);
    status_.from_cache = true;
    status_.known = true;
    return true;
  }
  if (count == 0) {
    Store(warnings);
    status_.known = true;
    return true;
  }
  next_index_ = 0;
  *next = ItemRequest();
  return false;
}

TocFetcher::ItemOutcome TocFetcher::OnItem(std::uint16_t id, std::uint8_t type,
                                           const crtp::Name& group, const crtp::Name& name,
                                           std::vector<std::string>* warnings,
                                           crtp::Message* next) {
  if (id != next_index_) return ItemOutcome::kIgnored;
  toc_.items.push_back(TocItem{id, type, std::string(group.view()), std::string(name.view())});
  if (toc_.items.size() < status_.count) {
    ++next_index_;
    *next = ItemRequest();
    return ItemOutcome::kNext;
  }
  Store(warnings);
  status_.known = true;
  return ItemOutcome::kDone;
}

void TocFetcher::Store(std::vector<std::string>* warnings) {
  std::string err;
  if (!cache_->Store(kind_, toc_, &err)) warnings->push_back(std::string("TOC cache: ") + err);
}

}  // namespace sblimp::connection::detail
