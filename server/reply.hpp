#pragma once
/// @file reply.hpp
/// The reply part of the server: where a reply goes (a ReplySink, chosen by the front door
/// that took the request and carried with its job), replies kept for a later write
/// (DeferredReplies), and the one place that turns a plan into the reply to a request
/// (Replier). No DDS here: the DDS writer is one sink among others (server.cpp).

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "request_cache.hpp"
#include "tlqr/protocol/messages.hpp"

namespace tlqr::server {

/// Where the replies of a job go. Send() is called once per reply, from the thread that
/// made it (intake, a solver thread, the main loop); `what` names it for the log ("reply",
/// "republish").
class ReplySink {
 public:
  virtual ~ReplySink() = default;
  virtual void Send(std::shared_ptr<const dds::PlanMessage> reply, const char* what) = 0;
};

/// A sink made of a function (tests, a front door's own writer).
class FunctionSink : public ReplySink {
 public:
  using Fn = std::function<void(std::shared_ptr<const dds::PlanMessage>, const char*)>;
  explicit FunctionSink(Fn fn) : fn_(std::move(fn)) {}
  void Send(std::shared_ptr<const dds::PlanMessage> reply, const char* what) override {
    fn_(std::move(reply), what);
  }

 private:
  Fn fn_;
};

/// The two sinks of a job: answers given while the request is taken in (a refusal, a
/// repeated reply), which must not block the intake, and the solved reply, written by the
/// solver thread that made it. A front door that may write at once gives the same sink twice.
struct ReplyTo {
  std::shared_ptr<ReplySink> now;
  std::shared_ptr<ReplySink> solved;

  /// Both from one sink.
  static ReplyTo Same(std::shared_ptr<ReplySink> sink) { return {sink, sink}; }
};

/// Replies kept, in order, for a thread that may write them (the DDS front: a plan write
/// can wait for acknowledgements that the thread taking requests in would have to process).
/// Send() queues and calls `wake` (e.g. triggers a guard condition of the main loop);
/// Flush() hands every queued reply to `to`, oldest first.
class DeferredReplies : public ReplySink {
 public:
  explicit DeferredReplies(std::function<void()> wake) : wake_(std::move(wake)) {}
  void Send(std::shared_ptr<const dds::PlanMessage> reply, const char* what) override;
  /// Errors of `to` are logged, and the next reply is still handed on.
  void Flush(ReplySink& to);
  std::size_t pending() const;

 private:
  std::function<void()> wake_;
  mutable std::mutex mutex_;
  std::vector<std::pair<std::shared_ptr<const dds::PlanMessage>, const char*>> queue_;
};

/// How a reply touches the idempotency cache.
enum class Keep {
  kCache,   ///< the answer to this request: a retry gets it again
  kForget,  ///< transient (busy, internal error): a retry is handled anew
  kBypass,  ///< not about the cached request (an id reused with other content)
};

/// A request answered without a solve: the status, its message and how the cache keeps it.
struct Refusal {
  Status status;
  std::string message;
  Keep keep = Keep::kCache;
};

/// Turns a plan into the reply to a request: the plan id, the correlation fields, the cache
/// entry, the monitor's follow-up, then the sink. Thread-safe.
class Replier {
 public:
  struct Options {
    std::string server_id;
    double default_threshold = 0;  ///< replan_threshold of a request that gives none
    std::function<std::uint64_t()> solves = [] { return std::uint64_t{0}; };  ///< solves_total
    /// Called with every reply before it is sent (the in-process monitor follows it).
    std::function<void(const std::shared_ptr<const dds::PlanMessage>&)> follow = {};
  };
  Replier(Options options, RequestCache& cache) : options_(std::move(options)), cache_(cache) {}

  /// `echo`: the reply carries the request (for replanning: only requests that passed
  /// validation and were solved, so a reply's size stays bounded whatever a request holds).
  /// `epoch`: the target epoch it is published at (-1: the request's). `note`: added to the
  /// message (a request answered for an unknown target). A second reply to a request whose
  /// first is in the cache is not sent.
  void Reply(const dds::RequestMessage& m, Plan plan, Keep keep, ReplySink& sink, bool echo = false,
             int epoch = -1, const std::string& note = {});
  void Refuse(const dds::RequestMessage& m, Refusal r, ReplySink& sink, const std::string& note = {}) {
    Reply(m, Plan::Failure(r.status, std::move(r.message)), r.keep, sink, false, -1, note);
  }

  /// A copy of a plan that exists (a retry's cached reply, another server's reply, an
  /// orphan) republished by this server: it names this server as publisher and, for a
  /// reply, the target epoch of the request it now answers.
  std::shared_ptr<const dds::PlanMessage> Restamp(const dds::PlanMessage& existing, int epoch) const;

  std::string NewPlanId() { return options_.server_id + "-" + std::to_string(++plan_seq_); }
  std::uint64_t busy_total() const { return busy_total_.load(); }
  const std::string& server_id() const { return options_.server_id; }

 private:
  Options options_;
  RequestCache& cache_;
  std::atomic<std::uint64_t> plan_seq_{0}, busy_total_{0};
};

}  // namespace tlqr::server
