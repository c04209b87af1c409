#include "sblimp/record/sample_json.h"

#include <cinttypes>
#include <cmath>
#include <cstdio>

#include "sblimp/common/json_string.h"

namespace sblimp::record {

using common::AppendJsonString;

void JsonVisitor::key(const char* name) {
  if (!first_.empty()) {
    if (!first_.back()) out_->push_back(',');
    first_.back() = false;
  }
  if (name != nullptr) {
    AppendJsonString(out_, name);
    out_->push_back(':');
  }
}

void JsonVisitor::open(char c) {
  out_->push_back(c);
  first_.push_back(true);
}

void JsonVisitor::close(char c) {
  out_->push_back(c);
  if (!first_.empty()) first_.pop_back();
}

void JsonVisitor::value(const char* name, double x) {
  key(name);
  if (!std::isfinite(x)) {
    *out_ += "null";
    return;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  *out_ += buf;
}

void JsonVisitor::value(const char* name, std::int64_t x) {
  key(name);
  char buf[24];
  std::snprintf(buf, sizeof buf, "%" PRId64, x);
  *out_ += buf;
}

void JsonVisitor::value(const char* name, std::uint64_t x) {
  key(name);
  char buf[24];
  std::snprintf(buf, sizeof buf, "%" PRIu64, x);
  *out_ += buf;
}

void JsonVisitor::value(const char* name, bool x) {
  key(name);
  *out_ += x ? "true" : "false";
}

void JsonVisitor::value(const char* name, const char* text) {
  key(name);
  AppendJsonString(out_, text);
}

}  // namespace sblimp::record
