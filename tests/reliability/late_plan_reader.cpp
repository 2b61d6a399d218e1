// late_plan_reader: replies written before the server's plan writer matched the client's plan
// reader were lost. Discovery runs each way on its own: the server can read a client's
// requests before its plan writer has matched that client's plan reader, and a
// transient-local writer gives a reader it matches later only the latest plan per client.
// That is what lost the first replies in reliability.burst_loss under packet loss (the
// server logged them written, the client never got them). Here it is made certain: a
// participant writes kRequests requests, waits until the server has solved them all, and
// only then creates its plan reader. The server must hold the replies until its writer has
// matched that reader (server: Publish), so every one arrives.
//
// Environment: TLQR_SERVER, TLQR_DDS_CONFIG, TLQR_LOG_DIR (tests/reliability/CMakeLists.txt),
// TLQR_DOMAIN (tlqr_test_domain). Exit 0 when every reply arrived, 1 otherwise.
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <thread>

#include "tlqr/dds/mapping.hpp"
#include "tlqr/dds/participant.hpp"
#include "tlqr/dds/qos.hpp"
#include "tlqr/dds/topics.hpp"
#include "tlqr/scenarios/scenarios.hpp"
#include "tlqr/harness/harness.hpp"
#include "tlqr/process/child_process.hpp"
#include "time_scale.hpp"

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

int main() {
  constexpr int kRequests = 8;
  const tlqr::reliability::TestEnv env;
  tlqr::reliability::ChildProcess server(env.ServerArgv({"--workers", "1", "--log-level", "debug"}),
                                         env.log_dir + "/late_plan_reader-server.log");
  tlqr::dds::Participant participant(env.domain_options());
  tlqr::dds::Topic<tlqr_idl_PlanRequest> request_topic(participant);
  tlqr::dds::Topic<tlqr_idl_ServerStatus> status_topic(participant);
  tlqr::dds::Writer<tlqr_idl_PlanRequest> requests(participant, request_topic, tlqr::dds::qos::RequestWriter());
  tlqr::dds::Reader<tlqr_idl_ServerStatus> status(participant, status_topic, tlqr::dds::qos::ServerStatusReader());
  const auto bound = tlqr::testing::Scaled(std::chrono::milliseconds(30000));
  if (!requests.WaitForReaders(1, bound)) {
    std::printf("FAIL: no server's request reader within %lld ms\n", static_cast<long long>(bound.count()));
    return 1;
  }
  // The server's status counts the requests it took: sequence on that (a first write can be
  // lost while the server's reader has not matched this writer yet: written again until
  // counted, under the same ids).
  const std::string client = "late-reader-" + std::to_string(::getpid());
  auto written_until_counted = [&] {
    const auto give_up = Clock::now() + bound;
    while (Clock::now() < give_up) {
      for (int i = 0; i < kRequests; ++i) {
        tlqr::dds::RequestMessage m{client, "r-" + std::to_string(i),
                                    tlqr::testing::SmallUnicycleRequest(1.0 + 0.1 * i, 0.5), ""};
        requests.Write(tlqr::dds::RequestSample(m).get());
      }
      for (auto stop = Clock::now() + 500ms; Clock::now() < stop;) {
        std::uint64_t taken = 0;
        status.Take([&](const tlqr_idl_ServerStatus& s, const dds_sample_info_t&) {
          taken = std::max<std::uint64_t>(taken, tlqr::dds::ToServerStatus(s).requests_total);
        });
        if (taken >= static_cast<std::uint64_t>(kRequests)) return true;
        std::this_thread::sleep_for(20ms);
      }
    }
    return false;
  };
  if (!written_until_counted()) {
    std::printf("FAIL: the server's status never counted %d requests\n", kRequests);
    return 1;
  }
  // Every request solved (the server's debug log says so, before it writes the reply), and
  // only then a plan reader: the replies must still all come.
  const std::string log_path = env.log_dir + "/late_plan_reader-server.log";
  auto all_solved = [&] {
    std::ifstream in(log_path);
    const std::string log((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    for (int i = 0; i < kRequests; ++i) {
      if (log.find("solved " + client + "/r-" + std::to_string(i) + ":") == std::string::npos) return false;
    }
    return true;
  };
  for (const auto stop = Clock::now() + bound; !all_solved();) {
    if (Clock::now() >= stop) {
      std::printf("FAIL: the server's log (%s) does not show the %d requests solved\n", log_path.c_str(), kRequests);
      return 1;
    }
    std::this_thread::sleep_for(20ms);
  }
  tlqr::dds::Topic<tlqr_idl_Plan> plan_topic(participant);
  tlqr::dds::Reader<tlqr_idl_Plan> plans(participant, plan_topic, tlqr::dds::qos::PlanReader());
  std::set<std::string> answered;
  const auto give_up = Clock::now() + bound;
  while (answered.size() < kRequests && Clock::now() < give_up) {
    plans.Take([&](const tlqr_idl_Plan& s, const dds_sample_info_t&) {
      const auto m = tlqr::dds::ToPlanMessage(s);
      if (m.client_id == client) answered.insert(m.request_id);
    });
    std::this_thread::sleep_for(20ms);
  }
  server.Stop(SIGTERM, 5000ms);
  std::printf("%s: %zu of %d replies reached a plan reader created after the server solved the requests\n",
              answered.size() == kRequests ? "ok" : "FAIL", answered.size(), kRequests);
  return answered.size() == kRequests ? 0 : 1;
}
