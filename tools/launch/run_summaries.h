#pragma once
// The world's and the bridge's run summaries for people, read from the
// JSON files they write (sim_summary.json, bridge_summary.json) and set in
// the words the processes print at their end (SimRunSummary::Text,
// BridgeRunSummary::Text), so the launcher shows the same text without
// scraping their logs.

#include <optional>
#include <string>

#include "sblimp/report/json.h"

namespace sblimp::launch {

/// sblimp-sim's summary block, from a parsed sim_summary.json.
std::string SimSummaryText(const report::Json& summary);
/// sblimp-bridge's summary block, from a parsed bridge_summary.json.
std::string BridgeSummaryText(const report::Json& summary);

/// The text of the summary file at path, formatted by `format`; nullopt
/// when there is no such file (the process did not get to write it). A
/// file that does not parse gives a line that says so.
std::optional<std::string> SummaryFileText(const std::string& path,
                                           std::string (*format)(const report::Json&));

}  // namespace sblimp::launch
