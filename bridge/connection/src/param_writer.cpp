#include "param_writer.h"

#include <cmath>

#include "sblimp/crtp/quantize.h"

namespace sblimp::connection::detail {

void ParamWriter::Reset() {
  writes_.clear();
  index_ = 0;
}

void ParamWriter::Plan(const Toc& param_toc, const ConnectionOptions& options,
                       std::vector<std::string>* warnings) {
  Reset();
  if (options.controller >= 0) {
    PlanOne(param_toc, "stabilizer.controller", options.controller, warnings);
  }
  for (const auto& [name, value] : options.param_writes) PlanOne(param_toc, name, value, warnings);
}

void ParamWriter::PlanOne(const Toc& param_toc, const std::string& full, double value,
                          std::vector<std::string>* warnings) {
  const TocItem* item = param_toc.Find(full);
  if (item == nullptr) {
    warnings->push_back("param " + full + " is not in the param TOC; not written");
    return;
  }
  if ((item->type & crtp::kParamReadOnly) != 0) {
    warnings->push_back("param " + full + " is read-only; not written");
    return;
  }
  const auto type = static_cast<crtp::ParamType>(item->type & 0x0F);
  crtp::Result<crtp::ParamValue> v = crtp::Error{crtp::ErrorCode::kBadValue, "param type"};
  switch (type) {
    case crtp::ParamType::kFloat:
    case crtp::ParamType::kDouble: v = crtp::MakeParamFloat(type, value); break;
    case crtp::ParamType::kFp16: break;  // no writer for half floats
    default:
      if (value != std::floor(value)) {
        v = crtp::Error{crtp::ErrorCode::kBadValue, "integer param given a fraction"};
      } else if ((item->type & 0x08) != 0) {
        v = value < 0 ? crtp::Result<crtp::ParamValue>(
                            crtp::Error{crtp::ErrorCode::kOutOfRange, "negative"})
                      : crtp::MakeParamUint(type, static_cast<std::uint64_t>(value));
      } else {
        v = crtp::MakeParamInt(type, static_cast<std::int64_t>(value));
      }
  }
  if (!v.ok()) {
    warnings->push_back("param " + full + ": value " + std::to_string(value) +
                        " does not fit its type (" + v.error().reason + "); not written");
    return;
  }
  writes_.push_back(Write{full, item->id, v.value()});
}

std::optional<crtp::ParamWriteRequest> ParamWriter::Current() const {
  if (index_ >= writes_.size()) return std::nullopt;
  return crtp::ParamWriteRequest{writes_[index_].id, writes_[index_].value};
}

bool ParamWriter::OnReply(const crtp::ParamWriteReply& r, std::vector<std::string>* warnings) {
  if (index_ >= writes_.size() || r.id != writes_[index_].id) return false;
  if (r.value != writes_[index_].value) {
    warnings->push_back("param " + writes_[index_].name +
                        ": the firmware did not echo the value written");
  }
  ++index_;
  return true;
}

}  // namespace sblimp::connection::detail
