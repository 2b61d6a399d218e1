#include "signals.hpp"

#include <pthread.h>
#include <signal.h>

namespace tlqr::server {

namespace {
// SIGUSR2 only tells the watcher thread to stop; it never reaches a handler either.
sigset_t Watched() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGUSR2);
  return set;
}
}  // namespace

void SignalWatcher::BlockInThisThread() {
  const sigset_t set = Watched();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

SignalWatcher::SignalWatcher(std::function<void(int)> on_signal) : on_signal_(std::move(on_signal)) {
  BlockInThisThread();
  thread_ = std::thread([this] {
    const sigset_t set = Watched();
    for (;;) {
      int signo = 0;
      if (sigwait(&set, &signo) != 0) continue;
      if (signo == SIGUSR2) return;
      on_signal_(signo);
    }
  });
}

SignalWatcher::~SignalWatcher() {
  pthread_kill(thread_.native_handle(), SIGUSR2);
  thread_.join();
}

}  // namespace tlqr::server
