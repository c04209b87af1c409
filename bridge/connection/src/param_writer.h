#pragma once
/// @file
/// ParamWriter: the param writes of the connect sequence (cflib's param.py
/// set_value), one at a time, each confirmed by the firmware's echo.
///
/// Input: the param TOC and the options (stabilizer.controller, then
/// param_writes, in order). A name that is missing, read-only or given a
/// value its type cannot hold is a warning and is skipped. State: the
/// planned writes and the one in flight. Sends nothing itself.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sblimp/connection/connection.h"
#include "sblimp/connection/toc.h"
#include "sblimp/crtp/messages.h"

namespace sblimp::connection::detail {

class ParamWriter {
 public:
  /// Plans the writes against this connection's param TOC (replacing any
  /// earlier plan); what cannot be written goes to *warnings.
  void Plan(const Toc& param_toc, const ConnectionOptions& options,
            std::vector<std::string>* warnings);

  /// The write to send now, or nullopt when all are done.
  std::optional<crtp::ParamWriteRequest> Current() const;

  /// A write reply came: true when it answers the write in flight (which
  /// then counts as done; a value not echoed back is a warning).
  bool OnReply(const crtp::ParamWriteReply& reply, std::vector<std::string>* warnings);

  void Reset();

 private:
  struct Write {
    std::string name;
    std::uint16_t id = 0;
    crtp::ParamValue value;
  };
  void PlanOne(const Toc& param_toc, const std::string& full_name, double value,
               std::vector<std::string>* warnings);

  std::vector<Write> writes_;
  std::size_t index_ = 0;  // the write in flight
};

}  // namespace sblimp::connection::detail
