// sblimp-launch as processes: a run loses nothing and leaves nothing behind.
// - The launcher killed by SIGKILL mid-run: every child stops within
//   seconds (PR_SET_PDEATHSIG), the recorder closes its database, the
//   world writes its summary, the agents exit on their own.
// - One run per domain: two launches started at once on one domain, exactly
//   one refuses (exit 2, naming the domain and --domain) and the other
//   flies cleanly; a world or a launch started beside a running one
//   refuses the same way, and the running one is not disturbed.
// Every case has its own domain (SBLIMP_TEST_DOMAIN + offset, 200..202),
// and every wait polls with a generous deadline.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "sblimp/record/record_db.h"

extern char** environ;

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

int Domain(int offset) {
  const char* base = std::getenv("SBLIMP_TEST_DOMAIN");
  return (base != nullptr ? std::atoi(base) : 200) + offset;
}

fs::path Work(const std::string& name) {
  const fs::path dir = fs::path(SBLIMP_LAUNCH_TEST_WORK) / name;
  fs::remove_all(dir);
  fs::create_directories(dir.parent_path());
  return dir;
}

// Starts argv with stdout and stderr into `log`.
pid_t Start(const std::vector<std::string>& args, const fs::path& log) {
  // On loopback as the launcher's children, when run by hand too.
  ::setenv("CYCLONEDDS_URI", "file://" SBLIMP_LOOPBACK_XML, 0);
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t files;
  posix_spawn_file_actions_init(&files);
  posix_spawn_file_actions_addopen(&files, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  posix_spawn_file_actions_adddup2(&files, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &files, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&files);
  EXPECT_EQ(rc, 0) << "cannot start " << args[0];
  return rc == 0 ? pid : -1;
}

std::vector<std::string> Launch(const std::string& swarm, double duration_s, int domain,
                                const fs::path& out) {
  return {SBLIMP_LAUNCH_PATH, swarm,    "--headless",     "--duration", std::to_string(duration_s),
          "--domain",         std::to_string(domain), "--out", out.string()};
}

bool WaitFor(const std::function<bool()>& done, std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  while (!done()) {
    if (Clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}

// The exit code (128 + signal when killed), or -1 when still running at the deadline.
int Wait(pid_t pid, std::chrono::seconds timeout) {
  int status = 0;
  const bool ended = WaitFor([&] { return ::waitpid(pid, &status, WNOHANG) == pid; }, timeout);
  if (!ended) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &status, 0);
    return -1;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::string Read(const fs::path& file) {
  std::ifstream in(file);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

int Count(const std::string& text, const std::string& needle) {
  int n = 0;
  for (auto at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
  return n;
}

// /proc/PID/stat: "PID (COMM) STATE PPID ...", COMM may hold spaces.
bool Stat(pid_t pid, char* state, pid_t* ppid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string text;
  if (!std::getline(in, text)) return false;
  const auto close = text.rfind(')');
  if (close == std::string::npos) return false;
  std::istringstream rest(text.substr(close + 1));
  return static_cast<bool>(rest >> *state >> *ppid);
}

bool Alive(pid_t pid) {  // a zombie has ended
  char state = 0;
  pid_t ppid = 0;
  return Stat(pid, &state, &ppid) && state != 'Z' && state != 'X';
}

std::vector<pid_t> ChildrenOf(pid_t parent) {
  std::vector<pid_t> children;
  for (const fs::directory_entry& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    const pid_t pid = std::atoi(name.c_str());
    char state = 0;
    pid_t ppid = 0;
    if (Stat(pid, &state, &ppid) && ppid == parent && state != 'Z') children.push_back(pid);
  }
  return children;
}

TEST(Launch, KilledLauncherLeavesNoOrphansAndClosesTheRecording) {
  const fs::path dir = Work("orphans");
  const pid_t launcher = Start(Launch(SBLIMP_SCENARIOS_DIR "/three.yaml", 600, Domain(0), dir),
                               dir.string() + ".log");
  ASSERT_GT(launcher, 0);
  // Mid-run: all three agents ready and the world ticking.
  const bool flying = WaitFor(
      [&] { return Count(Read(dir / "logs" / "sim.log"), "ready at tick") >= 3; },
      std::chrono::seconds(90));
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  const std::vector<pid_t> children = ChildrenOf(launcher);
  ::kill(launcher, SIGKILL);
  ::waitpid(launcher, nullptr, 0);
  const auto killed = Clock::now();
  ASSERT_TRUE(flying) << "the run never started; see " << dir.string() << ".log";
  EXPECT_EQ(children.size(), 5u) << "record, 3 agents, sim";

  const bool gone = WaitFor(
      [&] {
        for (pid_t pid : children)
          if (Alive(pid)) return false;
        return true;
      },
      std::chrono::seconds(20));
  const double after_s = std::chrono::duration<double>(Clock::now() - killed).count();
  std::printf("children of a SIGKILLed launcher: %zu, all ended %.3f s after the kill\n",
              children.size(), after_s);
  ASSERT_TRUE(gone) << "children still running 20 s after the launcher was killed";
  EXPECT_LT(after_s, 2.0) << "the children took too long to stop (goal: within a second)";

  // The recorder's Close ran: one self-contained file, with its end.
  const fs::path db = dir / "recording.sqlite";
  EXPECT_TRUE(fs::exists(db));
  EXPECT_FALSE(fs::exists(db.string() + "-wal")) << "the recording was not closed";
  EXPECT_FALSE(fs::exists(db.string() + "-shm")) << "the recording was not closed";
  const auto meta = sblimp::record::RecordDb(db.string()).Meta();
  EXPECT_EQ(meta.count("end_ns"), 1u) << "no end_ns in the recording's meta";
  // The world wrote its summary, the agents theirs: each stopped cleanly.
  EXPECT_NE(Read(dir / "sim_summary.json").find("\"interrupted\": true"), std::string::npos);
  for (int id : {1, 2, 3})
    EXPECT_NE(Read(dir / "logs" / ("agent-" + std::to_string(id) + ".log"))
                  .find("sblimp-agent " + std::to_string(id) + ": "),
              std::string::npos)
        << "agent " << id << " did not stop cleanly";
}

// The run that flew: its verdict clean (exit 0), every tick answered,
// nobody joined late. Stopped by Ctrl-C, its verdict says so, and the tick
// in flight at the stop may count as missed (the world's count, not ours).
void ExpectClean(const fs::path& dir, int code, bool interrupted = false) {
  const std::string log = Read(dir.string() + ".log");
  const std::string summary = Read(dir / "sim_summary.json");
  if (interrupted) {
    EXPECT_EQ(code, 1) << log;
    const bool only_that =
        log.find("verdict: FAILED: interrupted before its duration\n") != std::string::npos ||
        log.find("verdict: FAILED: interrupted before its duration; 1 missed lockstep tick "
                 "(tolerated 0)\n") != std::string::npos;
    EXPECT_TRUE(only_that) << log;
    EXPECT_TRUE(summary.find("\"missed_ticks\": 0,") != std::string::npos ||
                summary.find("\"missed_ticks\": 1,") != std::string::npos)
        << summary;
  } else {
    EXPECT_EQ(code, 0) << log;
    EXPECT_NE(summary.find("\"missed_ticks\": 0,"), std::string::npos) << summary;
  }
  EXPECT_EQ(summary.find("\"late_join\": true"), std::string::npos) << summary;
}

void ExpectRefused(const fs::path& log, int code, int domain) {
  const std::string text = Read(log);
  EXPECT_EQ(code, 2) << text;
  EXPECT_NE(text.find("DDS domain " + std::to_string(domain) + " already has a run"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("--domain N"), std::string::npos) << text;
}

TEST(Launch, TwoLaunchesAtOnceOnOneDomainExactlyOneRefuses) {
  const int domain = Domain(1);
  const fs::path a = Work("twice_a"), b = Work("twice_b");
  const std::string swarm = SBLIMP_SWARMS_DIR "/empty_one.yaml";
  const pid_t pa = Start(Launch(swarm, 5, domain, a), a.string() + ".log");
  const pid_t pb = Start(Launch(swarm, 5, domain, b), b.string() + ".log");
  const int ca = Wait(pa, std::chrono::seconds(120)), cb = Wait(pb, std::chrono::seconds(120));
  std::printf("two launches on domain %d: exit codes %d and %d\n", domain, ca, cb);
  ASSERT_TRUE((ca == 0) != (cb == 0)) << "exactly one must fly: codes " << ca << ", " << cb;
  const fs::path& flew = ca == 0 ? a : b;
  const fs::path& refused = ca == 0 ? b : a;
  ExpectClean(flew, 0);
  ExpectRefused(refused.string() + ".log", ca == 0 ? cb : ca, domain);
  EXPECT_FALSE(fs::exists(refused / "logs" / "sim.log")) << "the refused run started children";
}

TEST(Launch, AWorldOrALaunchBesideARunningOneRefuses) {
  const int domain = Domain(2);
  const fs::path first = Work("beside_first"), second = Work("beside_second");
  const std::string swarm = SBLIMP_SWARMS_DIR "/empty_one.yaml";
  const pid_t running = Start(Launch(swarm, 600, domain, first), first.string() + ".log");
  const bool flying = WaitFor(
      [&] { return Count(Read(first / "logs" / "sim.log"), "ready at tick") >= 1; },
      std::chrono::seconds(90));
  EXPECT_TRUE(flying) << "the first run never started; see " << first.string() << ".log";

  const fs::path sim_log = second.string() + "-sim.log";
  const int sim_code =
      Wait(Start({SBLIMP_SIM_PATH, "--swarm", swarm, "--duration", "2", "--domain",
                  std::to_string(domain)},
                 sim_log),
           std::chrono::seconds(60));
  ExpectRefused(sim_log, sim_code, domain);
  const int launch_code = Wait(Start(Launch(swarm, 2, domain, second), second.string() + ".log"),
                               std::chrono::seconds(60));
  ExpectRefused(second.string() + ".log", launch_code, domain);

  ::kill(running, SIGINT);  // the first run ends as Ctrl-C ends it
  ExpectClean(first, Wait(running, std::chrono::seconds(60)), true);
}

// The swarm file's expectations at the end of a run: one met, two that
// cannot be (no contact in an empty world: never a silent pass), each on
// its line; the run fails with them as reasons; --junit writes the XML CI
// reads (parsed with python3's xml.etree when there is one). Domain 194
// (the launcher's base 200 - 6: 203 on are the agents').
TEST(Launch, ExpectationsAreCheckedAndWrittenAsJUnit) {
  const int domain = Domain(-6);
  const fs::path dir = Work("expect");
  const fs::path swarm = dir.string() + "-swarm.yaml";
  {
    std::ofstream out(swarm);
    out << "world: " SBLIMP_SWARMS_DIR "/../worlds/empty.yaml\n"
           "geofence: {min_W_m: [-3, -3, -1], max_W_m: [3, 3, 3]}\n"
           "expect: {mean_error_m: 1, recovered_within_s: 30}\n"
           "vehicles:\n"
           "  - id: 1\n"
           "    start: {p_W_m: [1, 0, 1], yaw_deg: 0}\n"
           "    mission: {hover: {p_W_m: [1, 0, 1]}}\n"
           "    expect: {contacts_min: 1}\n";
  }
  const fs::path junit = dir.string() + "-junit.xml";
  fs::remove(junit);
  std::vector<std::string> args = Launch(swarm.string(), 8, domain, dir);
  args.push_back("--junit");
  args.push_back(junit.string());
  const int code = Wait(Start(args, dir.string() + ".log"), std::chrono::seconds(180));
  const std::string log = Read(dir.string() + ".log");
  EXPECT_EQ(code, 1) << log;
  EXPECT_NE(log.find("expectations (swarm file): 1 of 3 met"), std::string::npos) << log;
  for (const char* line :
       {"  vehicle 1      recovered_within_s  <= 30 s        measured no contact        FAIL",
        "  vehicle 1      contacts_min        >= 1           measured 0                 FAIL",
        "  vehicle 1      mean_error_m        <= 1 m         measured "})
    EXPECT_NE(log.find(line), std::string::npos) << line << "\n" << log;
  EXPECT_NE(log.find("verdict: FAILED: expectation failed: vehicle 1 recovered_within_s 30 s: it had no "
                     "contact to recover from (0 ContactEvent rows); expectation failed: vehicle 1 "
                     "contacts_min 1: 0 ContactEvent rows, fewer than 1\n"),
            std::string::npos)
      << log;
  EXPECT_NE(Read(dir / "launch.json").find("\"swarm\": \"expect-swarm\""), std::string::npos);
  const std::string xml = Read(junit);
  EXPECT_NE(xml.find("<testsuite name=\"sblimp.expect-swarm\" tests=\"4\" failures=\"3\""),
            std::string::npos)
      << xml;
  EXPECT_NE(xml.find("<testcase classname=\"sblimp.expect-swarm.vehicle1\" name=\"contacts_min\">"),
            std::string::npos)
      << xml;
  if (std::system("python3 -c 'import xml.etree' > /dev/null 2>&1") == 0) {
    const std::string parsed = dir.string() + "-junit.txt";
    const std::string cmd = "python3 '" SBLIMP_JUNIT_CHECK "' '" + junit.string() + "' > '" + parsed + "' 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << Read(parsed);
    EXPECT_NE(Read(parsed).find("sblimp.expect-swarm.vehicle1 mean_error_m PASS\n"), std::string::npos)
        << Read(parsed);
    EXPECT_NE(Read(parsed).find("sblimp.expect-swarm verdict FAIL: verdict: FAILED: expectation failed"),
              std::string::npos)
        << Read(parsed);
  }
}

}  // namespace
