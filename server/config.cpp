#include "config.hpp"

#include <unistd.h>

#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>
#include <toml++/toml.h>

#include "tlqr/ros2/names.hpp"
#include "tlqr/runtime/priority.hpp"
#include "tlqr/types/limits.hpp"

namespace tlqr::server {

namespace {

std::string Join(const auto& names) {
  std::string out;
  for (const char* n : names) out += (out.empty() ? "" : ", ") + std::string(n);
  return out;
}

bool OneOf(const std::string& value, const auto& names) {
  for (const char* n : names) {
    if (value == n) return true;
  }
  return false;
}

/// Collects the first problem; later checks do nothing once one is found.
class Checker {
 public:
  template <class T>
  void Range(const char* key, T value, T lo, T hi, const std::string& what) {
    if (!problem_ && !(value >= lo && value <= hi)) {
      Fail(key, "is " + Text(value) + ", must be from " + Text(lo) + " to " + Text(hi) + " (" + what + ")");
    }
  }
  template <class T>
  void AtLeast(const char* key, T value, T lo, const std::string& what) {
    if (!problem_ && !(value >= lo)) Fail(key, "is " + Text(value) + ", must be at least " + Text(lo) + " (" + what + ")");
  }
  void Positive(const char* key, double value, const std::string& what) {
    if (!problem_ && !(std::isfinite(value) && value > 0)) {
      Fail(key, "is " + Text(value) + ", must be a positive number (" + what + ")");
    }
  }
  void Name(const char* key, const std::string& value, const auto& names, const std::string& what) {
    if (!problem_ && !OneOf(value, names)) {
      Fail(key, "'" + value + "' is not " + what + "; use one of " + Join(names));
    }
  }
  void Fail(const char* key, std::string message) {
    if (!problem_) problem_ = ConfigProblem{key, std::move(message)};
  }
  std::optional<ConfigProblem> problem() && { return std::move(problem_); }

 private:
  template <class T>
  static std::string Text(T v) {
    if constexpr (std::is_floating_point_v<T>) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%g", v);
      return buf;
    } else {
      return std::to_string(v);
    }
  }
  std::optional<ConfigProblem> problem_;
};

/// The source line of every key a file gave ("section.key" -> line), for the messages.
using Lines = std::map<std::string, int>;

class Section {
 public:
  Section(const toml::table& root, const char* name, const std::string& path, Lines& lines)
      : name_(name), path_(path), lines_(lines) {
    const toml::node* node = root.get(name);
    if (node == nullptr) return;
    table_ = node->as_table();
    if (table_ == nullptr) Fail(name, node->source().begin.line, "must be a table ([" + std::string(name) + "])");
  }
  /// Rejects keys that no Get() asked for.
  void RejectUnknown() const {
    if (table_ == nullptr) return;
    for (const auto& [key, value] : *table_) {
      if (!known_.count(std::string(key.str()))) {
        Fail(Name(key.str()), static_cast<int>(key.source().begin.line),
             "unknown key; the keys of [" + std::string(name_) + "] are " + KnownList() +
                 " (server/tlqr_server.example.toml)");
      }
    }
  }

  /// Reads `key` if present: its type is checked here, its value by Validate().
  template <class T>
  void Get(const char* key, T& out) {
    known_.insert(key);
    order_.push_back(key);
    if (table_ == nullptr) return;
    const toml::node* node = table_->get(key);
    if (node == nullptr) return;
    const int line = static_cast<int>(node->source().begin.line);
    lines_[Name(key)] = line;
    if constexpr (std::is_same_v<T, bool>) {
      auto v = node->value_exact<bool>();
      if (!v) Fail(Name(key), line, "must be true or false");
      out = *v;
    } else if constexpr (std::is_same_v<T, std::string>) {
      auto v = node->value_exact<std::string>();
      if (!v) Fail(Name(key), line, "must be a string (in quotes)");
      out = *v;
    } else if constexpr (std::is_floating_point_v<T>) {
      auto v = node->value<double>();
      if (!v) Fail(Name(key), line, "must be a number");
      out = *v;
    } else {
      auto v = node->value_exact<int64_t>();
      if (!v) Fail(Name(key), line, "must be an integer");
      if constexpr (std::is_unsigned_v<T>) {
        if (*v < 0) Fail(Name(key), line, "is " + std::to_string(*v) + ", must be a non-negative integer");
      } else if (sizeof(T) < sizeof(int64_t) &&
                 (*v < int64_t{std::numeric_limits<T>::min()} || *v > int64_t{std::numeric_limits<T>::max()})) {
        Fail(Name(key), line, "is " + std::to_string(*v) + ", too large for an integer setting");
      }
      out = static_cast<T>(*v);
    }
  }
  template <class Duration>
  void GetDuration(const char* key, Duration& out) {
    int64_t n = out.count();
    Get(key, n);
    out = Duration(n);
  }

