// sblimp-launch: one command for a whole swarm.
//
//   sblimp-launch deploy/swarms/NAME.yaml [--headless] [--duration S]
//                 [--mode lockstep|realtime] [--seed N] [--out RUN_DIR]
//                 [--junit FILE]
//
// Starts the recorder, one sblimp-agent per blimp, the world (sblimp-sim,
// which the swarm file names) and, when the swarm has hardware vehicles,
// sblimp-bridge (a virtual Crazyflie's blimp flies in the world, hosted by
// sblimp-sim; a real one needs sblimp-mocap for its poses), supervises them (a child that
// dies is reported, and restarted where the swarm file says
// `restart: on-failure`), shows a live view unless headless, and at the end
// (the duration reached, or Ctrl-C) stops every child and writes the run
// folder:
//   RUN_DIR/swarm.yaml, world.yaml   the configs the run used
//   RUN_DIR/recording.sqlite         every topic (sblimp-record)
//   RUN_DIR/sim_summary.json         the world's summary (steps, misses, contacts)
//   RUN_DIR/bridge_summary.json      the bridge's, when it ran (links, latency)
//   RUN_DIR/summary.json, plots/     per-vehicle scores (sblimp-report)
//   RUN_DIR/logs/*.log               each child's output
//   RUN_DIR/launch.json              what the launcher saw of its children
// It ends with the contacts and their recovery, the swarm file's `expect:`
// checks (one line each: measured, pass or FAIL) and the run's verdict
// (sblimp-report, JudgeRun): one line that says whether the run is clean,
// or every reason it is not. --junit FILE also writes a JUnit XML report
// (a testcase for the verdict and one per expectation and vehicle) for CI;
// when sblimp-report cannot, the launcher writes one from its own verdict.
// Exit codes: 0 a clean run; 1 the run failed (the verdict's reasons: a
// process died and was not restarted, a blimp latched or lost its rotors,
// samples lost, ticks missed beyond the swarm file's `verdict` tolerance,
// an expectation failed)
// or the report could not be made; 2 bad arguments, a bad swarm/world
// file, a domain that already has a run (one run per domain:
// sblimp/dds/domain_claim.h), or a world that refused to start.
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <optional>
#include <thread>
#include <vector>

#include "children.h"
#include "live_view.h"
#include "run_summaries.h"
#include "sblimp/config/swarm_config.h"
#include "sblimp/dds/domain_claim.h"
#include "sblimp/physics/swarm_check.h"
#include "sblimp/physics/world_config.h"
#include "sblimp/report/json.h"
#include "sblimp/report/report.h"

