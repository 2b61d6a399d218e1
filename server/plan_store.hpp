#pragma once
/// @file plan_store.hpp
/// What every server knows of every client's plans (docs/protocol.md: several servers,
/// idle clients), fed by a reader on tlqr/plan (transient-local), so it holds plans that
/// other servers made:
///  - the latest ok revision per client, and which server made it (sticky ownership,
///    takeover);
///  - the replies (revision 0, not busy / internal_error) to the client's last few requests,
///    so that a retry that
///    reaches a new owner is answered by republishing the reply that exists, not solved anew;
///  - when the client was last active, so that idle clients are forgotten;
///  - fencing (dds/reply_fence.hpp): the highest target epoch known per request (from every
///    request sample, whoever it is addressed to, and from the plans): a plan answering a
///    request at a lower epoch is a stale answer of a server the client has left; it is
///    ignored, so it never becomes the client's latest plan, never drives ownership and is
///    never republished. The reply kept for a request is the one at its highest epoch.
/// Bounded: `max_replies` replies per client, and clients idle longer than the idle time are
/// dropped by Sweep(). Thread-safe.

#include <chrono>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "tlqr/protocol/messages.hpp"
#include "tlqr/protocol/reply_fence.hpp"
#include "tlqr/types/limits.hpp"

namespace tlqr::server {

/// A plan for a client id or request id longer than kMaxIdLength: the refusal of a sample no
/// client can have sent twice (docs/protocol.md, Limits). Servers keep nothing of it.
inline bool HasOverlongIds(const dds::PlanMessage& m) {
  return m.client_id.size() > kMaxIdLength || m.request_id.size() > kMaxIdLength;
}

class PlanStore {
 public:
  using Clock = std::chrono::steady_clock;
  explicit PlanStore(std::size_t max_replies = 4) : max_replies_(max_replies) {}

  /// A plan sample seen on the topic (any server's) at `now`; false when it was fenced off
  /// (a stale answer: its request is known at a higher target epoch).
  bool Add(dds::PlanMessage plan, Clock::time_point now);
  /// The same for a plan this server holds already (its own replies: no copy).
  bool Add(std::shared_ptr<const dds::PlanMessage> plan, Clock::time_point now);
  /// A request from `client_id` seen at `now` (keeps the client active).
  void Touch(const std::string& client_id, Clock::time_point now);
  /// A request sample seen at `now` (any target): records its target epoch and target, and
  /// keeps the client active. True when it moved the request to a new epoch.
  bool NoteRequest(const dds::RequestMessage& request, Clock::time_point now);
  /// The latest known address (target epoch, target) of (client, request), if known.
  std::optional<dds::ReplyFence::Address> Address(const std::string& client_id,
                                                  const std::string& request_id) const;
  /// Plan samples fenced off so far.
  std::uint64_t fenced() const;
  /// The reply to (client, request) if one was published, by any server (at the request's
  /// highest target epoch known).
  std::shared_ptr<const dds::PlanMessage> Reply(const std::string& client_id,
                                                const std::string& request_id) const;
  /// The client's latest plan revision (any request), if any.
  std::shared_ptr<const dds::PlanMessage> Latest(const std::string& client_id) const;
  /// The server that made the client's latest plan; empty when none is known.
  std::string LatestServer(const std::string& client_id) const;
  /// Clients whose latest plan was made by a server for which `gone` is true.
  std::vector<std::shared_ptr<const dds::PlanMessage>> Orphans(
      const std::function<bool(const std::string& server_id)>& gone) const;
  /// Forgets clients idle since before `now - idle`; returns their ids.
  std::vector<std::string> Sweep(Clock::time_point now, std::chrono::milliseconds idle);
  /// Clients known (a plan, or only a request noted for fencing).
  std::size_t size() const;
  /// Clients whose latest plan this store holds (ServerStatus::clients): a client known only
  /// from its request, whose plan has not arrived, does not count.
  std::size_t held() const;

 private:
  struct Client {
    std::shared_ptr<const dds::PlanMessage> latest;
    std::deque<std::shared_ptr<const dds::PlanMessage>> replies;  ///< newest last
    Clock::time_point active;
    dds::ReplyFence fence;
  };
  std::size_t max_replies_;
  std::uint64_t fenced_ = 0;
  mutable std::mutex mutex_;
  std::map<std::string, Client> clients_;
};

}  // namespace tlqr::server