 private:
  std::string Name(std::string_view key) const { return std::string(name_) + "." + std::string(key); }
  std::string KnownList() const {
    std::string out;
    for (const auto& k : order_) out += (out.empty() ? "" : ", ") + k;
    return out;
  }
  [[noreturn]] void Fail(const std::string& key, int line, const std::string& what) const {
    throw std::runtime_error(path_ + ":" + std::to_string(line) + ": " + key + ": " + what);
  }
  const char* name_;
  const std::string& path_;
  Lines& lines_;
  const toml::table* table_ = nullptr;
  std::set<std::string> known_;
  std::vector<std::string> order_;
};

}  // namespace

std::optional<ConfigProblem> Validate(const ServerConfig& c) {
  Checker k;
  k.Range("dds.domain", c.dds.domain, 0, 232, "a DDS domain id");
  // Clients address servers by id, and a request's target_server is at most kMaxIdLength.
  if (c.server_id.size() > kMaxIdLength) {
    k.Fail("server.id", "is " + std::to_string(c.server_id.size()) + " characters long, must be at most " +
                            std::to_string(kMaxIdLength) + " (a request's target_server is no longer)");
  }
  k.AtLeast("server.workers", c.pool.workers, 0, "solver processes; 0 = one per core");
  k.AtLeast("server.fast_threads", c.pool.fast_threads, -1,
            "in-process Riccati threads; -1 = as many as workers, 0 = none");
  k.AtLeast("server.queue_capacity", c.pool.queue_capacity, 1, "waiting requests before `busy`");
  k.Positive("server.default_deadline_ms", c.default_deadline_ms, "the deadline of a request that gives none");
  k.AtLeast("server.deadline_grace_ms", c.pool.grace.count(), int64_t{0},
            "past a deadline before a stuck worker is killed");
  k.Range("server.solver_nice", c.pool.solver_nice, 0, runtime::kMaxNice,
          "how much nicer solver threads run than the DDS threads");
  k.Range("server.fast_spin_us", c.pool.fast_spin.count(), int64_t{0}, int64_t{100000},
          "the longest a solver thread polls for the next request; 0 = never");
  k.Name("server.log_level", c.log_level, kLogLevels, "a log level");
  k.AtLeast("server.lease_ms", c.lease.count(), int64_t{1}, "peers drop this server after this long silent");
  k.AtLeast("server.status_period_ms", c.status_period.count(), int64_t{1}, "the status publication period");
  if (2 * c.status_period.count() > c.lease.count()) {
    k.Fail("server.status_period_ms",
           "is " + std::to_string(c.status_period.count()) + " ms, more than half of server.lease_ms (" +
               std::to_string(c.lease.count()) + " ms); raise the lease or publish more often");
  }
  k.AtLeast("server.client_idle_ms", c.client_idle.count(), int64_t{1}, "clients idle this long are forgotten");
  k.AtLeast("server.drain_grace_ms", c.drain_grace.count(), int64_t{0}, "after a signal, late requests get `busy`");
  k.AtLeast("server.refusal_holdoff_ms", c.refusal_holdoff.count(), int64_t{0},
            "copies of a request this soon after its refusal get no second answer");
  k.Name("planner.auto_solver", c.pool.planner.auto_solver, kAutoSolvers, "a backend for solver \"auto\"");
  k.Range("planner.max_iterations", c.pool.planner.max_iterations, 1, kMaxIterationsLimit,
          "the iteration limit of a request that gives none");
  k.Positive("planner.tolerance", c.pool.planner.tolerance, "the optimizer's convergence tolerance");
  k.Positive("monitor.replan_threshold", c.monitor.default_threshold,
             "the tracking error that triggers a replan when the request gives none");
  k.AtLeast("monitor.cooldown_steps", c.monitor.cooldown_steps, 0, "plan steps with no replan after one; 0 = none");
  k.AtLeast("monitor.cooldown_ms", c.monitor.cooldown.count(), int64_t{0}, "wall time with no replan after one; 0 = none");
  k.AtLeast("monitor.replan_deadline_ms", c.monitor.replan_deadline.count(), int64_t{1}, "the solve budget of a replan");
  if (const auto why = ros2::NamespaceProblem(c.ros2.ros_namespace)) k.Fail("ros2.namespace", "is " + Quote(c.ros2.ros_namespace) + ", " + *why);
  k.Name("ros2.distro", c.ros2.distro, ros2::kDistros, "a ROS 2 release whose graph entry the server writes");
  if (const auto why = ros2::NodeNameProblem(c.ros2.node_name)) k.Fail("ros2.node_name", "is " + Quote(c.ros2.node_name) + ", " + *why);
  if (c.ros2.frame_id.size() > kMaxIdLength || c.ros2.frame_id.find_first_of(" \t\n") != std::string::npos) {
    k.Fail("ros2.frame_id", "must be at most " + std::to_string(kMaxIdLength) + " characters, with no spaces");
  }
  return std::move(k).problem();
}

