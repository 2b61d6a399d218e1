#pragma once
/// @file intake.hpp
/// The intake part of the server: where a request comes in, from any front door, and is
/// judged once: ids, the wire's own refusals, the idempotency cache (a retry gets the same
/// reply), a reply that exists already, shutdown, then validation. A request that passes is
/// handed on with its validated problem (Dispatch); every other outcome is a value (a
/// Refusal), answered at once. Every request gets exactly one reply, through the sinks its
/// job carries. No DDS here.
///
/// A second front door (another transport beside DDS) submits by one call:
/// `intake.Submit(message, sink)`, with the request and its correlation ids in a
/// dds::RequestMessage (a DDS-free protocol type) and its own ReplySink (docs/development.md
/// "The server's parts").

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "dispatch.hpp"
#include "plan_store.hpp"
#include "reply.hpp"
#include "request_cache.hpp"

namespace tlqr::server {

class Intake {
 public:
  struct Options {
    double default_deadline_ms = 0;  ///< a request's solve budget when it gives no deadline_ms
    /// True while the server shuts down: new requests are answered busy.
    std::function<bool()> draining = [] { return false; };
  };
  Intake(Options options, RequestCache& cache, PlanStore& store, Replier& replier, Dispatch& dispatch)
      : options_(std::move(options)), cache_(cache), store_(store), replier_(replier), dispatch_(dispatch) {}

  /// Takes one request in and answers it exactly once: at once through `to.now` (a refusal,
  /// a repeated reply), or when solved through `to.solved`. `note` is added to the reply's
  /// message (a request answered for an unknown target). Thread-safe; the DDS front calls it
  /// in the order it takes plans and requests in (server.cpp).
  void Submit(std::shared_ptr<const dds::RequestMessage> m, const ReplyTo& to, const std::string& note = {});
  /// The same for a front door with one sink for every reply.
  void Submit(std::shared_ptr<const dds::RequestMessage> m, std::shared_ptr<ReplySink> sink) {
    Submit(std::move(m), ReplyTo::Same(std::move(sink)));
  }

  /// Counts a request answered outside Submit() (the DDS front's own busy answers).
  void Count() { ++requests_total_; }
  std::uint64_t requests_total() const { return requests_total_.load(); }
  /// Copies of a request taken while its refusal answers them (RequestCache::kRefused).
  std::uint64_t absorbed_total() const { return absorbed_total_.load(); }

 private:
  /// The judgement: nullopt when the request needs nothing more from Submit() (answered
  /// again, pending, or queued for its solve), else the refusal to send.
  std::optional<Refusal> Admit(const std::shared_ptr<const dds::RequestMessage>& m, const ReplyTo& to,
                               const std::string& note);

  Options options_;
  RequestCache& cache_;
  PlanStore& store_;
  Replier& replier_;
  Dispatch& dispatch_;
  std::atomic<std::uint64_t> requests_total_{0}, absorbed_total_{0};
};

}  // namespace tlqr::server
