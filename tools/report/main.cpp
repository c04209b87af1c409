// sblimp-report: how well each blimp of a recorded run tracked its
// reference, as a table, summary.json and plots.
//
//   sblimp-report RUN_DIR [--settle S] [--recovery-tolerance M]
//                 [--recovery-hold S] [--junit FILE]
//
// Reads RUN_DIR/recording.sqlite (and RUN_DIR/sim_summary.json and
// RUN_DIR/launch.json when present), prints the table, the contacts and
// their recovery (recovery.h), the swarm file's expectations (from
// launch.json, expectations.h) and the run's verdict (report.h, JudgeRun),
// rewrites RUN_DIR/summary.json and RUN_DIR/plots/{paths_top_down,
// position_error,recovery_v<id>_<k>}.png (plots are skipped with a note
// when gnuplot is missing), and with --junit a JUnit XML report for CI.
// Recovery is measured with the swarm file's tolerance_m and hold_s for
// each vehicle (launch.json), else the defaults (0.05 m, 5 s);
// --recovery-tolerance and --recovery-hold, when given, win over both.
// Exit codes: 0 a clean run, 3 the run
// failed (the verdict says why; everything was still written), 2 bad
// arguments or no readable recording (nothing written), 1 a failure while
// writing.
#include <CLI/CLI.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>

#include "sblimp/record/recorder.h"
#include "sblimp/report/report.h"

namespace fs = std::filesystem;

namespace {

// The run folder holds an SQLite recording; an exit code (2, said) when not.
std::optional<int> CheckRunDir(const std::string& run_dir, const fs::path& recording) {
  if (!fs::is_directory(run_dir)) {
    std::cerr << "sblimp-report: " << run_dir << " is not a directory\n";
    return 2;
  }
  if (!fs::is_regular_file(recording)) {
    std::cerr << "sblimp-report: no recording in " << run_dir << " (expected " << recording.string()
              << ")\n";
    return 2;
  }
  // A plain message for a file that is no SQLite database at all (a
  // truncated copy, a placeholder), before SQLite is asked.
  std::ifstream in(recording, std::ios::binary);
  char magic[16] = {};
  in.read(magic, sizeof magic);
  if (!in || std::string(magic, sizeof magic) != std::string("SQLite format 3\0", 16)) {
    std::cerr << "sblimp-report: " << recording.string() << " is not an SQLite file\n";
    return 2;
  }
  return std::nullopt;
}

// sim_summary.json and launch.json, when there; one that does not read is
// ignored, saying so.
struct RunFiles {
  std::optional<sblimp::report::SimSummary> sim;
  std::optional<sblimp::report::LaunchRecord> launch;
};
RunFiles ReadRunFiles(const fs::path& dir) {
  using namespace sblimp;
  RunFiles files;
  const fs::path sim_summary = dir / "sim_summary.json";
  if (fs::exists(sim_summary)) {
    try {
      files.sim = report::ReadSimSummary(sim_summary.string());
    } catch (const report::ReportError& e) {
      std::cerr << "sblimp-report: ignoring " << e.what() << "\n";
    }
  }
  const fs::path launch = dir / "launch.json";
  if (fs::exists(launch)) {
    try {
      files.launch = report::ReadLaunchRecord(launch.string());
    } catch (const report::ReportError& e) {
      std::cerr << "sblimp-report: ignoring " << e.what() << "\n";
    }
  }
  return files;
}

// Each vehicle's recovery tolerance and hold: the swarm file's (through
// launch.json) unless the command line gave one; a value out of range is
// refused (the message names the vehicle).
std::string ApplyRecoveryOptions(const RunFiles& files, bool tolerance_given, bool hold_given,
                                 sblimp::report::ScoreOptions* options) {
  using namespace sblimp;
  if (const std::string bad = report::ValidateRecoveryOptions(options->recovery); !bad.empty())
    return "--recovery-" + std::string(bad.rfind("hold", 0) == 0 ? "hold: " : "tolerance: ") + bad;
  if (!files.launch) return "";
  for (const report::VehicleExpectations& e : files.launch->expectations) {
    report::RecoveryOptions o = options->recovery;
    if (e.tolerance_m && !tolerance_given) o.tolerance_m = *e.tolerance_m;
    if (e.hold_s && !hold_given) o.hold_s = *e.hold_s;
    if (const std::string bad = report::ValidateRecoveryOptions(o); !bad.empty())
      return "launch.json: vehicle " + std::to_string(e.vehicle) + ": " + bad;
    options->recovery_per_vehicle[e.vehicle] = o;
  }
  return "";
}

void WriteJUnit(const std::string& path, const sblimp::report::RunScore& score,
                const std::string& suite) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << sblimp::report::JUnitXml(score, suite);
    out.close();
    if (!out) throw sblimp::report::ReportError("cannot write " + tmp);
  }
  fs::rename(tmp, path);
}