namespace {

std::atomic<bool> g_stop{false};
extern "C" void OnSignal(int) { g_stop.store(true); }

namespace fs = std::filesystem;

// Binaries of this build, unless SBLIMP_BIN_DIR points elsewhere.
std::string Binary(const char* built_path) {
  const char* dir = std::getenv("SBLIMP_BIN_DIR");
  if (dir == nullptr) return built_path;
  return (fs::path(dir) / fs::path(built_path).filename()).string();
}

std::string DefaultRunDir(const std::string& swarm_path) {
  char stamp[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
  return (fs::path("runs") / (fs::path(swarm_path).stem().string() + "-" + stamp)).string();
}

// Writes launch.json, runs sblimp-report on the run folder and prints its
// table and verdict; returns the launcher's exit code (0 clean, 1 failed).
// The verdict line appears however the run ended: when the report cannot
// give it (a full disk), the launcher prints its own, from what it knows.
// The expectations' results sblimp-report wrote into summary.json; those
// it did not (no summary, or none there) as failed "not checked": an
// expectation never passes unmeasured.
std::vector<sblimp::report::ExpectationResult> CheckedOrNot(
    const std::string& run_dir, const sblimp::report::LaunchRecord& record) {
  using namespace sblimp;
  std::vector<report::ExpectationResult> results;
  try {
    const report::Json summary = report::ReadJsonObject((fs::path(run_dir) / "summary.json").string());
    if (const report::Json* es = summary.Get("expectations"); es != nullptr)
      for (const report::Json& e : es->items) {
        report::ExpectationResult r;
        std::int64_t vehicle = 0;
        report::ReadNumber(e, "vehicle", vehicle);
        r.vehicle = static_cast<std::uint16_t>(vehicle);
        report::ReadString(e, "key", r.key);
        report::ReadString(e, "expected", r.expected);
        report::ReadString(e, "measured", r.measured);
        report::ReadBool(e, "passed", r.passed);
        report::ReadString(e, "why", r.why);
        results.push_back(r);
      }
  } catch (const report::ReportError&) {
    results.clear();
  }
  bool any_set = false;
  for (const report::VehicleExpectations& e : record.expectations)
    any_set = any_set || e.recovered_within_s || e.max_excursion_m || e.contacts_min ||
              e.contacts_max || e.mean_error_m;
  if (results.empty() && any_set) {
    report::ExpectationResult r;
    r.key = "expectations";
    r.measured = "-";
    r.why = "not checked: sblimp-report gave no results (see " + run_dir + "/logs/report.log)";
    results.push_back(r);
  }
  return results;
}

// The JUnit report from the launcher's own verdict, when sblimp-report's
// cannot stand (it failed, or the launcher knows reasons it did not).
void WriteOwnJUnit(const std::string& path, const std::string& run_dir,
                   const sblimp::report::LaunchRecord& record,
                   const std::vector<std::string>& reasons) {
  using namespace sblimp;
  report::RunScore score;
  score.verdict.clean = false;
  score.verdict.reasons = reasons;
  try {
    score.sim = report::ReadSimSummary((fs::path(run_dir) / "sim_summary.json").string());
  } catch (const report::ReportError&) {
  }
  score.expectations = CheckedOrNot(run_dir, record);
  std::ofstream out(path, std::ios::trunc);
  out << report::JUnitXml(score, record.swarm);
  out.close();
  if (!out) std::cerr << "sblimp-launch: cannot write " << path << "\n";
}

int ReportAndVerdict(const std::string& run_dir, const std::string& logs,
                     const sblimp::report::LaunchRecord& record, int sim_code,
                     const std::string& junit) {
  using namespace sblimp;
  std::vector<std::string> own_reasons;
  if (sim_code != 0) own_reasons.push_back("the world ended with code " + std::to_string(sim_code));
  for (const report::LaunchRecord::Child& c : record.children)
    if (c.ended_early) own_reasons.push_back(report::DiedReason(c));
  {
    std::ofstream out(fs::path(run_dir) / "launch.json", std::ios::trunc);
    out << report::LaunchJson(record);
    out.close();  // a full disk shows here, not at the write
    if (!out) {
      std::cerr << "sblimp-launch: cannot write " << run_dir << "/launch.json\n";
      own_reasons.push_back("cannot write " + run_dir + "/launch.json (disk full?)");
    }
  }
  // The scores, the summary, the plots and the verdict, from the recording.
  launch::Children report;
  std::vector<std::string> report_argv = {Binary(SBLIMP_REPORT_EXE), run_dir};
  if (!junit.empty()) {
    report_argv.push_back("--junit");
    report_argv.push_back(junit);
  }
  report.Start({"report", report_argv, logs + "/report.log", false, 0});
  while (report.Running(0)) {
    report.Poll([](const launch::ChildState&, bool) {});
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::cout << "run folder: " << run_dir << "\n";
  std::ifstream report_log(logs + "/report.log");
  const std::string report_text((std::istreambuf_iterator<char>(report_log)),
                                std::istreambuf_iterator<char>());
  std::cout << report_text;  // ends with the verdict
  const int report_code = report.children()[0].exit_code;
  const bool report_said_it = report_text.find("\nverdict: ") != std::string::npos;
  const bool report_failed = report_code != 0 && (report_code != 3 || !report_said_it);
  if (report_failed || (report_code == 0 && !own_reasons.empty())) {
    if (report_failed)
      own_reasons.push_back("sblimp-report ended with code " + std::to_string(report_code) +
                            (report_said_it ? "" : " and its verdict is not in " + logs + "/report.log"));
    std::string line = "verdict: FAILED: ";
    for (std::size_t i = 0; i < own_reasons.size(); ++i) line += (i ? "; " : "") + own_reasons[i];
    std::cout << line << "\n";
    if (!junit.empty()) WriteOwnJUnit(junit, run_dir, record, own_reasons);
  }
  return report_code == 0 && own_reasons.empty() ? 0 : 1;
}

// Each vehicle's resolved `expect:` block, as sblimp-report reads it from
// launch.json (the one place config's Expectations become report's).
std::vector<sblimp::report::VehicleExpectations> ExpectationsOf(const sblimp::config::SwarmConfig& swarm) {
  std::vector<sblimp::report::VehicleExpectations> out;
  for (const sblimp::config::VehicleEntry& v : swarm.vehicles) {
    if (v.expect.empty()) continue;
    sblimp::report::VehicleExpectations e;
    e.vehicle = v.id;
    e.recovered_within_s = v.expect.recovered_within_s;
    e.max_excursion_m = v.expect.max_excursion_m;
    e.contacts_min = v.expect.contacts_min;
    e.contacts_max = v.expect.contacts_max;
    e.mean_error_m = v.expect.mean_error_m;
    e.tolerance_m = v.expect.tolerance_m;
    e.hold_s = v.expect.hold_s;
    out.push_back(e);
  }
  return out;
}

// The command line.
struct LaunchArgs {
  std::string swarm_path, run_dir, mode = "lockstep", junit;
  bool headless = false;
  double duration_s = 60;
  long long seed = -1;
  int domain = sblimp::dds::DefaultDomain();
};

// Parses argv into *a; an exit code when the launcher should end here
// (--help: 0, bad arguments: 2).
std::optional<int> ParseArgs(int argc, char** argv, LaunchArgs* a) {
  CLI::App app{"sblimp-launch: the world, an agent per blimp and the recorder, from one swarm file"};
  app.add_option("swarm", a->swarm_path, "swarm file (it names its world)")->required()
      ->check(CLI::ExistingFile);
  app.add_flag("--headless", a->headless, "no live view: progress lines only (CI)");
  app.add_option("--duration", a->duration_s, "sim seconds to fly")->check(CLI::Range(0.1, 1e6));
  app.add_option("--mode", a->mode, "lockstep (deterministic) or realtime")
      ->check(CLI::IsMember({"lockstep", "realtime"}));
  app.add_option("--seed", a->seed, "seed of every random stream (default: the world file's)")
      ->check(CLI::Range(0LL, 9007199254740992LL));
  app.add_option("--out", a->run_dir, "run folder (default runs/SWARM-DATE-TIME)");
  app.add_option("--junit", a->junit,
                 "also write a JUnit XML report (the verdict, each expectation) to FILE");
  app.add_option("--domain", a->domain, "DDS domain id (default $SBLIMP_DOMAIN or 0)")
      ->check(CLI::Range(0, 232));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  return std::nullopt;
}

// A fresh run folder holding the configs the run uses; false (and said)
// when it cannot be made.
bool PrepareRunDir(const std::string& run_dir, const std::string& swarm_path,
                   const std::string& world_path) {
  std::error_code ec;
  // A run folder used before: what the last run wrote must not pass for
  // this one's (a world that fails to write its summary, logs appended to).
  for (const char* stale : {"logs", "sim_summary.json", "bridge_summary.json", "summary.json",
                            "launch.json", "plots"})
    fs::remove_all(fs::path(run_dir) / stale, ec);
  fs::create_directories(fs::path(run_dir) / "logs", ec);
  if (ec) {
    std::cerr << "sblimp-launch: cannot create " << run_dir << ": " << ec.message() << "\n";
    return false;
  }
  fs::copy_file(swarm_path, fs::path(run_dir) / "swarm.yaml", fs::copy_options::overwrite_existing, ec);
  fs::copy_file(world_path, fs::path(run_dir) / "world.yaml", fs::copy_options::overwrite_existing,
                ec);
  return true;
}

// Who ended during the run (the verdict needs it), and the lines that say so.
struct EndWatch {
  std::map<std::string, int> ended_early;  // name -> exit code, during the run
  bool run_over = false;                   // the world has ended: ends are expected

  void operator()(const sblimp::launch::ChildState& c, bool restarting) {
    if (!run_over && !restarting && c.spec.name != "sim") ended_early[c.spec.name] = c.exit_code;
    if (c.exit_code == 0 && (run_over || c.spec.name == "sim")) return;
    std::cerr << "sblimp-launch: " << c.spec.name << " ended with code " << c.exit_code
              << (restarting ? ", restarting" : run_over ? "" : ", during the run")
              << " (log: " << c.spec.log_path << ")\n";
  }
};

// Starts the recorder, the agents and (with hardware) the bridge, then the
// world; returns the world's index in children.
std::size_t StartChildren(const LaunchArgs& a, const sblimp::config::SwarmConfig& swarm,
                          bool has_hardware, sblimp::launch::Children& children) {
  const std::string domain_text = std::to_string(a.domain);
  const std::string logs = (fs::path(a.run_dir) / "logs").string();
  const std::string recording = (fs::path(a.run_dir) / "recording.sqlite").string();
  std::vector<std::string> record_argv = {Binary(SBLIMP_RECORD_EXE), "--out", recording,
                                          "--force", "--domain", domain_text, "--mode", a.mode};
  const std::size_t recorder = children.Start(
      {"record", record_argv, logs + "/record.log", swarm.recorder_restart_on_failure, 3});
  record_argv[3] = "--append";  // a restart goes on with the file
  children.SetRestart(recorder, record_argv, true);
  for (const sblimp::config::VehicleEntry& v : swarm.vehicles) {
    const std::string id = std::to_string(v.id);
    children.Start({"agent-" + id,
                    {Binary(SBLIMP_AGENT_EXE), "--vehicle", id, "--swarm", a.swarm_path, "--domain",
                     domain_text, "--mode", a.mode},
                    logs + "/agent-" + id + ".log", v.restart_on_failure, 3});
  }
  std::vector<std::string> sim_argv = {Binary(SBLIMP_SIM_EXE), "--swarm", a.swarm_path,
                                       "--duration", std::to_string(a.duration_s), "--domain",
                                       domain_text, "--mode", a.mode, "--summary",
                                       (fs::path(a.run_dir) / "sim_summary.json").string(),
                                       "--ready-timeout", "30", "--await-recorder"};
  if (a.seed >= 0) {
    sim_argv.push_back("--seed");
    sim_argv.push_back(std::to_string(a.seed));
  }
  if (has_hardware)
    children.Start({"bridge",
                    {Binary(SBLIMP_BRIDGE_EXE), "--swarm", a.swarm_path, "--domain", domain_text,
                     "--summary", (fs::path(a.run_dir) / "bridge_summary.json").string()},
                    logs + "/bridge.log", false, 0});
  // The recorder and agents first: the world starts ticking once every
  // agent is ready, and the recorder has joined by then.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  return children.Start({"sim", sim_argv, logs + "/sim.log", false, 0});
}

// Until the world ends (Ctrl-C: the world first, it writes its summary),
// with the live view or progress lines; then stops every child. Returns
// the world's exit code.
int Supervise(const LaunchArgs& a, const sblimp::config::SwarmConfig& swarm, std::size_t sim,
               sblimp::launch::Children& children, EndWatch& on_end) {
  using namespace sblimp;
  dds::Participant participant(static_cast<dds_domainid_t>(a.domain));
  launch::LiveView view(participant,
                        a.mode == "lockstep" ? dds::RunMode::kLockstep : dds::RunMode::kRealtime,
                        swarm.geofence_min_W_m, swarm.geofence_max_W_m);
  const bool show = !a.headless && ::isatty(STDOUT_FILENO);
  auto next_draw = std::chrono::steady_clock::now();
  bool stopping = false;
  auto watch = [&on_end](const launch::ChildState& c, bool restarting) { on_end(c, restarting); };
  while (children.Running(sim)) {
    if (g_stop.load() && !stopping) {
      std::cerr << "\nsblimp-launch: stopping\n";
      children.Terminate(sim);  // the world first: it writes its summary
      stopping = true;
    }
    children.Poll(watch);
    view.Update();
    if (std::chrono::steady_clock::now() >= next_draw) {
      if (show) std::cout << view.Screen() << std::flush;
      else std::cerr << view.ProgressLine() << "\n";
      next_draw += show ? std::chrono::milliseconds(500) : std::chrono::seconds(5);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  children.Poll(watch);
  on_end.run_over = true;
  const int sim_code = children.children()[sim].exit_code;
  children.Stop(std::chrono::milliseconds(5000), watch);
  return sim_code;
}

void RecordChildren(const sblimp::launch::Children& children, const EndWatch& ended,
                    sblimp::report::LaunchRecord* record) {
  for (const sblimp::launch::ChildState& c : children.children()) {
    sblimp::report::LaunchRecord::Child child;
    child.name = c.spec.name;
    child.restarts = c.restarts;
    const auto it = ended.ended_early.find(c.spec.name);
    child.ended_early = it != ended.ended_early.end();
    child.exit_code = child.ended_early ? it->second : c.exit_code;
    record->children.push_back(child);
  }
}

// The world's and the bridge's own summaries, from the files they wrote;
// when the world failed, its own error lines (its words, not a summary).
void PrintRunEnd(const std::string& run_dir, bool has_hardware, int sim_code) {
  if (const auto text = sblimp::launch::SummaryFileText(
          (fs::path(run_dir) / "sim_summary.json").string(), sblimp::launch::SimSummaryText))
    std::cout << *text;
  if (has_hardware) {
    if (const auto text = sblimp::launch::SummaryFileText(
            (fs::path(run_dir) / "bridge_summary.json").string(), sblimp::launch::BridgeSummaryText))
      std::cout << *text;
  }
  if (sim_code != 0) {
    const std::string logs = (fs::path(run_dir) / "logs").string();
    std::ifstream sim_errors(logs + "/sim.log");  // its own words first (e.g. a taken domain)
    std::string line;
    while (std::getline(sim_errors, line))
      if (line.rfind("sblimp-sim: ", 0) == 0) std::cerr << line << "\n";
    std::cerr << "sblimp-launch: the world ended with code " << sim_code << " (see " << logs
              << "/sim.log)\n";
  }
}

}  // namespace

int main(int argc, char** argv) {
  using namespace sblimp;
  LaunchArgs args;
  if (const auto done = ParseArgs(argc, argv, &args)) return *done;
  const std::string& swarm_path = args.swarm_path;
  const std::string& mode = args.mode;

  config::SwarmConfig swarm;
  physics::WorldConfig world;
  try {
    swarm = config::LoadSwarmConfig(swarm_path);
    world = physics::LoadWorldConfig(swarm.world_path);
    physics::CheckSwarmAgainstWorld(swarm, world);  // starts in the room, clear of all
  } catch (const config::ConfigError& e) {
    std::cerr << "sblimp-launch: " << e.what() << "\n";
    return 2;
  }
  bool has_hardware = false, has_virtual = false, has_real = false;
  for (const config::VehicleEntry& v : swarm.vehicles) {
    has_hardware = has_hardware || v.HasLink();
    has_virtual = has_virtual || v.IsVirtualCrazyflie();
    has_real = has_real || v.IsRealCrazyflie();
  }
  if (has_virtual && mode != "realtime") {
    std::cerr << "sblimp-launch: " << swarm_path
              << ": virtual Crazyflies fly through the bridge in real time: use --mode realtime\n";
    return 2;
  }
  if (has_real)
    std::cerr << "sblimp-launch: real vehicles need their poses from sblimp-mocap run, "
                 "started separately on the motion-capture network\n";
  if (args.run_dir.empty()) args.run_dir = DefaultRunDir(swarm_path);
  const std::string& run_dir = args.run_dir;
  if (!PrepareRunDir(run_dir, swarm_path, swarm.world_path)) return 2;
  // Tests and the default launch stay on loopback (no multicast needed).
  setenv("CYCLONEDDS_URI", "file://" SBLIMP_LOOPBACK_XML, 0);
  const std::string logs = (fs::path(run_dir) / "logs").string();

  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  // One run per domain: claimed before any child starts; the children share the claim.
  std::optional<dds::Participant> claim_participant;
  std::optional<dds::DomainClaim> claim;
  try {
    claim_participant.emplace(static_cast<dds_domainid_t>(args.domain));
    claim.emplace(*claim_participant, dds::RunClaim::New("sblimp-launch"));
  } catch (const dds::Error& e) {
    std::cerr << "sblimp-launch: " << e.what() << "\n";
    return 1;
  }
  if (const auto holder = claim->WaitForWinner(dds::kClaimWindow, &g_stop)) {
    std::cerr << "sblimp-launch: " << dds::DomainTakenMessage(args.domain, *holder) << "\n";
    return 2;
  }
  setenv(dds::kRunClaimEnv, claim->claim().Text().c_str(), 1);
  launch::Children children;
  // What the verdict needs of the children: who ended during the run.
  report::LaunchRecord record;
  record.missed_ticks_max = swarm.verdict.missed_ticks_max;
  record.lost_samples_max = swarm.verdict.lost_samples_max;
  record.recorder_restarts_max = swarm.verdict.recorder_restarts_max;
  record.swarm = fs::path(swarm_path).stem().string();
  record.expectations = ExpectationsOf(swarm);
  if (!args.junit.empty()) args.junit = fs::absolute(args.junit).string();
  EndWatch on_end;
  int sim_code = 0;
  try {
    const std::size_t sim = StartChildren(args, swarm, has_hardware, children);
    sim_code = Supervise(args, swarm, sim, children, on_end);
    RecordChildren(children, on_end, &record);
    record.world_exit_code = sim_code;
    PrintRunEnd(run_dir, has_hardware, sim_code);
  } catch (const std::exception& e) {
    std::cerr << "sblimp-launch: " << e.what() << "\n";
    std::cout << "verdict: FAILED: sblimp-launch: " << e.what() << "\n";
    if (!args.junit.empty())
      WriteOwnJUnit(args.junit, run_dir, record, {std::string("sblimp-launch: ") + e.what()});
    return 1;
  }
  if (sim_code == 2) {  // the world refused to start: nothing was flown
    std::cout << "verdict: FAILED: the world refused to start (see " << logs << "/sim.log)\n";
    if (!args.junit.empty())
      WriteOwnJUnit(args.junit, run_dir, record, {"the world refused to start (see " + logs + "/sim.log)"});
    return 2;
  }
  return ReportAndVerdict(run_dir, logs, record, sim_code, args.junit);
}
