// The client library's own rules (client/client.hpp), against a fake server in this process:
// resend interval capped at about a second, reply bookkeeping bounded (oldest forgotten
// first), and tlqr_client's --discovery-timeout-ms. DDS domain 224, loopback.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <atomic>
#include <cstdio>
#include <map>
#include <mutex>
#include <thread>

#include "client.hpp"
#include "dds/mapping.hpp"
#include "dds/topics.hpp"
#include "scenarios.hpp"

namespace tlqr::client {
namespace {

using namespace std::chrono_literals;
constexpr int kDomain = 224;

/// Answers a request only when its `answer_on`-th copy arrives; records when copies came.
class FakeServer {
 public:
  FakeServer(const dds::Participant& p, int answer_on)
      : answer_on_(answer_on), request_topic_(p), plan_topic_(p),
        requests_(p, request_topic_, dds::qos::RequestReader()),
        plans_(p, plan_topic_, dds::qos::PlanWriter()), stop_(p) {
    thread_ = std::thread([this, &p] {
      dds::WaitSet ws(p);
      ws.Attach(requests_.read_condition(), 1);
      ws.Attach(stop_.get(), 2);
      while (!stop_.triggered()) {
        ws.Wait(std::chrono::milliseconds(200));
        requests_.Take([this](const tlqr_idl_PlanRequest& s, const dds_sample_info_t&) {
          const dds::RequestMessage m = dds::ToRequestMessage(s);
          std::lock_guard lock(mutex_);
          auto& times = copies_[m.request_id];
          times.push_back(Clock::now());
          if (static_cast<int>(times.size()) == answer_on_) {
            dds::PlanMessage reply;
            reply.client_id = m.client_id;
            reply.request_id = m.request_id;
            reply.plan = Plan::Failure(Status::kBusy, "fake: answered copy " + std::to_string(answer_on_));
            plans_.Write(dds::PlanSample(reply).get());
          }
        });
      }
    });
  }
  ~FakeServer() {
    stop_.Trigger();
    thread_.join();
  }
  std::vector<Clock::time_point> Copies(const std::string& id) {
    std::lock_guard lock(mutex_);
    return copies_[id];
  }

 private:
  int answer_on_;
  dds::Topic<tlqr_idl_PlanRequest> request_topic_;
  dds::Topic<tlqr_idl_Plan> plan_topic_;
  dds::Reader<tlqr_idl_PlanRequest> requests_;
  dds::Writer<tlqr_idl_Plan> plans_;
  dds::GuardCondition stop_;
  std::mutex mutex_;
  std::map<std::string, std::vector<Clock::time_point>> copies_;
  std::thread thread_;
};

TEST(Client, ResendsAreAtMostAboutASecondApartWhateverTheTimeout) {
  dds::Participant p({kDomain, ""});
  FakeServer server(p, 3);  // a request and its first resend are "lost"
  Client c(p);
  ASSERT_TRUE(c.WaitForServer(10s));
  RequestOptions o;
  o.request_id = "resend-1";
  o.timeout = 60s;  // the old schedule: a resend every timeout / (retries + 1) = 20 s
  o.retries = 2;
  const auto t0 = Clock::now();
  const dds::PlanMessage m = c.RequestPlan(testing::PaperRequest(), o);
  EXPECT_EQ(m.plan.status, Status::kBusy) << m.plan.message;
  EXPECT_EQ(m.plan.message, "fake: answered copy 3");
  const auto copies = server.Copies("resend-1");
  ASSERT_GE(copies.size(), 3u);
  EXPECT_GE(copies[1] - copies[0], 150ms) << "not a resend storm";
  for (size_t i = 1; i < 3; ++i) EXPECT_LT(copies[i] - copies[i - 1], 3s) << "resend " << i;
  EXPECT_LT(Clock::now() - t0, 20s);
}

TEST(Client, ReplyBookkeepingIsBoundedAndForgetsTheOldestFirst) {
  dds::Participant p({kDomain, ""});
  Client c(p);
  dds::Topic<tlqr_idl_Plan> topic(p);
  dds::Writer<tlqr_idl_Plan> writer(p, topic, dds::qos::PlanWriter());
  ASSERT_TRUE(writer.WaitForReaders(1, 10s));
  // Ids in descending order, so that key order and arrival order disagree.
  const int n = 4096 + 200;
  auto id = [](int i) { return "r-" + std::to_string(100000 - i); };
  for (int i = 0; i < n; ++i) {
    dds::PlanMessage m;
    m.client_id = c.id();
    m.request_id = id(i);
    m.plan = Plan::Failure(Status::kBusy, "bookkeeping");
    writer.Write(dds::PlanSample(m).get());
    if (i % 100 == 99) {
      ASSERT_TRUE(writer.WaitForAcks(10s));
    }
  }
  ASSERT_TRUE(c.WaitReplyCount(id(n - 1), 1, Clock::now() + 30s));
  for (int i = 0; i < 200; ++i) EXPECT_EQ(c.ReplyCount(id(i)), 0) << "oldest " << id(i) << " kept";
  for (int i = n - 200; i < n; ++i) {
    EXPECT_EQ(c.ReplyCount(id(i)), 1) << "recent " << id(i) << " forgotten";
    EXPECT_TRUE(c.WaitReply(id(i), Clock::now()).has_value()) << id(i);
  }
}

TEST(Client, RequestPlanForgetsItsReplyOnceReturned) {
  dds::Participant p({kDomain, ""});
  FakeServer server(p, 1);
  Client c(p);
  ASSERT_TRUE(c.WaitForServer(10s));
  RequestOptions o;
  o.request_id = "forget-1";
  EXPECT_EQ(c.RequestPlan(testing::PaperRequest(), o).plan.status, Status::kBusy);
  EXPECT_EQ(c.ReplyCount("forget-1"), 0) << "answered entries are not kept";
}

TEST(TlqrClient, DiscoveryTimeoutFailsWithAClearMessageAndExitCode) {
  const std::string req = ::testing::TempDir() + "/tlqr-discovery-req.json";
  {
    FILE* f = std::fopen(req.c_str(), "w");
    ASSERT_TRUE(f);
    std::fputs(R"({"model": "car", "start": [-1.5, 0.5, 0], "goal": [-0.5, 1, 0], "horizon": 20})", f);
    std::fclose(f);
  }
  // No server on this domain: the command must give up after the discovery timeout, not the
  // request timeout.
  const std::string cmd = std::string(TLQR_CLIENT_EXE) + " plan " + req + " --domain " +
                          std::to_string(kDomain + 1) +
                          " --timeout-ms 60000 --discovery-timeout-ms 300 -o /dev/null 2>&1";
  const auto t0 = Clock::now();
  FILE* out = popen(cmd.c_str(), "r");
  ASSERT_TRUE(out);
  std::string text;
  char buf[512];
  while (std::fgets(buf, sizeof buf, out)) text += buf;
  const int status = pclose(out);
  ASSERT_TRUE(WIFEXITED(status)) << text;
  EXPECT_EQ(WEXITSTATUS(status), ExitCode(Status::kTimeout)) << text;
  EXPECT_NE(text.find("no tlqr_server found in DDS domain"), std::string::npos) << text;
  EXPECT_NE(text.find("within 300 ms"), std::string::npos) << text;
  EXPECT_LT(Clock::now() - t0, 30s) << "gave up only at the request timeout";
}

}  // namespace
}  // namespace tlqr::client
