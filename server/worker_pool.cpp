#include "worker_pool.hpp"

#include <spdlog/spdlog.h>

#include <memory>

#include "worker.hpp"

namespace tlqr::server {

WorkerPool::WorkerPool(PoolConfig config) : config_(std::move(config)) {
  if (config_.workers <= 0) config_.workers = std::max(1u, std::thread::hardware_concurrency());
  // Spawn every worker before the first thread runs, so a failure throws here.
  std::vector<std::unique_ptr<WorkerProcess>> procs;
  for (int i = 0; i < config_.workers; ++i) {
    procs.push_back(std::make_unique<WorkerProcess>(config_.exe, WorkerArgs(config_.planner)));
  }
  for (int i = 0; i < config_.workers; ++i) {
    threads_.emplace_back([this, p = std::shared_ptr<WorkerProcess>(std::move(procs[i]))] {
      while (true) {
        Item item;
        {
          std::unique_lock lock(mutex_);
          changed_.wait(lock, [this] { return closed_ || !queue_.empty(); });
          if (queue_.empty()) return;
          item = std::move(queue_.front());
          queue_.pop_front();
          ++running_;
        }
        Plan plan = SolveOne(*p, item.job);
        item.done(std::move(plan));
        {
          std::lock_guard lock(mutex_);
          --running_;
        }
        changed_.notify_all();
      }
    });
  }
  spdlog::info("worker pool: {} solver processes, queue capacity {}", config_.workers,
               config_.queue_capacity);
}

WorkerPool::~WorkerPool() {
  Drain();
  for (auto& t : threads_) t.join();
}

bool WorkerPool::Submit(SolveJob job, Done done) {
  {
    std::lock_guard lock(mutex_);
    if (closed_ || static_cast<int>(queue_.size()) >= config_.queue_capacity) return false;
    queue_.push_back({std::move(job), std::move(done)});
  }
  changed_.notify_one();
  return true;
}

void WorkerPool::Close() {
  {
    std::lock_guard lock(mutex_);
    closed_ = true;
  }
  changed_.notify_all();
}

void WorkerPool::Drain() {
  Close();
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [this] { return queue_.empty() && running_ == 0; });
}

int WorkerPool::queued() const {
  std::lock_guard lock(mutex_);
  return static_cast<int>(queue_.size());
}

Plan WorkerPool::SolveOne(WorkerProcess& worker, const SolveJob& job) {
  if (std::chrono::steady_clock::now() >= job.deadline) {
    return Plan::Failure(Status::kTimeout,
                         "deadline_ms: the request waited in the queue past its deadline; "
                         "give a larger deadline_ms or retry when the server is less busy");
  }
  // A worker that dies gets one retry on a fresh worker (it may have been killed from outside).
  for (int attempt = 0; attempt < 2; ++attempt) {
    Plan plan;
    switch (worker.Solve(job, config_.grace, plan)) {
      case WorkerProcess::Outcome::kSolved:
        ++solves_;
        return plan;
      case WorkerProcess::Outcome::kHung:
        return Plan::Failure(Status::kTimeout,
                             "deadline_ms: the solve did not finish in time and was stopped; "
                             "give a larger deadline_ms or a smaller horizon");
      case WorkerProcess::Outcome::kDied:
        break;
    }
  }
  return Plan::Failure(Status::kInternalError,
                       "a solver worker died twice on this request; it was restarted, "
                       "report the request to the maintainers");
}

}  // namespace tlqr::server
