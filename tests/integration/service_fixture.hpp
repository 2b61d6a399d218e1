#pragma once
// Fixture of the multi-process service tests: one tlqr_server per test on a DDS domain of its
// own that the harness chooses (dds_domain.hpp), with the built-in loopback configuration (CYCLONEDDS_URI is cleared), stopped at the end
// of the test whatever happens (see process.hpp).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <thread>

#include "tlqr/client/client.hpp"
#include "dds_domain.hpp"
#include "tlqr/process/process.hpp"
#include "tlqr/scenarios/scenarios.hpp"
#include "time_scale.hpp"

namespace tlqr::testing {

inline std::string TestTmp(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const auto dir = std::filesystem::temp_directory_path() / "tlqr_service_tests";
  std::filesystem::create_directories(dir);
  return (dir / (std::string(info->name()) + "-" + name)).string();
}

class Service : public ::testing::Test {
 protected:
  void SetUp() override { unsetenv("CYCLONEDDS_URI"); }

  void TearDown() override {
    clients_.clear();
    if (HasFailure() && server_) std::cerr << "---- server log ----\n" << server_->Log();
  }

  /// Starts the server on the test's domain and waits until a client sees it.
  void StartServer(std::vector<std::string> extra = {}) {
    std::vector<std::string> argv{TLQR_SERVER_EXE, "--domain", std::to_string(domain_),
                                  "--log-level", "debug"};
    argv.insert(argv.end(), extra.begin(), extra.end());
    server_ = std::make_unique<Process>(argv, TestTmp("server.log"));
    participant_ = std::make_unique<dds::Participant>(dds::DomainOptions{domain_, ""});
    ASSERT_TRUE(NewClient().WaitForServer(std::chrono::seconds(20))) << server_->Log();
  }

  client::Client& NewClient(const std::string& id = "") {
    clients_.push_back(std::make_unique<client::Client>(*participant_, client::ClientOptions{id}));
    return *clients_.back();
  }

  client::Client& NewClient(client::ClientOptions options) {
    clients_.push_back(std::make_unique<client::Client>(*participant_, std::move(options)));
    return *clients_.back();
  }

  static Request Small(double gx, double gy, int horizon = 10) {
    return testing::SmallUnicycleRequest(gx, gy, horizon);
  }

  static Request Paper() { return testing::PaperRequest(); }

  std::vector<std::string> ClientArgs(std::vector<std::string> args) const {
    args.insert(args.begin(), TLQR_CLIENT_EXE);
    args.insert(args.end(), {"--domain", std::to_string(domain_)});
    return args;
  }

  // Destroyed in reverse: clients, participant, the server process, then the domain.
  DdsDomain dds_domain_;
  const int domain_ = dds_domain_.id();
  std::unique_ptr<Process> server_;
  std::unique_ptr<dds::Participant> participant_;
  std::vector<std::unique_ptr<client::Client>> clients_;
};

/// Waits until the process's log holds `needle` (a log line the test sequences on); false
/// when `bound` passed first.
inline bool WaitForLog(const Process& p, const std::string& needle, std::chrono::milliseconds bound) {
  const auto give_up = std::chrono::steady_clock::now() + bound;
  while (p.Log().find(needle) == std::string::npos) {
    if (std::chrono::steady_clock::now() >= give_up) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}

inline std::string WriteFile(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
  return path;
}

}  // namespace tlqr::testing
