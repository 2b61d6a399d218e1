#pragma once
/// @file signals.hpp
/// SIGINT/SIGTERM without a signal handler: the signals are blocked in every thread and one
/// thread receives them with sigwait() and calls a plain function (which, in the server,
/// sets a DDS guard condition). No flags written from async-signal context.

#include <functional>
#include <thread>

namespace tlqr::server {

class SignalWatcher {
 public:
  /// Blocks SIGINT and SIGTERM in the calling thread (and so in threads it creates later):
  /// construct it first in main(). `on_signal(signo)` runs on the watcher's thread.
  explicit SignalWatcher(std::function<void(int)> on_signal);
  ~SignalWatcher();
  SignalWatcher(const SignalWatcher&) = delete;
  SignalWatcher& operator=(const SignalWatcher&) = delete;

  /// Blocks SIGINT/SIGTERM in the calling thread only (call before creating threads).
  static void BlockInThisThread();

 private:
  std::function<void(int)> on_signal_;
  std::thread thread_;
};

}  // namespace tlqr::server
