#pragma once
/// @file plan_store.hpp
/// What every server knows of every client's plans (issue 8, issue 3 items i and ii), fed by
/// a reader on tlqr/plan (transient-local), so it holds plans that other servers made:
///  - the latest ok revision per client, and which server made it (sticky ownership,
///    takeover);
///  - the replies (revision 0, not busy / internal_error) to the client's last few requests,
///    so that a retry that
///    reaches a new owner is answered by republishing the reply that exists, not solved anew;
///  - when the client was last active, so that idle clients are forgotten.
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

#include "dds/messages.hpp"

namespace tlqr::server {

class PlanStore {
 public:
  using Clock = std::chrono::steady_clock;
  explicit PlanStore(std::size_t max_replies = 4) : max_replies_(max_replies) {}

  /// A plan sample seen on the topic (any server's) at `now`.
  void Add(dds::PlanMessage plan, Clock::time_point now);
  /// The same for a plan this server holds already (its own replies: no copy).
  void Add(std::shared_ptr<const dds::PlanMessage> plan, Clock::time_point now);
  /// A request from `client_id` seen at `now` (keeps the client active).
  void Touch(const std::string& client_id, Clock::time_point now);
  /// The reply to (client, request) if one was published, by any server.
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
  std::size_t size() const;

 private:
  struct Client {
    std::shared_ptr<const dds::PlanMessage> latest;
    std::deque<std::shared_ptr<const dds::PlanMessage>> replies;  ///< newest last
    Clock::time_point active;
  };
  std::size_t max_replies_;
  mutable std::mutex mutex_;
  std::map<std::string, Client> clients_;
};

}  // namespace tlqr::server
