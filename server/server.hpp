#pragma once
/// @file server.hpp
/// The DDS planning service (docs/protocol.md): reads plan requests, answers each exactly once.
///
/// Process architecture: this front process does DDS, validation, idempotency and the
/// bounded queue; solves run in a pool of solver worker processes (worker_pool.hpp), so
/// they use every core without two MUMPS solves in one process. The replanning monitor
/// (monitor.hpp) runs in this process unless disabled, or alone with monitor_only.
///
/// Every request gets one reply, correlated by (client id, request id): a plan, or a
/// status with a message: invalid_request (validator's message, or an id reused with other
/// content), busy (queue full, or shutting down), timeout (deadline passed in the queue or
/// in the solver), the solver's own status, internal_error (anything else). The request's
/// way through the server's parts (intake.hpp, dispatch.hpp, reply.hpp, monitor_link.hpp):
/// docs/development.md "The server's parts".

#include <atomic>
#include <memory>

#include "config.hpp"

namespace tlqr::server {

class Server {
 public:
  /// Starts the workers and joins the DDS domain.
  /// @throws tlqr::dds::Error, std::system_error when either fails.
  explicit Server(ServerConfig config);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  /// Serves until Shutdown(); then answers what is in flight and returns 0.
  int Run();
  /// Safe from any thread (e.g. the signal watcher).
  void Shutdown();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tlqr::server
