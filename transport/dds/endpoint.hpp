#pragma once
/// @file endpoint.hpp
/// Typed topics, writers and readers over the IDL samples of tlqr.idl.
/// TopicTraits<T> (topics.hpp) gives each sample type its topic name and descriptor.

#include <array>
#include <chrono>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>
#include <thread>
#include <vector>

#include "tlqr/dds/error.hpp"
#include "tlqr/dds/participant.hpp"
#include "tlqr/dds/qos.hpp"
#include "tlqr/dds/waitset.hpp"

namespace tlqr::dds {

template <class T>
struct TopicTraits;  // static const char* name(); static const dds_topic_descriptor_t* descriptor();

/// A participant's GUID prefix (participant_key) as 32 hex digits.
inline std::string ParticipantHex(const dds_guid_t& key) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string hex(32, '0');
  for (int i = 0; i < 16; ++i) {
    hex[2 * i] = kDigits[key.v[i] >> 4];
    hex[2 * i + 1] = kDigits[key.v[i] & 15];
  }
  return hex;
}

/// Waits until `count()` >= n (publication / subscription matched), polling from 1 ms
/// doubling to 20 ms. It never calls dds_set_status_mask: in Cyclone 0.10.2 that call holds
/// the entity's lock while it waits for a listener callback in progress, and a data-available
/// callback that takes (dds_take, dds_return_loan) needs that lock, so a wait for matches
/// on a reader with a listener could hang for good (docs/protocol.md, "Pitfalls").
template <class CountFn>
bool WaitForCount(int n, std::chrono::milliseconds timeout, CountFn count) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  auto pause = std::chrono::milliseconds(1);
  while (count() < n) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline) return false;
    std::this_thread::sleep_for(std::min<std::chrono::steady_clock::duration>(pause, deadline - now));
    pause = std::min(pause * 2, std::chrono::milliseconds(20));
  }
  return true;
}

/// A data-available callback on a reader, run by Cyclone's own thread that delivers the
/// data (no hand-off to a thread of ours: one wake-up less per sample on the hot path).
/// The callback must not block and must not throw. Removing it (destructor) waits for a
/// callback in progress, so what the callback uses may be destroyed afterwards.
class DataListener {
 public:
  DataListener() = default;
  DataListener(dds_entity_t reader, std::function<void()> fn);
  ~DataListener() { reset(); }
  DataListener(DataListener&& other) noexcept
      : reader_(std::exchange(other.reader_, 0)), fn_(std::move(other.fn_)) {}
  DataListener& operator=(DataListener&& other) noexcept {
    if (this != &other) {
      reset();
      reader_ = std::exchange(other.reader_, 0);
      fn_ = std::move(other.fn_);
    }
    return *this;
  }
  DataListener(const DataListener&) = delete;
  DataListener& operator=(const DataListener&) = delete;
  void reset();

 private:
  dds_entity_t reader_ = 0;
  std::unique_ptr<std::function<void()>> fn_;  // heap: its address is the listener's argument
};

template <class T>
class Topic {
 public:
  explicit Topic(const Participant& participant) : Topic(participant, TopicTraits<T>::name()) {}
  /// The same type on another topic name (benchmarks, tests).
  Topic(const Participant& participant, const char* name)
      : topic_(Check(dds_create_topic(participant.get(), TopicTraits<T>::descriptor(), name,
                                      nullptr, nullptr),
                     "dds_create_topic")) {}

  /// Only samples for which fn(sample, arg) is true reach readers made from this topic.
  /// `arg` must outlive the topic.
  void SetFilter(bool (*fn)(const void* sample, void* arg), void* arg) {
    dds_topic_filter filter{};
    filter.mode = DDS_TOPIC_FILTER_SAMPLE_ARG;
    filter.f.sample_arg = fn;
    filter.arg = arg;
    Check(dds_set_topic_filter_extended(topic_.get(), &filter), "dds_set_topic_filter_extended");
  }
  dds_entity_t get() const { return topic_.get(); }

 private:
  Entity topic_;
};

template <class T>
class Writer {
 public:
  Writer(const Participant& participant, const Topic<T>& topic, const Qos& qos)
      : writer_(Check(dds_create_writer(participant.get(), topic.get(), qos.get(), nullptr),
                      "dds_create_writer")) {}

  void Write(const T& sample) const { Check(dds_write(writer_.get(), &sample), "dds_write"); }
  /// Tells readers this instance (key) is gone; its history is dropped.
  void Unregister(const T& sample) const {
    Check(dds_unregister_instance(writer_.get(), &sample), "dds_unregister_instance");
  }
  int MatchedReaders() const {
    dds_publication_matched_status_t s{};
    Check(dds_get_publication_matched_status(writer_.get(), &s), "dds_get_publication_matched_status");
    return static_cast<int>(s.current_count);
  }
  /// The participants (ParticipantHex) of the readers this writer has matched. A reader's
  /// own match of this writer says nothing about this side: until this writer has matched
  /// a reader, what it writes does not go to that reader.
  std::vector<std::string> MatchedReaderParticipants() const {
    std::vector<dds_instance_handle_t> handles(static_cast<std::size_t>(MatchedReaders()) + 16);
    const dds_return_t n = dds_get_matched_subscriptions(writer_.get(), handles.data(), handles.size());
    std::vector<std::string> out;
    for (dds_return_t i = 0; i < n && static_cast<std::size_t>(i) < handles.size(); ++i) {
      dds_builtintopic_endpoint_t* e = dds_get_matched_subscription_data(writer_.get(), handles[i]);
      if (e == nullptr) continue;  // gone meanwhile
      out.push_back(ParticipantHex(e->participant_key));
      dds_builtintopic_free_endpoint(e);
    }
    return out;
  }
  /// Blocks until n readers match or the timeout passes; false on timeout.
  bool WaitForReaders(int n, std::chrono::milliseconds timeout) const {
    return WaitForCount(n, timeout, [this] { return MatchedReaders(); });
  }
  /// Blocks until every matched reader acknowledged everything written; false on timeout.
  bool WaitForAcks(std::chrono::milliseconds timeout) const {
    const dds_return_t rc = dds_wait_for_acks(writer_.get(), DDS_MSECS(timeout.count()));
    if (rc == DDS_RETCODE_TIMEOUT) return false;
    Check(rc, "dds_wait_for_acks");
    return true;
  }
  dds_entity_t get() const { return writer_.get(); }

