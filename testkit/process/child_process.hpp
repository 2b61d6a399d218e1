#pragma once
// Child processes for the reliability tests: a tlqr_server started by pid, stopped by pid in
// the destructor (so a failing test never leaves it running), with PR_SET_PDEATHSIG so it
// dies with us even if we crash; its process tree and the tree's resident memory.

#include <sys/types.h>

#include <chrono>
#include <string>
#include <vector>

namespace tlqr::reliability {

/// One child process (fork + exec). Output goes to `log_path` (appended).
class ChildProcess {
 public:
  ChildProcess(const std::vector<std::string>& argv, const std::string& log_path);
  ~ChildProcess();  ///< Stop(SIGTERM, 5 s), then SIGKILL
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  bool running();
  /// Sends `signo`, waits up to `grace` for the exit, then SIGKILLs. Returns the wait status
  /// (or -1 when it had already been reaped).
  int Stop(int signo, std::chrono::milliseconds grace);
  /// Sends a signal without waiting.
  void Signal(int signo);

 private:
  pid_t pid_ = -1;
  bool reaped_ = false;
  int status_ = -1;
};

/// Direct children of `pid` (from /proc/*/stat).
std::vector<pid_t> ChildrenOf(pid_t pid);
/// VmRSS of `pid` and all its descendants, in KiB (0 for a process that is gone).
long TreeRssKb(pid_t pid);
/// Total CPU time (utime + stime) of `pid` in clock ticks; -1 when gone.
long CpuTicks(pid_t pid);

}  // namespace tlqr::reliability
