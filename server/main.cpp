// tlqr_server: the DDS planning service (see server/server.hpp). Also the solver worker
// (--worker, started by the server itself) and the stand-alone monitor (--monitor-only).
// The command-line convention and the exit statuses: docs/cli.md.
#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <cstdio>
#include <map>

#include "config.hpp"
#include "tlqr/runtime/command_line.hpp"
#include "tlqr/runtime/heap.hpp"
#include "tlqr/runtime/priority.hpp"
#include "server.hpp"
#include "signals.hpp"
#include "worker.hpp"

namespace {

constexpr const char* kFooter =
    "Settings: built-in defaults (shown above), then the --config file (every key in\n"
    "server/tlqr_server.example.toml), then these flags.\n"
    "Exit status: 0 after a clean shutdown (SIGINT/SIGTERM: queued requests are answered\n"
    "first); 1 for a usage, configuration or start-up error (one line on stderr says what to\n"
    "change, naming the flag or the file, line and key).";

}  // namespace

int main(int argc, char** argv) {
  using namespace tlqr::server;
  ServerConfig c;
  bool worker = false, no_monitor = false;
  int worker_fd = -1;
  int64_t cooldown_ms = c.monitor.cooldown.count(), grace_ms = c.pool.grace.count();
  int64_t fast_spin_us = c.pool.fast_spin.count();
  int64_t lease_ms = c.lease.count(), status_ms = c.status_period.count(),
          idle_ms = c.client_idle.count();
  std::string config_file;
  CLI::App app{"tlqr_server: T-LQR planning service over DDS", "tlqr_server"};
  tlqr::runtime::UseConvention(app, "tlqr_server", kFooter);
  // The TOML key of each setting a flag sets, for Validate()'s messages.
  std::map<std::string, CLI::Option*> flag_of;
  auto setting = [&](const char* key, CLI::Option* option) { flag_of[key] = option; };
  app.add_option("--config", config_file, "TOML configuration file (flags override it)")
      ->check(CLI::ExistingFile);
  setting("dds.config", app.add_option("--dds-config", c.dds.config_file,
                                       "Cyclone DDS XML (else CYCLONEDDS_URI, else built-in loopback)"));
  setting("dds.domain", app.add_option("--domain", c.dds.domain, "DDS domain id (0..232)"));
  setting("dds.client_partitions",
          app.add_flag("--client-partitions", c.client_partitions,
                       "write each client's plans in its partition tlqr/client/<id> (DDS Security)"));
  setting("server.id", app.add_option("--server-id", c.server_id, "id stamped on plans (default host-pid-start)"));
  setting("server.workers", app.add_option("--workers", c.pool.workers, "solver worker processes (0 = one per core)"));
  setting("server.fast_threads",
          app.add_option("--fast-threads", c.pool.fast_threads,
                         "in-process Riccati solver threads (-1 = as many as workers, 0 = every solve in a worker)"));
  setting("server.queue_capacity",
          app.add_option("--queue-capacity", c.pool.queue_capacity, "waiting requests before `busy` (at least 1)"));
  setting("server.default_deadline_ms",
          app.add_option("--default-deadline-ms", c.default_deadline_ms, "when a request gives no deadline_ms"));
  setting("server.deadline_grace_ms",
          app.add_option("--deadline-grace-ms", grace_ms, "past a deadline before a stuck worker is killed"));
  setting("server.cache_entries",
          app.add_option("--cache-entries", c.cache_entries, "answered requests kept for retries"));
  setting("server.heap_reserve_bytes",
          app.add_option("--heap-reserve-bytes", c.heap_reserve_bytes,
                         "heap touched once at start, so that caches fill on resident pages (0 = none)"));
  setting("server.fast_spin_us",
          app.add_option("--fast-spin-us", fast_spin_us,
                         "longest an in-process solver thread polls for the next request before it sleeps, "
                         "0..100000; it polls only while requests come that soon (0 = never)"));
  setting("server.solver_nice",
          app.add_option("--solver-nice", c.pool.solver_nice,
                         "how much nicer solver threads and workers run than the DDS threads (0..19)"));
  app.add_flag("--no-monitor", no_monitor, "do not run the replanning monitor here");
  app.add_flag("--monitor-only", c.monitor_only, "run only the replanning monitor");
  setting("monitor.replan_threshold",
          app.add_option("--replan-threshold", c.monitor.default_threshold,
                         "replan threshold of requests that give none (tracking error, state units)"));
  setting("monitor.cooldown_steps",
          app.add_option("--replan-cooldown-steps", c.monitor.cooldown_steps,
                         "after a replan triggered at step s, skip the reports of steps s .. s+N-1 (0 = none)"));
  setting("monitor.cooldown_ms",
          app.add_option("--replan-cooldown-ms", cooldown_ms, "per-client wall time with no replan after one (0 = none)"));
  setting("planner.auto_solver",
          app.add_option("--auto-solver", c.pool.planner.auto_solver, "backend for solver=auto: riccati or ipopt"));
  setting("planner.max_iterations",
          app.add_option("--max-iterations", c.pool.planner.max_iterations, "default iteration limit"));
  setting("planner.tolerance", app.add_option("--tolerance", c.pool.planner.tolerance, "optimizer tolerance"));
  setting("server.log_level",
          app.add_option("--log-level", c.log_level, "trace, debug, info, warn, error, critical or off"));
  setting("server.lease_ms",
          app.add_option("--lease-ms", lease_ms, "liveliness lease: peers drop this server after this long silent"));
  setting("server.status_period_ms",
          app.add_option("--status-period-ms", status_ms, "status publication period (at most lease/2)"));
  setting("server.client_idle_ms",
          app.add_option("--client-idle-ms", idle_ms, "forget (unregister) clients idle this long"));
  app.add_flag("--ros2", c.ros2.enabled, "also serve the ROS 2 Plan service and topics (docs/ros2.md)");
  setting("ros2.namespace", app.add_option("--ros2-namespace", c.ros2.ros_namespace,
                                           "ROS 2 namespace of the service and topics (default /tlqr)"));
  setting("ros2.frame_id", app.add_option("--ros2-frame-id", c.ros2.frame_id,
                                          "frame_id of the published path, tube and policy (default map)"));
  app.add_flag("--worker", worker, "internal: run as a solver worker")->group("");
  app.add_option("--worker-fd", worker_fd, "internal: the worker's socket")->group("");
  if (const auto exit = tlqr::runtime::Parse(app, argc, argv)) return *exit;
  try {
    if (!config_file.empty()) {
      // The file, then the flags again on top of it.
      LoadConfigFile(config_file, c);
      cooldown_ms = c.monitor.cooldown.count();
      grace_ms = c.pool.grace.count();
      fast_spin_us = c.pool.fast_spin.count();
      lease_ms = c.lease.count();
      status_ms = c.status_period.count();
      idle_ms = c.client_idle.count();
      app.parse(argc, argv);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tlqr_server: %s\n", e.what());
    return tlqr::runtime::kUsageExit;
  }
  c.monitor.cooldown = std::chrono::milliseconds(cooldown_ms);
  c.pool.grace = std::chrono::milliseconds(grace_ms);
  c.pool.fast_spin = std::chrono::microseconds(fast_spin_us);
  c.lease = std::chrono::milliseconds(lease_ms);
  c.status_period = std::chrono::milliseconds(status_ms);
  c.client_idle = std::chrono::milliseconds(idle_ms);
  if (no_monitor) c.monitor.enabled = false;
  if (const auto problem = Validate(c)) {
    // Named by the flag when one set it, else by the key (a default, or the file).
    std::string where = problem->key;
    if (const auto flag = flag_of.find(problem->key); flag != flag_of.end() && flag->second->count() > 0) {
      where = flag->second->get_name() + " (" + problem->key + ")";
    }
    std::fprintf(stderr, "tlqr_server: %s: %s\n", where.c_str(), problem->message.c_str());
    return tlqr::runtime::kUsageExit;
  }
  // Before any thread starts (runtime/heap.hpp): plans are freed and made anew.
  tlqr::runtime::KeepFreedMemory();
  if (worker) return RunWorker(worker_fd, c.pool.planner, c.pool.solver_nice);
  spdlog::set_default_logger(spdlog::stderr_color_mt("tlqr_server"));
  spdlog::set_level(spdlog::level::from_str(c.log_level));
  spdlog::set_pattern("[%H:%M:%S.%e] [%P] [%^%l%$] %v");
  try {
    std::atomic<Server*> running{nullptr};
    std::atomic<bool> signalled{false};
    SignalWatcher signals([&](int signo) {
      spdlog::info("signal {}: draining", signo);
      signalled = true;
      if (Server* s = running.load()) s->Shutdown();
    });
    Server server(c);
    running = &server;
    if (signalled) server.Shutdown();  // a signal that came while starting up
    const int status = server.Run();
    running = nullptr;
    return status;
  } catch (const std::exception& e) {
    spdlog::critical("{}", e.what());
    return 1;
  }
}