 private:
  Entity writer_;
};

template <class T>
class Reader {
 public:
  Reader(const Participant& participant, const Topic<T>& topic, const Qos& qos)
      : reader_(Check(dds_create_reader(participant.get(), topic.get(), qos.get(), nullptr),
                      "dds_create_reader")),
        read_condition_(Check(dds_create_readcondition(reader_.get(), DDS_ANY_STATE),
                              "dds_create_readcondition")) {}

  /// Takes every available sample (loaned, no copy) and calls fn(sample, info) for each one
  /// with data; returns how many it passed on. The loan is returned even if fn throws.
  template <class Fn>
  int Take(Fn&& fn) const {
    return TakeSamples(fn, /*with_states=*/false);
  }

  /// The DDS participant (GUID as 32 hex digits) of the matched writer that wrote a sample
  /// (`info.publication_handle`); empty when that writer is no longer known. With DDS
  /// Security the GUID is bound to the participant's authenticated identity.
  /// Remembered per handle (handles are never reused in a process): looking it up in
  /// Cyclone copies the writer's whole discovery data, a cost per request and per tracking
  /// report that grew with the fleet (docs/benchmarks.md "Fleet"). Thread-safe.
  std::string WriterParticipant(dds_instance_handle_t publication_handle) const {
    std::lock_guard lock(participants_->mutex);
    auto& known = participants_->by_handle;
    if (auto it = known.find(publication_handle); it != known.end()) return it->second;
    dds_builtintopic_endpoint_t* e = dds_get_matched_publication_data(reader_.get(), publication_handle);
    if (e == nullptr) return {};
    std::string hex = ParticipantHex(e->participant_key);
    dds_builtintopic_free_endpoint(e);
    if (known.size() >= kMaxKnownWriters) known.clear();  // bounded: writers come and go
    known.emplace(publication_handle, hex);
    return hex;
  }

  /// Like Take(), but also passes the samples without data that announce an instance state
  /// change (disposed, no writers); only their key fields are valid.
  template <class Fn>
  int TakeWithStates(Fn&& fn) const {
    return TakeSamples(fn, /*with_states=*/true);
  }

  /// Triggers while the reader holds samples; attach it to a WaitSet.
  dds_entity_t read_condition() const { return read_condition_.get(); }
  dds_entity_t get() const { return reader_.get(); }

  /// Calls fn() on Cyclone's delivering thread whenever data arrives (fn takes it, with
  /// Take()); instead of a WaitSet on read_condition(). Samples that arrived before are
  /// handed over at once. Replaces a previous callback; stays until the reader goes.
  void OnDataAvailable(std::function<void()> fn) {
    listener_ = DataListener(reader_.get(), std::move(fn));
  }
  /// Removes the callback; waits for one in progress.
  void StopListening() { listener_.reset(); }

  int MatchedWriters() const {
    dds_subscription_matched_status_t s{};
    Check(dds_get_subscription_matched_status(reader_.get(), &s), "dds_get_subscription_matched_status");
    return static_cast<int>(s.current_count);
  }
  bool WaitForWriters(int n, std::chrono::milliseconds timeout) const {
    return WaitForCount(n, timeout, [this] { return MatchedWriters(); });
  }

 private:
  static constexpr size_t kBatch = 32;
  struct Loan {
    dds_entity_t reader;
    void** samples;
    dds_return_t n;
    ~Loan() { dds_return_loan(reader, samples, n); }
  };
  template <class Fn>
  int TakeSamples(Fn& fn, bool with_states) const {
    int passed = 0;
    for (;;) {
      std::array<void*, kBatch> samples{};
      std::array<dds_sample_info_t, kBatch> infos{};
      const dds_return_t n =
          Check(dds_take(reader_.get(), samples.data(), infos.data(), kBatch, kBatch), "dds_take");
      if (n == 0) return passed;
      Loan loan{reader_.get(), samples.data(), n};
      for (dds_return_t i = 0; i < n; ++i) {
        if (!with_states && !infos[i].valid_data) continue;
        fn(*static_cast<const T*>(samples[i]), infos[i]);
        ++passed;
      }
    }
  }
  Entity reader_;
  Entity read_condition_;
  static constexpr std::size_t kMaxKnownWriters = 65536;
  struct KnownWriters {
    std::mutex mutex;
    std::unordered_map<dds_instance_handle_t, std::string> by_handle;
  };
  std::unique_ptr<KnownWriters> participants_ = std::make_unique<KnownWriters>();  // WriterParticipant()
  DataListener listener_;  // last: removed before the reader is deleted
};

}  // namespace tlqr::dds
