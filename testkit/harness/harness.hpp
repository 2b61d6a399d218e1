#pragma once
// What the DDS reliability tests share: where the server binary and the DDS config are
// (environment set by CMake), the reference request, an independent check of a plan, and a
// spy that records every sample on tlqr/plan whoever it is for.

#include <chrono>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "tlqr/protocol/messages.hpp"
#include "tlqr/dds/participant.hpp"
#include "tlqr/process/child_process.hpp"
#include "tlqr/types/request.hpp"

namespace tlqr::reliability {

/// An environment variable, or `fallback`.
std::string Env(const char* name, const std::string& fallback = "");

/// TLQR_SERVER, TLQR_DDS_CONFIG, TLQR_LOG_DIR (set by tests/reliability/CMakeLists.txt) and
/// TLQR_DOMAIN (set by tlqr_test_domain, which holds that domain of the test pool).
struct TestEnv {
  std::string server = Env("TLQR_SERVER");
  std::string dds_config = Env("TLQR_DDS_CONFIG");
  int domain = std::stoi(Env("TLQR_DOMAIN", "171"));
  std::string log_dir = Env("TLQR_LOG_DIR", "/tmp");

  dds::DomainOptions domain_options() const { return {domain, dds_config}; }
  /// tlqr_server with this domain and config plus `extra` flags.
  std::vector<std::string> ServerArgv(const std::vector<std::string>& extra) const;
};

/// The paper scenario (docs/problem.md): car, K = 20, dt = 0.7, one obstacle.
Request PaperRequest();

/// "" when `m` is a correct ok plan for `r` (dims, start, dynamics re-simulated through the
/// model, bounds), else what is wrong.
std::string CheckPlan(const Request& r, const dds::PlanMessage& m);

/// Every sample on tlqr/plan (no filter), recorded by a background thread.
class PlanSpy {
 public:
  struct Seen {
    std::string client_id, request_id, plan_id;
    int revision = 0;
    Status status = Status::kOk;
    std::string message;
  };
  /// `partitions`: of its reader (none: the default partition only).
  explicit PlanSpy(const dds::Participant& participant, const std::vector<std::string>& partitions = {});
  ~PlanSpy();
  std::vector<Seen> seen() const;
  /// How many samples matched a server's plan writer so far.
  int matched_writers() const;

 private:
  struct Impl;
  Impl* impl_;
};

using Clock = std::chrono::steady_clock;
inline double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

}  // namespace tlqr::reliability
