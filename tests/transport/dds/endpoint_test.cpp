// The RAII layer over a real (in-process, loopback) DDS domain: matching, write/take,
// transient-local history for a late reader, per-client topic filters, guard conditions.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <mutex>
#include <cstring>
#include <malloc.h>
#include <sys/resource.h>
#include <thread>

#include "tlqr/dds/mapping.hpp"
#include "tlqr/dds/plan_writers.hpp"
#include "tlqr/dds/topics.hpp"
#include "dds_domain.hpp"
#include "tlqr/process/process.hpp"
#include "rng.hpp"
#include "time_scale.hpp"

namespace tlqr::dds {
namespace {

using namespace std::chrono_literals;

class Endpoint : public ::testing::Test {
 protected:
  // The built-in loopback configuration, on a domain no other test uses (dds_domain.hpp).
  void SetUp() override { unsetenv("CYCLONEDDS_URI"); }
  testing::DdsDomain domain_;  // first: released after the participant is gone
  Participant participant_{DomainOptions{domain_.id(), ""}};
};

TEST_F(Endpoint, UsesTheBuiltInLoopbackConfigWhenNothingIsGiven) {
  EXPECT_EQ(participant_.config_source(), "builtin");
  EXPECT_EQ(ConfigSource({0, "/x.xml"}), "file:/x.xml");
  EXPECT_NE(std::string(kLoopbackConfig).find("<AllowMulticast>false"), std::string::npos);
}

TEST_F(Endpoint, WriterMatchesReaderAndSampleArrives) {
  Topic<tlqr_idl_TrackingReport> topic(participant_);
  Reader<tlqr_idl_TrackingReport> reader(participant_, topic, qos::Tracking());
  Writer<tlqr_idl_TrackingReport> writer(participant_, topic, qos::Tracking());
  ASSERT_TRUE(writer.WaitForReaders(1, 5000ms));
  writer.Write(TrackingSample({"c1", "p", 0, 3, Eigen::Vector3d(1, 2, 3), 0.1}).get());
  WaitSet ws(participant_);
  ws.Attach(reader.read_condition(), 1);
  ASSERT_FALSE(ws.Wait(5s).empty());
  int seen = 0;
  reader.Take([&](const tlqr_idl_TrackingReport& s, const dds_sample_info_t&) {
    const TrackingReport r = ToTrackingReport(s);
    EXPECT_EQ(r.client_id, "c1");
    EXPECT_EQ(r.step, 3);
    ++seen;
  });
  EXPECT_EQ(seen, 1);
}

TEST_F(Endpoint, LateReaderGetsTheLatestPlanPerClientOnly) {
  Topic<tlqr_idl_Plan> topic(participant_);
  Writer<tlqr_idl_Plan> writer(participant_, topic, qos::PlanWriter());
  for (int rev = 0; rev < 3; ++rev) {
    PlanMessage m;
    m.client_id = "late";
    m.plan = Plan::Failure(Status::kBusy, "rev " + std::to_string(rev));
    m.plan.revision = rev;
    writer.Write(PlanSample(m).get());
  }
  Reader<tlqr_idl_Plan> reader(participant_, topic, qos::PlanReader());
  WaitSet ws(participant_);
  ws.Attach(reader.read_condition(), 1);
  ASSERT_FALSE(ws.Wait(5s).empty());
  std::vector<int> revisions;
  reader.Take([&](const tlqr_idl_Plan& s, const dds_sample_info_t&) { revisions.push_back(s.revision); });
  EXPECT_EQ(revisions, std::vector<int>{2});
}

bool OnlyClientB(const void* sample, void*) {
  return std::strcmp(static_cast<const tlqr_idl_Plan*>(sample)->client_id, "b") == 0;
}

TEST_F(Endpoint, TopicFilterDropsOtherClientsPlans) {
  Topic<tlqr_idl_Plan> wtopic(participant_);
  Topic<tlqr_idl_Plan> rtopic(participant_);
  rtopic.SetFilter(&OnlyClientB, nullptr);
  Reader<tlqr_idl_Plan> reader(participant_, rtopic, qos::PlanReader());
  Writer<tlqr_idl_Plan> writer(participant_, wtopic, qos::PlanWriter());
  ASSERT_TRUE(writer.WaitForReaders(1, 5000ms));
  for (const char* id : {"a", "b", "c"}) {
    PlanMessage m;
    m.client_id = id;
    m.plan = Plan::Failure(Status::kBusy, id);
    writer.Write(PlanSample(m).get());
  }
  ASSERT_TRUE(writer.WaitForAcks(5000ms));
  std::vector<std::string> got;
  reader.Take([&](const tlqr_idl_Plan& s, const dds_sample_info_t&) { got.emplace_back(s.client_id); });
  EXPECT_EQ(got, std::vector<std::string>{"b"});
}

TEST(ClientPartition, IsTheClientIdWithWildcardsAndOddBytesEscaped) {
  EXPECT_EQ(ClientPartition("a"), "tlqr/client/a");
  EXPECT_EQ(ClientPartition("a/load-3.x_~"), "tlqr/client/a/load-3.x_~");
  EXPECT_EQ(ClientPartition("*"), "tlqr/client/%2A");
  EXPECT_EQ(ClientPartition("a?[b] c%"), "tlqr/client/a%3F%5Bb%5D%20c%25");
  EXPECT_EQ(PlanReaderPartitions("b"), (std::vector<std::string>{"", "tlqr/client/b"}));
  EXPECT_EQ(PlanReaderPartitions(""), (std::vector<std::string>{"", "tlqr/client/*"}));
}

// Client partitions (docs/protocol.md): each client's plans reach the readers of its
// partition (and the servers' readers of every client partition), not another client's
// reader nor one in the default partition only; without them every reader gets every plan.
TEST_F(Endpoint, PerClientPlanWritersWriteEachClientsPlansInItsPartition) {
  Topic<tlqr_idl_Plan> topic(participant_);
  Reader<tlqr_idl_Plan> reader_a(participant_, topic, qos::PlanReader().Partitions(PlanReaderPartitions("a")));
  Reader<tlqr_idl_Plan> reader_b(participant_, topic, qos::PlanReader().Partitions(PlanReaderPartitions("b")));
  Reader<tlqr_idl_Plan> every(participant_, topic, qos::PlanReader().Partitions(PlanReaderPartitions("")));
  Reader<tlqr_idl_Plan> plain(participant_, topic, qos::PlanReader());
  auto write = [&](PlanWriters& w) {
    for (const char* id : {"a", "b", "a"}) {
      PlanMessage m;
      m.client_id = id;
      m.plan = Plan::Failure(Status::kBusy, id);
      w.Write(PlanSample(m).get());
    }
    ASSERT_TRUE(w.WaitForAcks(5000ms));
  };
  auto clients = [](const Reader<tlqr_idl_Plan>& r) {
    std::string got;
    r.Take([&](const tlqr_idl_Plan& s, const dds_sample_info_t&) { got += s.client_id; });
    std::sort(got.begin(), got.end());  // taken instance by instance
    return got;
  };
  auto settle = [&](const PlanWriters& w, std::size_t n) {
    // Matching is asynchronous: transient-local history reaches a reader that matches late.
    const auto until = std::chrono::steady_clock::now() + 10s;
    while (w.writers() < n && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(10ms);
  };
  {
    PlanWriters partitioned(participant_, topic, qos::PlanWriter(), true, 128);
    write(partitioned);
    settle(partitioned, 3);
    EXPECT_EQ(partitioned.writers(), 3u) << "the default partition's writer and one per client";
    std::this_thread::sleep_for(200ms);
    EXPECT_EQ(clients(reader_a), "aa");
    EXPECT_EQ(clients(reader_b), "b");
    EXPECT_EQ(clients(every), "aab");
    EXPECT_EQ(clients(plain), "") << "a reader in the default partition only gets nothing";
  }
  PlanWriters shared(participant_, topic, qos::PlanWriter(), false, 128);
  ASSERT_TRUE(Writer<tlqr_idl_Plan>(participant_, topic, qos::PlanWriter()).WaitForReaders(4, 5000ms));
  write(shared);
  std::this_thread::sleep_for(200ms);
  EXPECT_EQ(shared.writers(), 1u);
  EXPECT_EQ(clients(reader_a), "aab");
  EXPECT_EQ(clients(plain), "aab");
}

TEST_F(Endpoint, GuardConditionWakesAWaitingThread) {
  GuardCondition guard(participant_);
  WaitSet ws(participant_);
  ws.Attach(guard.get(), 7);
  std::thread t([&] {
    std::this_thread::sleep_for(50ms);
    guard.Trigger();
  });
  const auto start = std::chrono::steady_clock::now();
  const auto woke = ws.Wait(10s);
  t.join();
  ASSERT_EQ(woke.size(), 1u);
  EXPECT_EQ(woke[0], 7);
  EXPECT_LT(std::chrono::steady_clock::now() - start, tlqr::testing::Scaled(5s));
  EXPECT_TRUE(guard.triggered());
}

// Waits (bounded) until pred() holds.
template <class Pred>
bool Eventually(Pred pred, std::chrono::milliseconds timeout = 5000ms) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (!pred()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(1ms);
  }
  return true;
}

TEST_F(Endpoint, DataListenerTakesEverySampleIncludingThoseBeforeItWasSet) {
  Topic<tlqr_idl_TrackingReport> topic(participant_);
  Reader<tlqr_idl_TrackingReport> reader(participant_, topic, qos::Tracking());
  Writer<tlqr_idl_TrackingReport> writer(participant_, topic, qos::Tracking());
  ASSERT_TRUE(writer.WaitForReaders(1, 5000ms));
  writer.Write(TrackingSample({"before", "p", 0, 0, Eigen::Vector3d(1, 2, 3), 0.1}).get());
  std::mutex mutex;
  std::vector<std::string> seen;
  std::atomic<int> calls{0};
  // Give the early sample time to sit in the reader before the listener exists.
  ASSERT_TRUE(Eventually([&] {
    dds_sample_info_t info;
    void* buf[1] = {nullptr};
    const int n = dds_read(reader.get(), buf, &info, 1, 1);
    if (n > 0) dds_return_loan(reader.get(), buf, n);
    return n > 0;
  }));
  reader.OnDataAvailable([&] {
    ++calls;
    reader.Take([&](const tlqr_idl_TrackingReport& s, const dds_sample_info_t&) {
      std::lock_guard lock(mutex);
      seen.emplace_back(s.client_id);
    });
  });
  for (int i = 0; i < 5; ++i) {
    writer.Write(TrackingSample({"c" + std::to_string(i), "p", 0, i, Eigen::Vector3d(1, 2, 3), 0.1}).get());
  }
  ASSERT_TRUE(Eventually([&] {
    std::lock_guard lock(mutex);
    return seen.size() == 6;
  })) << "seen " << seen.size();
  {
    std::lock_guard lock(mutex);
    EXPECT_EQ(seen.front(), "before");
    EXPECT_EQ(seen.back(), "c4");
  }
  reader.StopListening();
  const int after_stop = calls.load();
  writer.Write(TrackingSample({"late", "p", 0, 9, Eigen::Vector3d(1, 2, 3), 0.1}).get());
  WaitSet ws(participant_);
  ws.Attach(reader.read_condition(), 1);
  ASSERT_FALSE(ws.Wait(5s).empty()) << "the sample arrives, for the reader, not the listener";
  EXPECT_EQ(calls.load(), after_stop) << "no callback after StopListening";
  int late = 0;
  reader.Take([&](const tlqr_idl_TrackingReport& s, const dds_sample_info_t&) { late += std::string(s.client_id) == "late"; });
  EXPECT_EQ(late, 1);
}

TEST_F(Endpoint, PeerPlanReaderGetsOtherParticipantsPlansButNotItsOwn) {
  Participant other(DomainOptions{domain_.id(), ""});
  Topic<tlqr_idl_Plan> topic(participant_), other_topic(other);
  Reader<tlqr_idl_Plan> peers(participant_, topic, qos::PeerPlanReader());
  Reader<tlqr_idl_Plan> all(participant_, topic, qos::PlanReader());
  Writer<tlqr_idl_Plan> own(participant_, topic, qos::PlanWriter());
  Writer<tlqr_idl_Plan> theirs(other, other_topic, qos::PlanWriter());
  ASSERT_TRUE(theirs.WaitForReaders(2, 5000ms));
  ASSERT_TRUE(own.WaitForReaders(1, 5000ms));
  EXPECT_EQ(own.MatchedReaders(), 1) << "the peer reader does not match its own participant's writer";
  auto write = [](const Writer<tlqr_idl_Plan>& w, const char* client) {
    PlanMessage m;
    m.client_id = client;
    m.plan = Plan::Failure(Status::kBusy, client);
    w.Write(PlanSample(m).get());
  };
  write(own, "mine");
  write(theirs, "theirs");
  std::vector<std::string> via_all, via_peers;
  ASSERT_TRUE(Eventually([&] {
    all.Take([&](const tlqr_idl_Plan& s, const dds_sample_info_t&) { via_all.emplace_back(s.client_id); });
    return via_all.size() == 2;
  }));
  ASSERT_TRUE(Eventually([&] {
    peers.Take([&](const tlqr_idl_Plan& s, const dds_sample_info_t&) { via_peers.emplace_back(s.client_id); });
    return !via_peers.empty();
  }));
  std::this_thread::sleep_for(100ms);
  peers.Take([&](const tlqr_idl_Plan& s, const dds_sample_info_t&) { via_peers.emplace_back(s.client_id); });
  EXPECT_EQ(via_peers, std::vector<std::string>{"theirs"});
}

TEST_F(Endpoint, FailedCallThrowsErrorNamingTheCall) {
  try {
    Check(dds_create_topic(-5, &tlqr_idl_Plan_desc, "x", nullptr, nullptr), "dds_create_topic");
    FAIL() << "expected Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("dds_create_topic"), std::string::npos);
    EXPECT_LT(e.code(), 0);
  }
}

// The plan writer holds a plan only until it is acknowledged (and the latest per client id for
// late joiners, qos.hpp): writing one K=1000 plan per millisecond for one client, its heap
// stays flat. The reader is another process (with a reader in the same process Cyclone keeps
// no history). The keep-last-256 writer of before held all 100 plans here (+9 MB, 22 page
// faults per write: every write serialized into fresh memory).
TEST_F(Endpoint, PlanWriterReleasesPlansAsTheyAreAcknowledged) {
  testing::Rng rng(1);
  Topic<tlqr_idl_Plan> topic(participant_);
  Writer<tlqr_idl_Plan> writer(participant_, topic, qos::PlanWriter());
  const int total = 110;
  testing::Process reader({TLQR_PLAN_READER_CHILD, std::to_string(domain_.id()), std::to_string(total)},
                          ::testing::TempDir() + "plan_reader_child.log");
  ASSERT_TRUE(writer.WaitForReaders(1, 10000ms));
  PlanMessage m;
  m.client_id = "one-client";
  m.plan.nominal.states = rng.Matrix(3, 1001);
  m.plan.nominal.controls = rng.Matrix(2, 1000);
  m.plan.gains.assign(1000, rng.Matrix(2, 3));
  const std::size_t plan_bytes = (3 * 1001 + 2 * 1000 + 6 * 1000) * sizeof(double);
  int written = 0;
  auto write = [&](int n) {
    for (int i = 0; i < n; ++i) {
      m.request_id = "r" + std::to_string(written++);
      writer.Write(PlanSample(m).get());
      std::this_thread::sleep_for(1ms);
    }
  };
  auto heap = [] {
    const struct mallinfo2 i = mallinfo2();
    return i.uordblks + i.hblkhd;  // in use in every arena: heap chunks and mmapped ones
  };
  auto faults = [] {
    rusage u{};
    getrusage(RUSAGE_THREAD, &u);
    return u.ru_minflt;
  };
  write(10);
  const std::size_t before = heap();
  const long f0 = faults();
  write(total - 10);
  const std::size_t after = heap();
  const double faults_per_write = (faults() - f0) / double(total - 10);
  EXPECT_EQ(reader.Wait(10000ms), 0) << "the reader got every plan";
  EXPECT_LT(after, before + 10 * plan_bytes)
      << "heap grew by " << (after - before) / plan_bytes << " plans' worth over 100 plans; "
      << faults_per_write << " page faults per write";
}

}  // namespace
}  // namespace tlqr::dds
