#include "worker_pool.hpp"

#include <spdlog/spdlog.h>

#include <sched.h>

#include <algorithm>
#include <memory>

#include "adaptive_poll.hpp"
#include "tlqr/runtime/heap.hpp"
#include "tlqr/runtime/priority.hpp"
#include "worker.hpp"

namespace tlqr::server {

WorkerPool::WorkerPool(PoolConfig config) : config_(std::move(config)) {
  if (config_.solver_nice < 0 || config_.solver_nice > runtime::kMaxNice) {
    throw std::invalid_argument("solver_nice: " + std::to_string(config_.solver_nice) +
                                " is not a nice increment from 0 to 19 (solver threads run at or "
                                "below the priority of the DDS threads)");
  }
  if (config_.workers <= 0) config_.workers = std::max(1u, std::thread::hardware_concurrency());
  // Spawn every worker before the first thread runs, so a failure throws here.
  std::vector<std::unique_ptr<WorkerProcess>> procs;
  for (int i = 0; i < config_.workers; ++i) {
    procs.push_back(std::make_unique<WorkerProcess>(config_.exe, WorkerArgs(config_.planner, config_.solver_nice)));
  }
  const int fast = config_.fast_threads < 0 ? config_.workers : config_.fast_threads;
  // At most 48 MiB a thread: a glibc thread heap is 64 MiB, and memory beyond it goes to
  // another heap that freeing can unmap whatever the trim threshold.
  const std::size_t reserve = std::min<std::size_t>(
      config_.heap_reserve_bytes / static_cast<std::size_t>(config_.workers + fast), std::size_t{48} << 20);
  for (int i = 0; i < config_.workers; ++i) {
    threads_.emplace_back([this, reserve, p = std::shared_ptr<WorkerProcess>(std::move(procs[i]))] {
      runtime::ReserveHeap(reserve);
      while (true) {
        Item item;
        {
          std::unique_lock lock(mutex_);
          // An in-process "auto" job may still come over (fallback): stay until none can.
          changed_.wait(lock, [this] { return !queue_.empty() || WorkersMayExit(); });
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
        idle_.notify_all();
      }
    });
  }
  for (int i = 0; i < fast; ++i) sleepers_.push_back(std::make_unique<Sleeper>());
  asleep_.reserve(fast);
  for (int i = 0; i < fast; ++i) {
    fast_threads_.emplace_back([this, reserve, me = sleepers_[i].get()] {
      runtime::LowerThreadPriority(config_.solver_nice);
      runtime::ReserveHeap(reserve);
      FastLoop(*me);
    });
  }
  spdlog::info("worker pool: {} solver processes, {} in-process Riccati threads, queue capacity {}, "
               "{} MiB of heap reserved per thread, solvers {} nicer", config_.workers, fast,
               config_.queue_capacity, reserve >> 20, config_.solver_nice);
}

WorkerPool::~WorkerPool() {
  Drain();
  for (auto& t : fast_threads_) t.join();
  for (auto& t : threads_) t.join();
}

bool WorkerPool::InProcess(const Request& r) const {
  if (fast_threads_.empty()) return false;
  return r.solver == "riccati" || (r.solver == "auto" && config_.planner.auto_solver == "riccati");
}

bool WorkerPool::Submit(SolveJob job, Done done) {
  const bool fast = InProcess(job.get());
  Sleeper* wake = nullptr;
  {
    std::lock_guard lock(mutex_);
    const int ahead = static_cast<int>(queue_.size() + fast_queue_.size());
    if (closed_ || ahead >= config_.queue_capacity) return false;
    if (job.request.search_ms) {
      const double cap = std::max(config_.planner.default_search_ms,
                                  config_.max_search_ms / (1 + ahead + running_.load()));
      job.request.search_ms = std::min(*job.request.search_ms, cap);
    }
    if (fast) {
      fast_queue_.push_back({std::move(job), std::move(done), std::chrono::steady_clock::now()});
      const int waiting = static_cast<int>(fast_queue_.size());
      fast_queued_.store(waiting);
      // No polling thread will take this job (FastLoop): wake the thread that fell asleep
      // last. A thread that stops polling after this read locks the mutex and finds the job.
      if (waiting > fast_polling_.load() && !asleep_.empty()) {
        wake = asleep_.back();
        asleep_.pop_back();
        wake->woken = true;
      }
    } else {
      queue_.push_back({std::move(job), std::move(done), {}});
    }
  }
  if (!fast) changed_.notify_one();
  if (wake) wake->wake.notify_one();
  return true;
}

void WorkerPool::FastLoop(Sleeper& me) {
  PlannerConfig config = config_.planner;
  config.ipopt = false;  // an "auto" solve that needs Ipopt goes on to a worker
  // The pool already runs one solve per core: a request's starts stay on this thread (start
  // threads on top of it oversubscribe the cores and add hand-offs to a solve that takes
  // well under a millisecond: docs/benchmarks.md).
  config.solver_threads = 1;
  Planner planner(config);
  using Clock = std::chrono::steady_clock;
  AdaptivePoll adaptive(config_.fast_spin);
  while (true) {
    Item item;
    const auto idle_from = Clock::now();
    const auto poll = adaptive.poll();
    // Only while nothing else is solved: then the other cores are idle and a poll takes
    // nothing from anyone; beside a running solve (two clients on two cores) it would take a
    // core from the clients and the DDS threads.
    const bool polls = poll.count() > 0 && running_.load() == 0;
    if (polls) {
      // A request that comes soon (a client asking again, the next of a batch) is taken
      // without a wake-up, and this core is not idle when it arrives. Yielding, not spinning
      // on the core: a thread woken on this core (a DDS receive thread, a client) runs at
      // once; a pure spin delayed it and lengthened the latency tail.
      fast_polling_.fetch_add(1);
      const auto until = idle_from + poll;
      while (fast_queued_.load() == 0 && running_.load() == 0 && Clock::now() < until) sched_yield();
      fast_polling_.fetch_sub(1);
    }
    bool slept = false;
    {
      std::unique_lock lock(mutex_);
      while (!closed_ && fast_queue_.empty()) {
        slept = true;
        me.woken = false;
        asleep_.push_back(&me);
        me.wake.wait(lock, [&] { return me.woken || closed_; });
        if (!me.woken) asleep_.erase(std::find(asleep_.begin(), asleep_.end(), &me));
      }
      if (fast_queue_.empty()) return;
      item = std::move(fast_queue_.front());
      fast_queue_.pop_front();
      fast_queued_.store(static_cast<int>(fast_queue_.size()));
      ++running_;
      ++fast_running_;
    }
    // When the job came, not when this thread woke: a thread slow to be scheduled (busy
    // cores) must not read as jobs coming late.
    adaptive.Learn(item.queued - idle_from, !slept);
    if (slept) {
      fast_wakeups_.fetch_add(1, std::memory_order_relaxed);
      if (polls) poll_misses_.fetch_add(1, std::memory_order_relaxed);
    }
    Plan plan;
    bool hand_over = false;
    if (std::chrono::steady_clock::now() >= item.job.deadline) {
      plan = Plan::Failure(Status::kTimeout,
                           "deadline_ms: the request waited in the queue past its deadline; "
                           "give a larger deadline_ms or retry when the server is less busy");
    } else {
      plan = item.job.valid ? planner.Solve(*item.job.valid, item.job.deadline)
                            : planner.Solve(item.job.request, item.job.deadline);
      hand_over = planner.NeedsIpopt();
      if (hand_over) {
        item.job.hand_over = planner.TakeHandOver();
        // It passed the planner's validation (it got as far as the fallback).
        if (!item.job.valid) {
          try {
            item.job.valid = TrustValidated(item.job.request);
          } catch (const std::exception&) {
            item.job.hand_over.reset();  // the worker then solves it from the start
          }
        }
      }
    }
    if (!hand_over) {
      ++solves_;
      ++fast_solves_;
      item.done(std::move(plan));
    }
    bool wake_workers = hand_over;
    {
      std::lock_guard lock(mutex_);
      wake_workers |= closed_;  // a worker thread may wait for the last in-process job to exit
      if (hand_over) {
        // A worker's planner continues from what this one solved (the Riccati starts: the
        // job carries them) with Ipopt for each initial guess the Riccati backend did not
        // solve; it already waited, so it goes first.
        queue_.push_front(std::move(item));
      }
      --running_;
      --fast_running_;
    }
    if (wake_workers) changed_.notify_all();
    idle_.notify_all();
  }
}

void WorkerPool::Close() {
  {
    std::lock_guard lock(mutex_);
    closed_ = true;
  }
  changed_.notify_all();
  for (auto& s : sleepers_) s->wake.notify_one();
}

void WorkerPool::Drain() {
  Close();
  std::unique_lock lock(mutex_);
  idle_.wait(lock, [this] { return queue_.empty() && fast_queue_.empty() && running_ == 0; });
}

int WorkerPool::fast_asleep() const {
  std::lock_guard lock(mutex_);
  return static_cast<int>(asleep_.size());
}

int WorkerPool::queued() const {
  std::lock_guard lock(mutex_);
  return static_cast<int>(queue_.size() + fast_queue_.size());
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
