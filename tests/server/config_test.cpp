// TOML configuration (server/config.hpp).
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>

#include "tlqr/server/config.hpp"

namespace tlqr::server {
namespace {

std::string WriteTemp(const std::string& text) {
  char path[] = "/tmp/tlqr_config_testXXXXXX";
  const int fd = mkstemp(path);
  close(fd);
  std::ofstream(path) << text;
  return path;
}

TEST(Config, FileOverridesDefaults) {
  const std::string path = WriteTemp(
      "[dds]\ndomain = 12\n[server]\nworkers = 3\nqueue_capacity = 5\nheap_reserve_bytes = 0\n"
      "[planner]\ntolerance = 1e-7\n[monitor]\nenabled = false\ncooldown_ms = 50\n");
  ServerConfig c;
  LoadConfigFile(path, c);
  std::remove(path.c_str());
  EXPECT_EQ(c.dds.domain, 12);
  EXPECT_EQ(c.pool.workers, 3);
  EXPECT_EQ(c.pool.queue_capacity, 5);
  EXPECT_EQ(c.heap_reserve_bytes, 0u) << "0 turns the start-up reservation off";
  EXPECT_DOUBLE_EQ(c.pool.planner.tolerance, 1e-7);
  EXPECT_FALSE(c.monitor.enabled);
  EXPECT_EQ(c.monitor.cooldown.count(), 50);
  EXPECT_EQ(c.default_deadline_ms, ServerConfig{}.default_deadline_ms) << "untouched keys keep defaults";
}

TEST(Config, UnknownKeyIsNamed) {
  const std::string path = WriteTemp("[server]\nwrokers = 3\n");
  ServerConfig c;
  try {
    LoadConfigFile(path, c);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("server.wrokers"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}

TEST(Config, WrongTypeIsNamed) {
  const std::string path = WriteTemp("[monitor]\nreplan_threshold = \"high\"\n");
  ServerConfig c;
  try {
    LoadConfigFile(path, c);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("monitor.replan_threshold"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}

TEST(Config, NegativeHeapReserveIsNamed) {
  const std::string path = WriteTemp("[server]\nheap_reserve_bytes = -1\n");
  ServerConfig c;
  try {
    LoadConfigFile(path, c);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("server.heap_reserve_bytes"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("non-negative"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}

/// `[server] key = value` is refused, with an error that names server.key.
void ExpectServerKeyRefused(const std::string& key, const std::string& value) {
  const std::string path = WriteTemp("[server]\n" + key + " = " + value + "\n");
  ServerConfig c;
  try {
    LoadConfigFile(path, c);
    ADD_FAILURE() << "expected an error for " << key << " = " << value;
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("server." + key), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}

TEST(Config, ASolverNiceOutsideZeroToNineteenIsNamed) {
  for (const char* value : {"20", "-1"}) ExpectServerKeyRefused("solver_nice", value);
}

TEST(Config, AFastSpinOutsideZeroToATenthOfASecondIsNamed) {
  for (const char* value : {"100001", "-1"}) ExpectServerKeyRefused("fast_spin_us", value);
  const std::string path = WriteTemp("[server]\nfast_spin_us = 0\n");
  ServerConfig c;
  LoadConfigFile(path, c);
  EXPECT_EQ(c.pool.fast_spin.count(), 0) << "0 turns the polls off";
  std::remove(path.c_str());
}

TEST(Config, TheShippedExampleLoads) {
  ServerConfig c;
  EXPECT_NO_THROW(LoadConfigFile(TLQR_SERVER_EXAMPLE_TOML, c));
  EXPECT_EQ(c.pool.queue_capacity, 64);
  EXPECT_EQ(c.heap_reserve_bytes, std::size_t{64} << 20);
  EXPECT_EQ(c.pool.solver_nice, 10);
  EXPECT_EQ(c.pool.fast_spin.count(), 300) << "adaptive polls of at most 0.3 ms unless told otherwise";
  EXPECT_EQ(c.monitor.cooldown_steps, 2) << "the cool-down counts plan steps";
  EXPECT_EQ(c.monitor.cooldown.count(), 0) << "no wall-clock cool-down unless asked for";
}

TEST(Validate, TheDefaultsAreValid) {
  const auto problem = Validate(ServerConfig{});
  EXPECT_FALSE(problem) << problem->key << ": " << problem->message;
}

struct Rule {
  const char* name;
  std::function<void(ServerConfig&)> change;
  const char* key;
  const char* says;  ///< part of the message: the accepted values or the bound
};

TEST(Validate, EveryRuleNamesTheKeyAndWhatToGive) {
  const Rule rules[] = {
      {"log level", [](ServerConfig& c) { c.log_level = "verbose"; }, "server.log_level",
       "use one of trace, debug, info, warn, error, critical, off"},
      {"auto solver", [](ServerConfig& c) { c.pool.planner.auto_solver = "auto"; }, "planner.auto_solver",
       "use one of riccati, ipopt"},
      {"domain", [](ServerConfig& c) { c.dds.domain = 233; }, "dds.domain", "from 0 to 232"},
      {"server id", [](ServerConfig& c) { c.server_id = std::string(129, 's'); }, "server.id",
       "is 129 characters long, must be at most 128"},
      {"workers", [](ServerConfig& c) { c.pool.workers = -1; }, "server.workers", "at least 0"},
      {"fast threads", [](ServerConfig& c) { c.pool.fast_threads = -2; }, "server.fast_threads", "at least -1"},
      {"queue", [](ServerConfig& c) { c.pool.queue_capacity = 0; }, "server.queue_capacity", "at least 1"},
      {"deadline", [](ServerConfig& c) { c.default_deadline_ms = 0; }, "server.default_deadline_ms", "positive"},
      {"grace", [](ServerConfig& c) { c.pool.grace = std::chrono::milliseconds(-1); }, "server.deadline_grace_ms",
       "at least 0"},
      {"nice", [](ServerConfig& c) { c.pool.solver_nice = 20; }, "server.solver_nice", "from 0 to 19"},
      {"spin", [](ServerConfig& c) { c.pool.fast_spin = std::chrono::microseconds(100001); }, "server.fast_spin_us",
       "from 0 to 100000"},
      {"status period", [](ServerConfig& c) { c.status_period = std::chrono::milliseconds(1001); },
       "server.status_period_ms", "more than half of server.lease_ms (2000 ms)"},
      {"lease", [](ServerConfig& c) { c.lease = std::chrono::milliseconds(0); }, "server.lease_ms", "at least 1"},
      {"idle", [](ServerConfig& c) { c.client_idle = std::chrono::milliseconds(0); }, "server.client_idle_ms",
       "at least 1"},
      {"drain", [](ServerConfig& c) { c.drain_grace = std::chrono::milliseconds(-5); }, "server.drain_grace_ms",
       "at least 0"},
      {"iterations", [](ServerConfig& c) { c.pool.planner.max_iterations = 0; }, "planner.max_iterations",
       "from 1 to 100000"},
      {"tolerance", [](ServerConfig& c) { c.pool.planner.tolerance = std::nan(""); }, "planner.tolerance", "positive"},
      {"threshold", [](ServerConfig& c) { c.monitor.default_threshold = 0; }, "monitor.replan_threshold", "positive"},
      {"cool-down steps", [](ServerConfig& c) { c.monitor.cooldown_steps = -1; }, "monitor.cooldown_steps",
       "at least 0"},
      {"cool-down ms", [](ServerConfig& c) { c.monitor.cooldown = std::chrono::milliseconds(-1); },
       "monitor.cooldown_ms", "at least 0"},
      {"replan deadline", [](ServerConfig& c) { c.monitor.replan_deadline = std::chrono::milliseconds(0); },
       "monitor.replan_deadline_ms", "at least 1"},
  };
  for (const Rule& rule : rules) {
    ServerConfig c;
    rule.change(c);
    const auto problem = Validate(c);
    ASSERT_TRUE(problem) << rule.name << ": accepted";
    EXPECT_EQ(problem->key, rule.key) << rule.name;
    EXPECT_NE(problem->message.find(rule.says), std::string::npos) << rule.name << ": " << problem->message;
  }
}

/// The message LoadConfigFile gives for `text`, or "" when it loads.
std::string LoadError(const std::string& text, std::string* path_out = nullptr) {
  const std::string path = WriteTemp(text);
  if (path_out) *path_out = path;
  ServerConfig c;
  std::string what;
  try {
    LoadConfigFile(path, c);
  } catch (const std::runtime_error& e) {
    what = e.what();
  }
  std::remove(path.c_str());
  return what;
}

TEST(Config, TheRos2DoorIsOffByDefaultAndItsSectionSetsIt) {
  EXPECT_FALSE(ServerConfig{}.ros2.enabled);
  EXPECT_EQ(ServerConfig{}.ros2.ros_namespace, "/tlqr");
  EXPECT_EQ(ServerConfig{}.ros2.frame_id, "map");
  const std::string path = WriteTemp(
      "[ros2]\nenabled = true\nnamespace = \"/fleet/tlqr\"\nframe_id = \"odom\"\nnode_name = \"planner\"\n");
  ServerConfig c;
  LoadConfigFile(path, c);
  std::remove(path.c_str());
  EXPECT_TRUE(c.ros2.enabled);
  EXPECT_EQ(c.ros2.ros_namespace, "/fleet/tlqr");
  EXPECT_EQ(c.ros2.frame_id, "odom");
  EXPECT_EQ(c.ros2.node_name, "planner");
}

TEST(Config, ABadRos2NameIsNamedWithWhatToGive) {
  std::string path;
  std::string what = LoadError("[ros2]\nnamespace = \"tlqr\"\n", &path);
  EXPECT_EQ(what, path + ":2: ros2.namespace: is 'tlqr', must start with '/', e.g. \"/tlqr\"") << what;
  what = LoadError("[ros2]\nnamespace = \"/a//b\"\n", &path);
  EXPECT_NE(what.find("ros2.namespace: is '/a//b', must not hold \"//\""), std::string::npos) << what;
  what = LoadError("[ros2]\nnamespace = \"/tlqr/\"\n", &path);
  EXPECT_NE(what.find("must not end with '/'"), std::string::npos) << what;
  what = LoadError("[ros2]\nnode_name = \"tlqr-server\"\n", &path);
  EXPECT_NE(what.find("ros2.node_name: is 'tlqr-server', may hold only letters, digits and '_'"), std::string::npos)
      << what;
  what = LoadError("[ros2]\nframe_id = \"my map\"\n", &path);
  EXPECT_NE(what.find("ros2.frame_id"), std::string::npos) << what;
  what = LoadError("[ros2]\nenable = true\n", &path);
  EXPECT_NE(what.find("ros2.enable: unknown key"), std::string::npos) << what;
  EXPECT_EQ(LoadError("[ros2]\nnamespace = \"/\"\n"), "") << "the root namespace is fine";
}

TEST(Config, AFileErrorNamesTheFileTheLineAndTheKeyAsWritten) {
  std::string path;
  std::string what = LoadError("[server]\nworkers = 1\n\nlog_level = \"loud\"\n", &path);
  EXPECT_EQ(what.rfind(path + ":4: server.log_level: 'loud' is not a log level; use one of trace", 0), 0u) << what;
  what = LoadError("[monitor]\ncooldown_step = 3\n", &path);
  EXPECT_EQ(what.rfind(path + ":2: monitor.cooldown_step: unknown key", 0), 0u) << what;
  EXPECT_NE(what.find("cooldown_steps"), std::string::npos) << "the known keys are listed: " << what;
  what = LoadError("[planner]\nmax_iterations = 1.5\n", &path);
  EXPECT_EQ(what.rfind(path + ":2: planner.max_iterations: must be an integer", 0), 0u) << what;
  what = LoadError("[planner\n", &path);
  EXPECT_EQ(what.rfind(path + ":1: ", 0), 0u) << what;
  what = LoadError("[surver]\nworkers = 1\n", &path);
  EXPECT_EQ(what.rfind(path + ":1: surver: unknown section", 0), 0u) << what;
}

TEST(Config, ValuesTheFlagsCanGiveTheFileCanGiveToo) {
  const std::string path = WriteTemp("[server]\nfast_threads = -1\n[monitor]\ncooldown_steps = 0\n");
  ServerConfig c;
  c.pool.fast_threads = 3;
  EXPECT_NO_THROW(LoadConfigFile(path, c));
  std::remove(path.c_str());
  EXPECT_EQ(c.pool.fast_threads, -1) << "-1 (as many as workers) was refused as negative";
  EXPECT_EQ(c.monitor.cooldown_steps, 0);
}

}  // namespace
}  // namespace tlqr::server
