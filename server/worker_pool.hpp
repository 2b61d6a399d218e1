#pragma once
/// @file worker_pool.hpp
/// A bounded job queue served by a pool of solver worker processes (worker.hpp), one
/// front thread per worker, and by in-process solver threads for the jobs that need only the
/// Riccati backend (our own thread-safe code; one Planner per thread): no process hop, no
/// frame encoding, one thread hand-off. Ipopt never runs in this process (Debian's MUMPS is
/// sequential): a request for Ipopt goes to a worker; an "auto" request for which the Riccati
/// backend fails on some initial guess (other than by timeout: Planner::NeedsIpopt) goes on to
/// a worker with what the Riccati starts gave (SolveJob::hand_over): the worker's planner
/// continues from there with the Ipopt fallback, to the plan a worker solving the request
/// from the start would give.
/// Submit() never blocks: a full queue (both kinds of job together) is refused at once.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "codec.hpp"
#include "tlqr/planner/planner.hpp"

namespace tlqr::server {

struct PoolConfig {
  int workers = 0;          ///< solver processes; 0 = one per core
  int fast_threads = -1;    ///< in-process Riccati solver threads; -1 = as many as workers, 0 = none
  int queue_capacity = 64;  ///< jobs waiting (not counting those being solved)
  std::chrono::milliseconds grace{1000};  ///< past a job's deadline before its worker is killed
  std::string exe = "/proc/self/exe";     ///< binary re-executed with --worker
  /// Heap each pool thread touches at its start, in its own malloc arena (runtime/heap.hpp),
  /// shared among them: the plans they make (replies, the cache) land on resident pages.
  std::size_t heap_reserve_bytes = 0;
  /// How much nicer (0..19) the solver threads and worker processes run than the server's
  /// other threads (runtime/priority.hpp): a DDS thread woken for a reply or a request is
  /// not queued behind a solve.
  int solver_nice = 10;
  /// The longest an in-process solver thread that finished a job polls (yielding the core to
  /// any other runnable thread) for the next one before it sleeps: a request arriving
  /// meanwhile needs no wake-up. Each thread learns its own poll from when jobs came
  /// (adaptive_poll.hpp): it polls only while requests follow each other within this long (a
  /// client asking again, a batch), and only while no other job is being solved (the other
  /// cores idle); an idle or sparsely used server, or one with a queue, does not poll. Its
  /// effect on latency: docs/benchmarks.md "Service". 0 = never poll.
  std::chrono::microseconds fast_spin{300};
  /// The longest search (a request's search_ms) a job gets when nothing else waits; with n
  /// jobs queued or running before it, max_search_ms / (1 + n), never below the planner's
  /// default_search_ms (docs/protocol.md "Long searches"). A longer search_ms is cut to it at
  /// Submit(), so a long search cannot hold a solver while short requests queue behind it.
  double max_search_ms = 1000;
  PlannerConfig planner;
};

class WorkerPool {
 public:
  /// Called once per job, from a pool thread, with the job's plan (or its failure).
  using Done = std::function<void(Plan)>;

  /// Spawns the workers. @throws std::system_error when a worker cannot be started.
  explicit WorkerPool(PoolConfig config);
  /// Finishes every queued job, then stops the workers.
  ~WorkerPool();

  /// Queues a job; false (and `done` not kept) when the queue is full or closed.
  bool Submit(SolveJob job, Done done);

  /// Stops accepting jobs; queued and running jobs still complete.
  void Close();
  /// Close(), then blocks until every job is done.
  void Drain();

  int workers() const { return static_cast<int>(threads_.size()); }
  int fast_threads() const { return static_cast<int>(fast_threads_.size()); }
  /// Whether this request is solved in-process (see the file comment).
  bool InProcess(const Request& request) const;
  /// Jobs solved in-process so far (part of solves()).
  std::uint64_t fast_solves() const { return fast_solves_.load(); }
  /// In-process jobs for which a sleeping thread had to be woken (the others were waiting
  /// already or came while a thread polled: PoolConfig::fast_spin).
  std::uint64_t fast_wakeups() const { return fast_wakeups_.load(); }
  /// Polls that ended without a job (the thread then slept).
  std::uint64_t poll_misses() const { return poll_misses_.load(); }
  int capacity() const { return config_.queue_capacity; }
  int queued() const;
  /// In-process threads asleep (not solving, not polling).
  int fast_asleep() const;
  int running() const { return running_.load(); }
  /// Jobs a worker finished (not counting deaths and timeouts).
  std::uint64_t solves() const { return solves_.load(); }

 private:
  struct Item {
    SolveJob job;
    Done done;
    std::chrono::steady_clock::time_point queued;  ///< in-process jobs (AdaptivePoll)
  };
  Plan SolveOne(class WorkerProcess& worker, const SolveJob& job);
  struct Sleeper;
  void FastLoop(Sleeper& me);
  bool WorkersMayExit() const { return closed_ && queue_.empty() && fast_queue_.empty() && fast_running_ == 0; }

  PoolConfig config_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;       ///< worker threads: a job for them, or closed
  /// An in-process thread asleep: woken alone, for a job (Submit) or to exit (Close).
  struct Sleeper {
    std::condition_variable wake;
    bool woken = false;  ///< under mutex_
  };
  std::condition_variable idle_;          ///< a job finished (Drain)
  std::deque<Item> queue_;                ///< for the worker processes
  std::deque<Item> fast_queue_;           ///< for the in-process threads
  bool closed_ = false;
  int fast_running_ = 0;                  ///< under mutex_
  std::atomic<int> fast_queued_{0};       ///< fast_queue_.size(), for the polling threads
  std::atomic<int> fast_polling_{0};      ///< in-process threads polling (PoolConfig::fast_spin)
  std::atomic<int> running_{0};
  std::atomic<std::uint64_t> solves_{0}, fast_solves_{0}, fast_wakeups_{0}, poll_misses_{0};
  std::vector<std::thread> threads_;
  std::vector<std::thread> fast_threads_;
  std::vector<std::unique_ptr<Sleeper>> sleepers_;  ///< one per in-process thread
  /// The in-process threads asleep, the one that fell asleep last on top: Submit wakes that
  /// one (its caches are warm, and a thread that gets one client's requests in turn sees
  /// their true gaps and learns to poll for them; a condition variable wakes the longest
  /// asleep, so two threads would take turns and each see twice the gap). Under mutex_.
  std::vector<Sleeper*> asleep_;
};

}  // namespace tlqr::server
