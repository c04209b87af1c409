#include "children.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <thread>
#include <utility>

namespace sblimp::launch {

Children::~Children() {
  Stop(std::chrono::milliseconds(2000), [](const ChildState&, bool) {});
}

pid_t Children::Spawn(const ChildSpec& spec) {
  const int log = ::open(spec.log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (log < 0)
    throw std::runtime_error("cannot open " + spec.log_path + ": " + std::strerror(errno));
  std::vector<char*> argv;
  for (const std::string& a : spec.argv) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const pid_t launcher = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(log);
    throw std::runtime_error("fork failed: " + std::string(std::strerror(errno)));
  }
  if (pid == 0) {
    // The child: its own process group, so a Ctrl-C on the terminal reaches
    // only the launcher, which then stops the children in order.
    ::setpgid(0, 0);
    // No orphans: the child gets SIGTERM (and stops cleanly) when the
    // launcher dies by any signal, SIGKILL included. The death signal is
    // tied to the thread that forked: Spawn runs on the launcher's main
    // thread only. A launcher already gone before prctl is caught by the
    // parent check (we were reparented); SIGTERM's default action from here
    // on, so one arriving before exec ends the child instead of running
    // the launcher's handler in it.
    struct sigaction dfl {};
    dfl.sa_handler = SIG_DFL;
    ::sigaction(SIGTERM, &dfl, nullptr);
    ::sigaction(SIGINT, &dfl, nullptr);
    if (::prctl(PR_SET_PDEATHSIG, SIGTERM) != 0 || ::getppid() != launcher) ::_exit(125);
    ::dup2(log, STDOUT_FILENO);
    ::dup2(log, STDERR_FILENO);
    ::execv(argv[0], argv.data());
    const std::string msg = "exec " + spec.argv[0] + " failed: " + std::strerror(errno) + "\n";
    (void)!::write(STDERR_FILENO, msg.data(), msg.size());
    ::_exit(127);
  }
  ::close(log);
  return pid;
}

std::size_t Children::Start(const ChildSpec& spec) {
  ChildState c;
  c.spec = spec;
  c.pid = Spawn(spec);
  children_.push_back(c);
  return children_.size() - 1;
}

void Children::SetRestart(std::size_t index, std::vector<std::string> argv, bool on_clean_exit) {
  children_.at(index).restart_argv = std::move(argv);
  children_.at(index).restart_on_clean_exit = on_clean_exit;
}

void Children::Reaped(std::size_t i, int status, const OnEnd& on_end, bool allow_restart) {
  ChildState& c = children_[i];
  c.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  const bool failed = c.exit_code != 0 || c.restart_on_clean_exit;
  const bool restart =
      allow_restart && failed && c.spec.restart_on_failure && c.restarts < c.spec.max_restarts;
  on_end(c, restart);
  if (restart) {
    ++c.restarts;
    if (!c.restart_argv.empty()) c.spec.argv = c.restart_argv;
    c.pid = Spawn(c.spec);
  } else {
    c.pid = -1;
    c.ended = true;
  }
}

void Children::Poll(const OnEnd& on_end) {
  for (std::size_t i = 0; i < children_.size(); ++i) {
    if (children_[i].pid <= 0) continue;
    int status = 0;
    if (::waitpid(children_[i].pid, &status, WNOHANG) == children_[i].pid)
      Reaped(i, status, on_end, true);
  }
}

void Children::Terminate(std::size_t i) {
  if (i < children_.size() && children_[i].pid > 0) ::kill(children_[i].pid, SIGTERM);
}

bool Children::Running(std::size_t i) const { return i < children_.size() && children_[i].pid > 0; }

void Children::Stop(std::chrono::milliseconds grace, const OnEnd& on_end) {
  for (std::size_t i = 0; i < children_.size(); ++i) Terminate(i);
  const auto deadline = std::chrono::steady_clock::now() + grace;
  auto reap = [&](bool block) {
    bool any = false;
    for (std::size_t i = 0; i < children_.size(); ++i) {
      if (children_[i].pid <= 0) continue;
      int status = 0;
      if (::waitpid(children_[i].pid, &status, block ? 0 : WNOHANG) == children_[i].pid)
        Reaped(i, status, on_end, false);
      else
        any = true;
    }
    return any;
  };
  while (reap(false) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  for (ChildState& c : children_)
    if (c.pid > 0) ::kill(c.pid, SIGKILL);
  reap(true);
}

}  // namespace sblimp::launch
