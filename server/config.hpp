#pragma once
/// @file config.hpp
/// tlqr_server's configuration: every field has its default here; a TOML file (see
/// server/tlqr_server.example.toml) and then command-line flags override them, and
/// Validate() checks the result (docs/cli.md "Server configuration").

#include <chrono>
#include <cstddef>
#include <optional>
#include <string>

#include "tlqr/dds/participant.hpp"
#include "worker_pool.hpp"

namespace tlqr::server {

struct MonitorConfig {
  bool enabled = true;                      ///< run the replanning monitor in this process
  double default_threshold = 0.25;          ///< when the request gives no replan_threshold
  /// After a replan (or a failed one) triggered by the report of step s, the reports of
  /// steps s .. s + cooldown_steps - 1 of that plan are skipped ("cool-down"): a robot that
  /// steps faster or slower than the wall clock gets the same replans. 0 = none.
  int cooldown_steps = 2;
  /// Per client, wall time after a replan (or a failed one) during which its reports are
  /// skipped too ("cool-down"); 0 = none.
  std::chrono::milliseconds cooldown{0};
  std::chrono::milliseconds replan_deadline{2000};  ///< solve budget of a replan
  /// Revisions in the client's partition (set from ServerConfig::client_partitions).
  bool client_partitions = false;
};

/// The ROS 2 door (docs/ros2.md): the Plan service and the plan, path, tube, tracking and
/// replan-event topics of ROS 2 over rmw_cyclonedds_cpp's conventions, beside the tlqr topics.
struct Ros2Config {
  bool enabled = false;
  std::string ros_namespace = "/tlqr";  ///< service <ns>/plan, topics <ns>/path, ...
  std::string frame_id = "map";         ///< header.frame_id of what the door publishes
  std::string node_name = "tlqr_server";  ///< the node `ros2 node list` shows (namespace "/")
  /// Whose graph entry to write (ros2::kDistros): "jazzy" (Iron and later) or "humble".
  std::string distro = "jazzy";
};

struct ServerConfig {
  dds::DomainOptions dds;
  std::string server_id;           ///< empty = "<host>-<pid>"
  PoolConfig pool;                 ///< workers, queue capacity, planner settings
  double default_deadline_ms = 10000;  ///< when the request gives no deadline_ms
  std::size_t cache_entries = 1024;    ///< answered requests kept for idempotent retries
  std::size_t cache_bytes = 64u << 20;
  /// Heap touched once at start by the solver pool's threads, in their malloc arenas
  /// (runtime/heap.hpp): the replies they make, which the reply cache keeps, land on
  /// resident pages (a first touch is costly: measured in docs/benchmarks.md). 0 = none.
  std::size_t heap_reserve_bytes = 64u << 20;
  MonitorConfig monitor;
  Ros2Config ros2;
  bool monitor_only = false;       ///< no request service: only the replanning monitor
  /// Each client's plans in its own partition, "tlqr/client/<client id>" (docs/protocol.md,
  /// "Client partitions"): with DDS Security permissions, an identity then reads only its
  /// own plans. Off: every plan in the default partition (any plan reader reads them).
  bool client_partitions = false;
  std::string log_level = "info";  ///< one of kLogLevels
  std::chrono::milliseconds status_period{500};  ///< tlqr/server_status publication
  /// Scale-out (docs/protocol.md): the liveliness lease of this server's status writer; peers drop
  /// the server from the routing set when no status arrived for this long. Keep it at
  /// least 2 status periods.
  std::chrono::milliseconds lease{2000};
  /// Plan instances (one per client id) of clients with no plan and no request for this
  /// long are unregistered and forgotten (bounded memory and late-joiner durability).
  std::chrono::milliseconds client_idle{600000};
  std::chrono::milliseconds drain_grace{200};  ///< after a signal, late requests get `busy`
  /// Copies of a request taken this soon after it was refused (busy) get no second answer.
  std::chrono::milliseconds refusal_holdoff{250};
};

/// The accepted values of ServerConfig::log_level and PlannerConfig::auto_solver.
inline constexpr const char* kLogLevels[] = {"trace", "debug", "info", "warn", "error", "critical", "off"};
inline constexpr const char* kAutoSolvers[] = {"riccati", "ipopt"};

/// What is wrong with a configuration: the TOML key of the setting ("section.key", e.g.
/// "planner.auto_solver") and a message that says what to change.
struct ConfigProblem {
  std::string key;
  std::string message;
};

/// Checks every setting of `config` (ranges, accepted names, the lease against the status
/// period). The one check of a configuration: LoadConfigFile() and the program's flags use
/// it. nullopt when the configuration is usable, else the first problem found.
std::optional<ConfigProblem> Validate(const ServerConfig& config);

/// Reads a TOML file into `config` (only the keys it gives), then Validate()s the result.
/// @throws std::runtime_error "<path>:<line>: <section.key as written>: <what is wrong>"
///   for a syntax error, an unknown section or key, a value of the wrong type and every
///   problem Validate() finds in a key the file gives.
void LoadConfigFile(const std::string& path, ServerConfig& config);

/// "<host>-<pid>-<start time>": unique across restarts.
std::string DefaultServerId();

}  // namespace tlqr::server
