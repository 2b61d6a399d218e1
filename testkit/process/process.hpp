#pragma once
// Test support: child processes that the test started, and only those, are stopped when
// the test ends (even on failure): ~Process sends SIGKILL to its own pid and reaps it.
// The server's solver workers die with it (PR_SET_PDEATHSIG).
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace tlqr::testing {

class Process {
 public:
  /// Starts argv[0] with stdout and stderr into `log` (a file path).
  Process(std::vector<std::string> argv, std::string log) : log_(std::move(log)) {
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    std::vector<char*> args;
    for (auto& a : argv) args.push_back(a.data());
    args.push_back(nullptr);
    const int rc = posix_spawn(&pid_, args[0], &fa, nullptr, args.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) throw std::runtime_error("cannot start " + argv[0]);
  }
  ~Process() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      Reap(true);
    }
  }
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  pid_t pid() const { return pid_; }
  void Signal(int signo) const {
    if (pid_ > 0) ::kill(pid_, signo);
  }
  /// Exit status (or 128 + signal), or nullopt if still running after `timeout`.
  std::optional<int> Wait(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (pid_ > 0) {
      if (Reap(false)) return status_;
      if (std::chrono::steady_clock::now() > deadline) return std::nullopt;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));  // waitpid has no timeout
    }
    return status_;
  }
  std::string Log() const {
    std::ifstream in(log_);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }

 private:
  bool Reap(bool block) {
    int st = 0;
    const pid_t r = waitpid(pid_, &st, block ? 0 : WNOHANG);
    if (r != pid_) return false;
    status_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    pid_ = -1;
    return true;
  }
  pid_t pid_ = -1;
  int status_ = -1;
  std::string log_;
};

/// Runs a program to completion (bounded by `timeout`); returns its exit status.
inline int RunProgram(std::vector<std::string> argv, const std::string& log,
                      std::chrono::milliseconds timeout = std::chrono::milliseconds(120000)) {
  Process p(std::move(argv), log);
  const auto status = p.Wait(timeout);
  return status ? *status : -1;
}

}  // namespace tlqr::testing