void LoadConfigFile(const std::string& path, ServerConfig& c) {
  toml::table root;
  try {
    root = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    if (!e.source().begin) throw std::runtime_error(path + ": " + std::string(e.description()));
    throw std::runtime_error(path + ":" + std::to_string(e.source().begin.line) + ": " +
                             std::string(e.description()));
  }
  for (const auto& [key, value] : root) {
    static const std::set<std::string> kSections{"dds", "server", "planner", "monitor", "ros2"};
    if (!kSections.count(std::string(key.str()))) {
      throw std::runtime_error(path + ":" + std::to_string(key.source().begin.line) + ": " +
                               std::string(key.str()) + ": unknown section; use dds, server, planner, monitor, ros2");
    }
  }
  Lines lines;
  {
    Section s(root, "dds", path, lines);
    s.Get("domain", c.dds.domain);
    s.Get("config", c.dds.config_file);
    s.Get("client_partitions", c.client_partitions);
    s.RejectUnknown();
  }
  {
    Section s(root, "server", path, lines);
    s.Get("id", c.server_id);
    s.Get("workers", c.pool.workers);
    s.Get("fast_threads", c.pool.fast_threads);
    s.Get("queue_capacity", c.pool.queue_capacity);
    s.Get("default_deadline_ms", c.default_deadline_ms);
    s.GetDuration("deadline_grace_ms", c.pool.grace);
    s.Get("cache_entries", c.cache_entries);
    s.Get("cache_bytes", c.cache_bytes);
    s.Get("heap_reserve_bytes", c.heap_reserve_bytes);
    s.Get("solver_nice", c.pool.solver_nice);
    s.GetDuration("fast_spin_us", c.pool.fast_spin);
    s.Get("log_level", c.log_level);
    s.GetDuration("status_period_ms", c.status_period);
    s.GetDuration("lease_ms", c.lease);
    s.GetDuration("client_idle_ms", c.client_idle);
    s.GetDuration("drain_grace_ms", c.drain_grace);
    s.GetDuration("refusal_holdoff_ms", c.refusal_holdoff);
    s.RejectUnknown();
  }
  {
    Section s(root, "planner", path, lines);
    s.Get("auto_solver", c.pool.planner.auto_solver);
    s.Get("max_iterations", c.pool.planner.max_iterations);
    s.Get("tolerance", c.pool.planner.tolerance);
    s.RejectUnknown();
  }
  {
    Section s(root, "monitor", path, lines);
    s.Get("enabled", c.monitor.enabled);
    s.Get("replan_threshold", c.monitor.default_threshold);
    s.Get("cooldown_steps", c.monitor.cooldown_steps);
    s.GetDuration("cooldown_ms", c.monitor.cooldown);
    s.GetDuration("replan_deadline_ms", c.monitor.replan_deadline);
    s.RejectUnknown();
  }
  {
    Section s(root, "ros2", path, lines);
    s.Get("enabled", c.ros2.enabled);
    s.Get("namespace", c.ros2.ros_namespace);
    s.Get("frame_id", c.ros2.frame_id);
    s.Get("node_name", c.ros2.node_name);
    s.Get("distro", c.ros2.distro);
    s.RejectUnknown();
  }
  if (auto problem = Validate(c)) {
    const auto line = lines.find(problem->key);
    throw std::runtime_error(path + (line == lines.end() ? "" : ":" + std::to_string(line->second)) + ": " +
                             problem->key + ": " + problem->message);
  }
}

std::string DefaultServerId() {
  char host[256] = {};
  gethostname(host, sizeof host - 1);
  const auto start = std::chrono::duration_cast<std::chrono::milliseconds>(
      std::chrono::system_clock::now().time_since_epoch()).count();
  return std::string(host) + "-" + std::to_string(getpid()) + "-" + std::to_string(start % 100000000);
}

}  // namespace tlqr::server
