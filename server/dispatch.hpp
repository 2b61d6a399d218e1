#pragma once
/// @file dispatch.hpp
/// The dispatch part of the server: a validated request becomes a solver job, and the job's
/// plan becomes its reply, written by the solver thread to the sink the job carries (after
/// the fencing check: docs/protocol.md "Fencing"). No DDS here.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "plan_store.hpp"
#include "reply.hpp"
#include "request_cache.hpp"
#include "worker_pool.hpp"

namespace tlqr::server {

class Dispatch {
 public:
  struct Options {
    std::string server_id;
    /// Queues a job (WorkerPool::Submit): false when the queue is full or closed.
    std::function<bool(SolveJob, WorkerPool::Done)> submit;
    /// The queue's capacity, for the busy message.
    std::function<int()> capacity = [] { return 0; };
  };
  Dispatch(Options options, Replier& replier, RequestCache& cache, PlanStore& store)
      : options_(std::move(options)), replier_(replier), cache_(cache), store_(store) {}

  /// Queues the solve of `valid` (the request of `m`, validated) until `deadline`; its reply
  /// goes to `sink` from the solver thread, with `note` added to its message. A refusal
  /// (busy) when the queue is full: nothing was queued.
  std::optional<Refusal> Submit(std::shared_ptr<const dds::RequestMessage> m,
                                std::shared_ptr<const ValidRequest> valid,
                                std::chrono::steady_clock::time_point deadline, std::string note,
                                std::shared_ptr<ReplySink> sink);

  /// Fencing: the target epoch a solved reply to `m` is published at, or nullopt when the
  /// client has re-addressed the request to another server meanwhile (every server reads
  /// every request sample), so this server's answer would be a stale one.
  std::optional<int> StillMine(const dds::RequestMessage& m) const;

  /// Solved replies dropped by the fencing check.
  std::uint64_t dropped_total() const { return dropped_total_.load(); }

 private:
  void Done(const std::shared_ptr<const dds::RequestMessage>& m, const std::string& note, ReplySink& sink,
            std::chrono::steady_clock::time_point received, Plan plan);

  Options options_;
  Replier& replier_;
  RequestCache& cache_;
  PlanStore& store_;
  std::atomic<std::uint64_t> dropped_total_{0};
};

}  // namespace tlqr::server
