#include "worker.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <spdlog/spdlog.h>

#include <cstdio>
#include <system_error>

#include "tlqr/runtime/priority.hpp"

extern char** environ;

namespace tlqr::server {

namespace {
constexpr int kWorkerFd = 3;

void ThrowErrno(const char* what) { throw std::system_error(errno, std::generic_category(), what); }
}  // namespace

std::vector<std::string> WorkerArgs(const PlannerConfig& config, int solver_nice) {
  char tolerance[32];
  std::snprintf(tolerance, sizeof tolerance, "%.17g", config.tolerance);  // exact round trip
  return {"--worker", "--worker-fd", std::to_string(kWorkerFd),
          "--auto-solver", config.auto_solver,
          "--max-iterations", std::to_string(config.max_iterations),
          "--tolerance", tolerance, "--solver-nice", std::to_string(solver_nice)};
}

int RunWorker(int fd, const PlannerConfig& config, int solver_nice) {
  // The front owns our lifetime: die with it, ignore terminal signals (it drains first).
  prctl(PR_SET_PDEATHSIG, SIGKILL);
  signal(SIGINT, SIG_IGN);
  signal(SIGTERM, SIG_IGN);
  signal(SIGPIPE, SIG_IGN);
  sigset_t none;
  sigemptyset(&none);
  pthread_sigmask(SIG_SETMASK, &none, nullptr);
  if (getppid() == 1) return 1;
  // A worker restarted after the front joined DDS inherits its sockets: drop everything but
  // stdio and our socket.
  if (fd == kWorkerFd) close_range(kWorkerFd + 1, ~0u, 0);
  runtime::LowerThreadPriority(solver_nice);  // before any thread of the solver starts
  PlannerConfig one_thread = config;
  one_thread.solver_threads = 1;  // one solve per worker process; the pool gives the parallelism
  Planner planner(one_thread);
  std::string frame;
  for (;;) {
    if (ReadFrame(fd, frame, std::nullopt) != ReadStatus::kOk) return 0;
    Plan plan;
    try {
      const SolveJob job = DecodeJob(frame);
      plan = job.valid ? planner.Solve(*job.valid, job.deadline, job.hand_over.get())
                       : planner.Solve(job.request, job.deadline);
    } catch (const std::exception& e) {
      plan = Plan::Failure(Status::kInternalError, std::string("worker: ") + e.what());
    }
    WriteFrame(fd, EncodePlan(plan));
  }
}

WorkerProcess::WorkerProcess(std::string exe, std::vector<std::string> args)
    : exe_(std::move(exe)), args_(std::move(args)) {
  Start();
}

WorkerProcess::~WorkerProcess() { Stop(false); }

void WorkerProcess::Start() {
  int sv[2];
  if (socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0) ThrowErrno("socketpair");
  // dup2 onto fd 3 clears close-on-exec; if the child's end already is fd 3, move it first.
  if (sv[1] == kWorkerFd) {
    const int moved = fcntl(sv[1], F_DUPFD_CLOEXEC, kWorkerFd + 1);
    close(sv[1]);
    sv[1] = moved;
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, sv[1], kWorkerFd);
  std::vector<char*> argv{exe_.data()};
  for (auto& a : args_) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, exe_.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(sv[1]);
  if (rc != 0) {
    close(sv[0]);
    throw std::system_error(rc, std::generic_category(), "posix_spawn " + exe_);
  }
  pid_ = pid;
  fd_ = sv[0];
  ++restarts_;
  spdlog::debug("worker {} started", pid_);
}

void WorkerProcess::Stop(bool kill_it) {
  if (pid_ <= 0) return;
  if (kill_it) ::kill(pid_, SIGKILL);
  close(fd_);  // a live worker sees EOF and exits
  int status = 0;
  while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  pid_ = -1;
  fd_ = -1;
}

WorkerProcess::Outcome WorkerProcess::Solve(const SolveJob& job, std::chrono::milliseconds grace,
                                            Plan& plan) {
  std::string frame;
  ReadStatus status = ReadStatus::kClosed;
  try {
    WriteFrame(fd_, EncodeJob(job));
    status = ReadFrame(fd_, frame, job.deadline + grace);
  } catch (const std::system_error& e) {
    spdlog::warn("worker {}: {}", pid_, e.what());
  }
  if (status == ReadStatus::kOk) {
    plan = DecodePlan(frame);
    return Outcome::kSolved;
  }
  const bool hung = status == ReadStatus::kTimeout;
  spdlog::warn("worker {} {}; restarting it", pid_, hung ? "did not answer in time" : "died");
  Stop(true);
  Start();
  return hung ? Outcome::kHung : Outcome::kDied;
}

}  // namespace tlqr::server
