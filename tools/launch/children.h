#pragma once
/// @file
/// Children: the processes sblimp-launch starts and supervises (POSIX
/// fork/exec). Each child's stdout and stderr go to its own log file; the
/// environment is the launcher's plus the given variables. Poll() reaps
/// children that ended and, where a child's policy says so, restarts it
/// (at most max_restarts times). Stop() asks every child to end (SIGTERM),
/// waits up to a grace period, then kills what is left (SIGKILL). A child
/// gets SIGTERM when the launcher dies, however it dies (PR_SET_PDEATHSIG):
/// call Start and Poll from the main thread only, as the death signal
/// follows the thread that forked.

#include <sys/types.h>

#include <chrono>
#include <functional>
#include <string>
#include <vector>

namespace sblimp::launch {

struct ChildSpec {
  std::string name;               ///< e.g. "agent-3"; names the log file
  std::vector<std::string> argv;  ///< argv[0] is the executable's path
  std::string log_path;           ///< stdout and stderr, appended
  bool restart_on_failure = false;
  int max_restarts = 3;
};

struct ChildState {
  ChildSpec spec;
  pid_t pid = -1;       ///< -1 once ended for good
  int restarts = 0;
  int exit_code = 0;    ///< of the last end; 128 + signal when killed
  bool ended = false;   ///< ended and not restarted
  /// The command line of a restart, when it differs (the recorder goes on
  /// with its file instead of replacing it); empty: spec.argv.
  std::vector<std::string> restart_argv;
  /// Restarted (per the spec's policy) even when it ended with code 0: a
  /// recorder that a stray SIGTERM stopped cleanly is still missing.
  bool restart_on_clean_exit = false;
};

class Children {
 public:
  /// Called for each end: the child, whether it will be restarted.
  using OnEnd = std::function<void(const ChildState& child, bool restarting)>;

  ~Children();  ///< Stop()s whatever still runs
  /// Starts a child; throws std::runtime_error when fork/exec setup fails.
  std::size_t Start(const ChildSpec& spec);
  /// Restarts of child `index` run `argv` instead of its spec's, and
  /// happen even after a clean exit when `on_clean_exit`.
  void SetRestart(std::size_t index, std::vector<std::string> argv, bool on_clean_exit);
  /// Reaps ended children without blocking; restarts per policy.
  void Poll(const OnEnd& on_end);
  /// SIGTERM to the named child (if running).
  void Terminate(std::size_t index);
  bool Running(std::size_t index) const;
  /// SIGTERM to all, wait up to `grace`, then SIGKILL; reaps everything.
  void Stop(std::chrono::milliseconds grace, const OnEnd& on_end);
  const std::vector<ChildState>& children() const { return children_; }

 private:
  pid_t Spawn(const ChildSpec& spec);
  void Reaped(std::size_t index, int status, const OnEnd& on_end, bool allow_restart);
  std::vector<ChildState> children_;
};

}  // namespace sblimp::launch
