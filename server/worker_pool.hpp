#pragma once
/// @file worker_pool.hpp
/// A bounded job queue served by a pool of solver worker processes (worker.hpp), one
/// front thread per worker. Submit() never blocks: a full queue is refused at once.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "codec.hpp"
#include "planner/planner.hpp"

namespace tlqr::server {

struct PoolConfig {
  int workers = 0;          ///< solver processes; 0 = one per core
  int queue_capacity = 64;  ///< jobs waiting (not counting those being solved)
  std::chrono::milliseconds grace{1000};  ///< past a job's deadline before its worker is killed
  std::string exe = "/proc/self/exe";     ///< binary re-executed with --worker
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
  int capacity() const { return config_.queue_capacity; }
  int queued() const;
  int running() const { return running_.load(); }
  /// Jobs a worker finished (not counting deaths and timeouts).
  std::uint64_t solves() const { return solves_.load(); }

 private:
  struct Item {
    SolveJob job;
    Done done;
  };
  Plan SolveOne(class WorkerProcess& worker, const SolveJob& job);

  PoolConfig config_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Item> queue_;
  bool closed_ = false;
  std::atomic<int> running_{0};
  std::atomic<std::uint64_t> solves_{0};
  std::vector<std::thread> threads_;
};

}  // namespace tlqr::server
