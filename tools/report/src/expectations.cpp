// CheckExpectations and the JUnit XML report (expectations.h).

#include "sblimp/report/expectations.h"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <tuple>

#include "sblimp/report/report.h"

namespace sblimp::report {
namespace {

std::string Num(double x, const char* format = "%g") {
  char b[48];
  std::snprintf(b, sizeof b, format, x);
  return b;
}

// How each key compares, for the printed line.
const char* Comparison(const std::string& key) {
  if (key == "contacts_min") return ">=";
  return "<=";
}

const VehicleScore* FindVehicle(const RunScore& score, std::uint16_t id) {
  for (const VehicleScore& v : score.vehicles)
    if (v.id == id) return &v;
  return nullptr;
}

struct Checker {
  std::vector<ExpectationResult>& out;
  std::uint16_t vehicle;
  void Add(const std::string& key, const std::string& expected, const std::string& measured,
           bool passed, const std::string& why) const {
    ExpectationResult r;
    r.vehicle = vehicle;
    r.key = key;
    r.expected = expected;
    r.measured = measured;
    r.passed = passed;
    r.why = passed ? "" : why;
    out.push_back(r);
  }
  // A check that cannot be measured: a failure, never a silent pass.
  void Unmeasured(const std::string& key, const std::string& expected, const std::string& why) const {
    Add(key, expected, "-", false, why);
  }
};

// Why a vehicle's contact-based check cannot be measured; "" when it can.
std::string ContactsMissing(const VehicleScore* v, std::uint16_t id) {
  if (v == nullptr) return "vehicle " + std::to_string(id) + " is not in the recording";
  if (!v->recovery.has_contact_table) return "the recording has no ContactEvent table";
  return "";
}

void CheckRecovery(const VehicleScore* v, const VehicleExpectations& e, const Checker& c) {
  if (e.recovered_within_s) {
    const double limit = *e.recovered_within_s;
    const std::string expected = Num(limit) + " s";
    const std::string key = "recovered_within_s";
    if (const std::string missing = ContactsMissing(v, e.vehicle); !missing.empty()) {
      c.Unmeasured(key, expected, missing);
    } else if (v->recovery.episodes.empty()) {
      c.Add(key, expected, "no contact", false,
            "it had no contact to recover from (0 ContactEvent rows)");
    } else {
      const auto& eps = v->recovery.episodes;
      std::size_t worst = 0;
      bool never = false;
      for (std::size_t k = 0; k < eps.size() && !never; ++k) {
        if (!eps[k].recovered) {
          worst = k;
          never = true;
        } else if (eps[k].recovery_s > eps[worst].recovery_s) {
          worst = k;
        }
      }
      const RecoveryEpisode& w = eps[worst];
      const std::string episode = "episode " + std::to_string(worst + 1) + " of " +
                                  std::to_string(eps.size()) + " (first contact at " +
                                  Num(w.first_contact_s, "%.2f s") + ")";
      if (never)
        c.Add(key, expected, "never recovered", false,
              "never recovered: " + episode + ": " + w.unrecovered_why);
      else
        c.Add(key, expected, Num(w.recovery_s, "%.2f s"), w.recovery_s <= limit,
              "recovered after " + Num(w.recovery_s, "%.2f s") + ", more than " + expected + ": " +
                  episode);
    }
  }
  if (e.max_excursion_m) {
    const double limit = *e.max_excursion_m;
    const std::string expected = Num(limit) + " m";
    const std::string key = "max_excursion_m";
    if (const std::string missing = ContactsMissing(v, e.vehicle); !missing.empty()) {
      c.Unmeasured(key, expected, missing);
    } else if (v->recovery.episodes.empty()) {
      c.Add(key, expected, "no contact", false,
            "it had no contact to measure an excursion from (0 ContactEvent rows)");
    } else {
      const auto& eps = v->recovery.episodes;
      double largest = -1.0;
      std::size_t at = 0;
      for (std::size_t k = 0; k < eps.size(); ++k) {
        if (std::isnan(eps[k].max_excursion_m)) {
          c.Unmeasured(key, expected,
                       "episode " + std::to_string(k + 1) + " (first contact at " +
                           Num(eps[k].first_contact_s, "%.2f s") +
                           ") has no joined truth and reference sample to measure");
          return;
        }
        if (eps[k].max_excursion_m > largest) {
          largest = eps[k].max_excursion_m;
          at = k;
        }
      }
      c.Add(key, expected, Num(largest, "%.4f m"), largest <= limit,
            Num(largest, "%.4f m") + " off its reference at " +
                Num(eps[at].max_excursion_at_s, "%.2f s") + " (episode " + std::to_string(at + 1) +
                "), more than " + expected);
    }
  }
}

void CheckContacts(const VehicleScore* v, const VehicleExpectations& e, const Checker& c) {
  for (const auto& [key, bound, is_min] :
       {std::tuple{"contacts_min", e.contacts_min, true}, std::tuple{"contacts_max", e.contacts_max, false}}) {
    if (!bound) continue;
    const std::string expected = std::to_string(*bound);
    if (const std::string missing = ContactsMissing(v, e.vehicle); !missing.empty()) {
      c.Unmeasured(key, expected, missing);
      continue;
    }
    const std::int64_t n = v->contacts;
    const bool ok = is_min ? n >= *bound : n <= *bound;
    c.Add(key, expected, std::to_string(n), ok,
          std::to_string(n) + " ContactEvent row" + (n == 1 ? "" : "s") + ", " +
              (is_min ? "fewer than " : "more than ") + expected);
  }
}

void CheckTracking(const VehicleScore* v, const VehicleExpectations& e, double settle_s,
                   const Checker& c) {
  if (!e.mean_error_m) return;
  const double limit = *e.mean_error_m;
  const std::string expected = Num(limit) + " m";
  if (v == nullptr) {
    c.Unmeasured("mean_error_m", expected, "vehicle " + std::to_string(e.vehicle) + " is not in the recording");
  } else if (v->samples == 0) {
    c.Unmeasured("mean_error_m", expected,
                 "no joined truth and reference sample after the first " + Num(settle_s) + " s");
  } else {
    c.Add("mean_error_m", expected, Num(v->mean_position_error_m, "%.4f m"),
          v->mean_position_error_m <= limit,
          "mean position error " + Num(v->mean_position_error_m, "%.4f m") + " over " +
              std::to_string(v->samples) + " samples, more than " + expected);
  }
}

std::string Attr(const char* name, const std::string& value) {
  return std::string(" ") + name + "=\"" + XmlEscaped(value) + "\"";
}

}  // namespace

std::string ExpectationResult::Line() const {
  char b[512];
  std::snprintf(b, sizeof b, "  vehicle %-5u  %-18s  %2s %-10s  measured %-16s  %s", vehicle,
                key.c_str(), Comparison(key), expected.c_str(), measured.c_str(),
                passed ? "pass" : "FAIL");
  return passed ? std::string(b) : std::string(b) + ": " + why;
}

std::string ExpectationResult::Reason() const {
  return "expectation failed: vehicle " + std::to_string(vehicle) + " " + key + " " + expected +
         ": " + why;
}

std::vector<ExpectationResult> CheckExpectations(const RunScore& score,
                                                 const std::vector<VehicleExpectations>& expect) {
  std::vector<ExpectationResult> out;
  for (const VehicleExpectations& e : expect) {
    const Checker c{out, e.vehicle};
    const VehicleScore* v = FindVehicle(score, e.vehicle);
    CheckRecovery(v, e, c);
    CheckContacts(v, e, c);
    CheckTracking(v, e, score.settle_s, c);
  }
  return out;
}

std::string XmlEscaped(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char ch : text) {
    const auto u = static_cast<unsigned char>(ch);
    switch (ch) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      case '\t': out += "&#9;"; break;
      case '\n': out += "&#10;"; break;
      case '\r': out += "&#13;"; break;
      default: out += (u < 0x20 || u == 0x7f) ? '?' : ch;
    }
  }
  return out;
}

