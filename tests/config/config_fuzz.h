#pragma once
// What the config loaders' libFuzzer targets share (swarm_config_fuzz.cpp,
// world_config_fuzz.cpp): an input is loaded; a ConfigError is a refusal,
// any other exception and any broken invariant of a loaded config is a
// failure (abort, so libFuzzer and the replay both stop on it).

#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "sblimp/config/strict_yaml.h"

namespace sblimp::fuzz {

[[noreturn]] inline void Fail(const char* what, const std::string& detail = "") {
  std::fprintf(stderr, "config fuzz: property broken: %s %s\n", what, detail.c_str());
  std::abort();
}

inline void Require(bool ok, const char* what) {
  if (!ok) Fail(what);
}

inline bool FiniteIn(double v, double lo, double hi) {
  return std::isfinite(v) && v >= lo && v <= hi;
}
inline bool FiniteIn(const Eigen::Vector3d& v, double lo, double hi) {
  return v.allFinite() && v.minCoeff() >= lo && v.maxCoeff() <= hi;
}

/// Counts of the replay, and the last refusal's text (per-seed report).
struct Counts {
  long accepted = 0;
  long refused = 0;
  std::string last_refusal;
};
inline Counts& counts() {
  static Counts c;
  return c;
}

/// Runs `load_and_check` on one input: 1 when it loaded, 0 when the loader
/// refused it with a ConfigError (which must say where: "SOURCE:"), and
/// aborts on anything else.
template <typename F>
int LoadOrRefuse(const char* source, F&& load_and_check) {
  try {
    load_and_check();
    return 1;
  } catch (const config::ConfigError& e) {
    if (std::string(e.what()).rfind(source, 0) != 0)
      Fail("a refusal does not name the source:", e.what());
    counts().last_refusal = e.what();
    return 0;
  } catch (const std::exception& e) {
    Fail("an exception other than ConfigError:", e.what());
  } catch (...) {
    Fail("a non-standard exception");
  }
}

/// Counts of the replay (and of the last libFuzzer run, for the report).

}  // namespace sblimp::fuzz
