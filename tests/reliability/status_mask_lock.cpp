// status_mask_lock: Cyclone DDS 0.10.2 hangs when dds_set_status_mask is called on a reader
// while that reader's data-available listener runs and takes samples. dds_set_status_mask
// holds the reader's entity lock while it waits for callbacks in progress to end; the
// callback's dds_take / dds_return_loan (loaned samples) need that same lock. Neither returns.
// Our DDS layer used to call dds_set_status_mask in every wait for matches (the client's
// WaitForServer on its plan reader, whose listener takes the plans); it now polls the
// matched counts instead (tlqr/dds/endpoint.hpp; docs/protocol.md, "Pitfalls").
//
//   status_mask_lock --raw    Cyclone alone: exit 1 "hung" when the hang reproduces (0.10.2)
//   status_mask_lock          the DDS layer's Reader::WaitForWriters in the same place: exit 0
//
// Domain: TLQR_DOMAIN (tlqr_test_domain sets it), built-in loopback configuration. A
// watchdog ends the process after 20 s whatever happens (a hung thread cannot be joined).
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <thread>

#include <unistd.h>

#include "tlqr/dds/participant.hpp"
#include "tlqr/dds/qos.hpp"
#include "tlqr/dds/topics.hpp"

using namespace std::chrono_literals;

int main(int argc, char** argv) {
  const bool raw = argc > 1 && std::strcmp(argv[1], "--raw") == 0;
  const char* domain_env = std::getenv("TLQR_DOMAIN");
  if (domain_env == nullptr) {
    std::fprintf(stderr, "status_mask_lock: set TLQR_DOMAIN (run it under tlqr_test_domain)\n");
    return 2;
  }
  std::thread([] {
    std::this_thread::sleep_for(20s);
    std::printf("hung: the wait for matches did not return within 20 s while the listener "
                "was taking samples\n");
    std::fflush(stdout);
    _exit(1);
  }).detach();

  tlqr::dds::Participant participant(tlqr::dds::DomainOptions{std::atoi(domain_env), ""});
  tlqr::dds::Topic<tlqr_idl_ReplanEvent> topic(participant, "tlqr_test/status_mask_lock");
  tlqr::dds::Writer<tlqr_idl_ReplanEvent> writer(participant, topic, tlqr::dds::qos::ReplanEvent());
  tlqr::dds::Reader<tlqr_idl_ReplanEvent> reader(participant, topic, tlqr::dds::qos::ReplanEvent());
  std::atomic<int> in_callback{0}, taken{0};
  // Off the main thread (not the call OnDataAvailable makes at once on this one), the
  // callback holds on for a moment before it takes, as a slow delivery thread would.
  const auto main_thread = std::this_thread::get_id();
  reader.OnDataAvailable([&] {
    if (std::this_thread::get_id() != main_thread && in_callback.exchange(1) == 0) {
      std::this_thread::sleep_for(500ms);
    }
    taken += reader.Take([](const tlqr_idl_ReplanEvent&, const dds_sample_info_t&) {});
  });
  if (!writer.WaitForReaders(1, 10s)) {
    std::printf("no match within 10 s\n");
    return 3;
  }
  tlqr_idl_ReplanEvent e{};
  e.client_id = const_cast<char*>("c");
  e.plan_id = const_cast<char*>("p");
  e.reason = const_cast<char*>("");
  e.message = const_cast<char*>("");
  // Written from another thread: a local reader's callback runs on the writing thread (from
  // another process it would run on Cyclone's delivery thread: the same for the locks).
  std::thread([&] { writer.Write(e); }).detach();
  while (in_callback == 0) std::this_thread::sleep_for(1ms);  // the callback is running now
  const auto t0 = std::chrono::steady_clock::now();
  if (raw) {
    // What the DDS layer did before: restrict the reader's mask to the status waited for.
    if (dds_set_status_mask(reader.get(), DDS_SUBSCRIPTION_MATCHED_STATUS) != DDS_RETCODE_OK) return 4;
  } else if (!reader.WaitForWriters(1, 10s)) {
    std::printf("the writer did not match\n");
    return 3;
  }
  while (taken == 0) std::this_thread::sleep_for(1ms);
  std::printf("ok: the wait for matches returned after %.0f ms and the listener took its sample\n",
              std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  std::fflush(stdout);
  _exit(0);  // skip the destructors: nothing to clean beyond what the kernel does
}