std::string JUnitXml(const RunScore& score, const std::string& suite) {
  const std::string suite_name = "sblimp." + suite;
  std::size_t failures = score.verdict.clean ? 0 : 1;
  for (const ExpectationResult& r : score.expectations) failures += r.passed ? 0 : 1;
  const std::size_t tests = 1 + score.expectations.size();
  const std::string time =
      score.sim && score.sim->wall_time_s > 0 ? Attr("time", Num(score.sim->wall_time_s, "%.3f")) : "";
  std::ostringstream o;
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<testsuites" << Attr("name", "sblimp") << Attr("tests", std::to_string(tests))
    << Attr("failures", std::to_string(failures)) << Attr("errors", "0") << time << ">\n"
    << "  <testsuite" << Attr("name", suite_name) << Attr("tests", std::to_string(tests))
    << Attr("failures", std::to_string(failures)) << Attr("errors", "0") << Attr("skipped", "0")
    << time << ">\n";
  o << "    <properties>\n";
  auto property = [&](const char* name, const std::string& value) {
    o << "      <property" << Attr("name", name) << Attr("value", value) << "/>\n";
  };
  property("vehicles", std::to_string(score.vehicles.size()));
  property("sim_time_s", Num(score.sim_time_s, "%.3f"));
  property("settle_s", Num(score.settle_s));
  if (score.sim) {
    property("mode", score.sim->mode);
    property("world", score.sim->world);
    property("seed", std::to_string(score.sim->seed));
    property("truth_digest", score.sim->truth_digest);
  }
  o << "    </properties>\n";

  // The verdict: what every run tells CI, expectations or not.
  o << "    <testcase" << Attr("classname", suite_name) << Attr("name", "verdict") << time << ">\n";
  if (!score.verdict.clean) {
    std::string reasons;
    for (const std::string& r : score.verdict.reasons) reasons += r + "\n";
    o << "      <failure" << Attr("message", score.verdict.Line()) << Attr("type", "verdict") << ">"
      << XmlEscaped(reasons) << "</failure>\n";
  }
  o << "      <system-out>" << XmlEscaped(score.verdict.Line()) << "</system-out>\n"
    << "    </testcase>\n";

  for (const ExpectationResult& r : score.expectations) {
    o << "    <testcase" << Attr("classname", suite_name + ".vehicle" + std::to_string(r.vehicle))
      << Attr("name", r.key) << ">";
    if (r.passed) {
      o << "\n      <system-out>" << XmlEscaped(r.Line()) << "</system-out>\n";
    } else {
      const std::string message = "measured " + r.measured + ", expected " +
                                  Comparison(r.key) + " " + r.expected + ": " + r.why;
      o << "\n      <failure" << Attr("message", message) << Attr("type", "expectation") << ">"
        << XmlEscaped(r.Reason()) << "</failure>\n";
    }
    o << "    </testcase>\n";
  }
  o << "  </testsuite>\n</testsuites>\n";
  return o.str();
}

}  // namespace sblimp::report
