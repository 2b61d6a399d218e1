#pragma once
/// @file request_cache.hpp
/// Idempotency: what the server knows about each (client id, request id). A retry of a
/// request already answered gets the same reply again (no new solve); a retry while it is
/// being solved is absorbed by the one reply to come; the same id with different content is
/// an invalid request. Bounded: the oldest answered entries are forgotten first.
///
/// A transient refusal (busy, internal_error) is not kept as the answer: a retry after it is
/// served anew. But copies of the request that reach the server before the refusal is
/// written or within the refusal hold-off (`holdoff`) after, at the refused target epoch or
/// lower, were sent before the client could have read it (e.g. resends queued while the
/// server stalled): the refusal answers them too, so that one request id gets one answer
/// (docs/protocol.md, retries).

#include <chrono>
#include <cstdint>
#include <deque>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>

#include "tlqr/protocol/messages.hpp"

namespace tlqr::server {

class RequestCache {
 public:
  enum class Lookup {
    kNew,        ///< first time: the caller handles it (entry now pending)
    kPending,    ///< same request, still being solved: nothing to do
    kAnswered,   ///< same request, answered: `reply` is the reply to send again
    kConflict,   ///< same id, different content
    kRefused,    ///< a copy of a request refused within the hold-off: the refusal answers it
  };
  using Clock = std::chrono::steady_clock;
  static constexpr std::chrono::milliseconds kDefaultHoldoff{250};

  /// `max_entries` answered replies are kept (and about `max_bytes` of plan data).
  RequestCache(std::size_t max_entries, std::size_t max_bytes,
               std::chrono::milliseconds holdoff = kDefaultHoldoff);

  /// `content` identifies the request's content (equal requests, equal bytes): the server
  /// passes RequestDigest() (16 bytes), so an entry stays small whatever the request holds.
  /// `epoch`: the copy's target epoch; `now`: when it was taken (for the refusal hold-off).
  Lookup Begin(const std::string& client_id, const std::string& request_id,
               const std::string& content, std::shared_ptr<const dds::PlanMessage>& reply,
               int epoch = 0, Clock::time_point now = Clock::now());

  /// A transient refusal `plan_id` of a pending request at `epoch`, about to be written: not
  /// kept as the answer, but copies get Lookup::kRefused until the hold-off after
  /// RefusalWritten(). False when the request was already answered (a reply must not go out
  /// twice).
  bool Refuse(const std::string& client_id, const std::string& request_id, int epoch,
              const std::string& plan_id);
  /// Refusal `plan_id` was written (or its write failed) at `now`: the hold-off starts.
  void RefusalWritten(const std::string& client_id, const std::string& request_id,
                      const std::string& plan_id, Clock::time_point now = Clock::now());

  /// Records the reply; false when it was already answered (a reply must not go out twice).
  /// Transient outcomes (busy) are not kept: `keep` false forgets the entry instead.
  bool Finish(const std::string& client_id, const std::string& request_id,
              std::shared_ptr<const dds::PlanMessage> reply, bool keep);

  std::size_t size() const;

 private:
  using Key = std::pair<std::string, std::string>;
  struct Entry {
    std::string content;
    std::shared_ptr<const dds::PlanMessage> reply;  ///< null while pending
    std::size_t bytes = 0;
    std::list<Key>::iterator order;  ///< position in answered_ (valid once answered)
    bool refused = false;            ///< refused (transient) by `refusal` at `refused_epoch`
    std::string refusal;             ///< the refusal's plan_id
    Clock::time_point refused_at = Clock::time_point::max();  ///< written at; max: not yet
    int refused_epoch = 0;
  };
  void Evict();
  void ExpireRefusals(Clock::time_point now);

  std::size_t max_entries_, max_bytes_;
  std::chrono::milliseconds holdoff_;
  std::deque<std::pair<Key, Clock::time_point>> refusals_;  ///< oldest first
  std::size_t bytes_ = 0;
  mutable std::mutex mutex_;
  std::map<Key, Entry> entries_;
  std::list<Key> answered_;  ///< oldest first
};

}  // namespace tlqr::server