// summary.json (written whole, then renamed) and the plots; throws on a
// write that fails.
void WriteOutputs(const fs::path& dir, const sblimp::record::RecordDb& db,
                  const sblimp::report::RunScore& score) {
  using namespace sblimp;
  const fs::path json = dir / "summary.json";
  const fs::path tmp = dir / "summary.json.tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << report::SummaryJson(score);
    out.close();
    if (!out) throw report::ReportError("cannot write " + tmp.string());
  }
  fs::rename(tmp, json);
  const report::PlotResult plots = report::WritePlots(db, score, (dir / "plots").string());
  std::cout << "\nwrote " << json.string() << "\n";
  if (plots.plotted) {
    for (const std::string& f : plots.files) std::cout << "wrote " << f << "\n";
  } else {
    std::cout << "plots skipped: " << plots.message << "\n";
  }
}

}  // namespace

int main(int argc, char** argv) {
  using namespace sblimp;
  std::string run_dir;
  report::ScoreOptions options;
  CLI::App app{"Score a recorded sblimp run: tracking errors, saturation, contacts; table, JSON, plots"};
  app.add_option("RUN_DIR", run_dir, "run folder holding recording.sqlite (and sim_summary.json)")
      ->required();
  app.add_option("--settle", options.settle_s, "seconds skipped at the start (estimator, take-off)")
      ->capture_default_str();
  app.add_option("--u-max", options.u_max_N, "upper rotor limit [N] for saturation")->capture_default_str();
  app.add_option("--u-min", options.u_min_N, "lower rotor limit [N] for saturation")->capture_default_str();
  auto* tolerance = app.add_option("--recovery-tolerance", options.recovery.tolerance_m,
                                   "[m] back on the reference within this, after a contact "
                                   "(default: the swarm file's, else 0.05)");
  auto* hold = app.add_option("--recovery-hold", options.recovery.hold_s,
                              "[s] and staying there this long: recovered (default: the swarm "
                              "file's, else 5)");
  std::string junit;
  app.add_option("--junit", junit, "also write a JUnit XML report of the verdict and expectations");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }

  if (!(options.settle_s >= 0.0) || !std::isfinite(options.settle_s)) {
    std::cerr << "sblimp-report: --settle must be a number of seconds >= 0, got " << options.settle_s << "\n";
    return 2;
  }
  if (!(options.u_min_N < options.u_max_N)) {
    std::cerr << "sblimp-report: --u-min must be below --u-max\n";
    return 2;
  }

  const fs::path dir(run_dir);
  const fs::path recording = dir / "recording.sqlite";
  if (const auto bad = CheckRunDir(run_dir, recording)) return *bad;
  const RunFiles files = ReadRunFiles(dir);
  if (const std::string bad = ApplyRecoveryOptions(files, tolerance->count() > 0, hold->count() > 0, &options);
      !bad.empty()) {
    std::cerr << "sblimp-report: " << bad << "\n";
    return 2;
  }

  report::RunScore score;
  std::unique_ptr<record::RecordDb> db;
  try {
    db = std::make_unique<record::RecordDb>(recording.string());
    score = report::ScoreRecording(*db, options);
  } catch (const std::exception& e) {
    std::cerr << "sblimp-report: " << e.what() << "\n";
    return 2;
  }
  score.sim = files.sim;
  score.launch = files.launch;
  try {
    report::JudgeRun(*db, &score);
  } catch (const std::exception& e) {
    std::cerr << "sblimp-report: " << e.what() << "\n";
    return 2;
  }

  std::cout << report::SummaryTable(score);
  try {
    WriteOutputs(dir, *db, score);
    if (!junit.empty()) {
      fs::path named = fs::absolute(dir).lexically_normal();
      if (named.filename().empty()) named = named.parent_path();  // RUN_DIR/
      const std::string suite = score.launch && !score.launch->swarm.empty()
                                    ? score.launch->swarm
                                    : named.filename().string();
      WriteJUnit(junit, score, suite);
      std::cout << "wrote " << junit << "\n";
    }
  } catch (const std::exception& e) {
    std::cerr << "sblimp-report: " << e.what() << "\n";
    return 1;
  }
  std::cout << "\n" << score.verdict.Line() << "\n";  // last: what a CI log shows first
  return score.verdict.clean ? 0 : 3;
}
