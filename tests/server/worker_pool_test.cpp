// The solver pool (server/worker_pool.hpp): Riccati jobs in-process, Ipopt jobs (and "auto"
// jobs the Riccati backend does not solve) in worker processes (the real tlqr_server binary),
// one bounded queue for both, deadlines, drain.
#include <gtest/gtest.h>

#include <dirent.h>
#include <unistd.h>

#include <atomic>
#include <fstream>
#include <map>
#include <memory>
#include <future>
#include <mutex>
#include <sstream>
#include <thread>

#include "tlqr/scenarios/scenarios.hpp"
#include "tlqr/server/worker_pool.hpp"
#include "time_scale.hpp"

namespace tlqr::server {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

PoolConfig Config(int workers, int fast, int capacity) {
  PoolConfig c;
  c.workers = workers;
  c.fast_threads = fast;
  c.queue_capacity = capacity;
  c.exe = TLQR_SERVER_EXE;
  return c;
}

SolveJob Job(Request r, std::chrono::milliseconds budget = 60s) { return {std::move(r), Clock::now() + budget}; }

/// Field 19 (nice) of a /proc stat file: the kernel's own view.
int NiceIn(const std::string& stat_path) {
  std::ifstream in(stat_path);
  std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::istringstream fields(stat.substr(stat.rfind(')') + 2));
  std::string field;
  for (int i = 3; i <= 19; ++i) fields >> field;
  return std::stoi(field);
}

/// Nice values of this process's children started with --worker.
std::vector<int> WorkerNices() {
  std::vector<int> out;
  DIR* proc = opendir("/proc");
  while (dirent* e = readdir(proc)) {
    const std::string pid = e->d_name;
    if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream stat_in("/proc/" + pid + "/stat");
    std::string stat((std::istreambuf_iterator<char>(stat_in)), std::istreambuf_iterator<char>());
    if (stat.empty()) continue;
    std::istringstream fields(stat.substr(stat.rfind(')') + 2));
    std::string state, ppid;
    fields >> state >> ppid;
    std::ifstream cmd_in("/proc/" + pid + "/cmdline");
    std::string cmdline((std::istreambuf_iterator<char>(cmd_in)), std::istreambuf_iterator<char>());
    if (ppid == std::to_string(getpid()) && cmdline.find("--worker") != std::string::npos) {
      out.push_back(NiceIn("/proc/" + pid + "/stat"));
    }
  }
  closedir(proc);
  return out;
}

// Submits and waits for the plan.
Plan SolveVia(WorkerPool& pool, SolveJob job) {
  std::promise<Plan> p;
  auto f = p.get_future();
  EXPECT_TRUE(pool.Submit(std::move(job), [&p](Plan plan) { p.set_value(std::move(plan)); }));
  return f.get();
}

TEST(WorkerPool, RiccatiAndAutoRequestsAreSolvedInProcessLikeTheOfflinePlanner) {
  // The search without its time cap on both sides, so that it stops by convergence and the
  // plans do not depend on how loaded the machine is (docs/request.md "The search").
  PoolConfig config = Config(1, 1, 8);
  config.planner.default_search_ms = kMaxSearchMs;
  PlannerConfig offline_config;
  offline_config.default_search_ms = kMaxSearchMs;
  WorkerPool pool(config);
  Request riccati = testing::PaperRequest();
  riccati.solver = "riccati";
  const Request automatic = testing::PaperRequest();  // solver "auto", one start
  EXPECT_TRUE(pool.InProcess(riccati));
  EXPECT_TRUE(pool.InProcess(automatic));
  for (const Request& r : {riccati, automatic}) {
    const Plan offline = Planner(offline_config).Solve(r);
    ASSERT_TRUE(offline.ok()) << offline.message;
    EXPECT_EQ(offline.details.stop_reason, "converged");
    const Plan plan = SolveVia(pool, Job(r));
    ASSERT_TRUE(plan.ok()) << plan.message;
    EXPECT_EQ(plan.details.solver, offline.details.solver);
    EXPECT_NEAR(plan.cost, offline.cost, 1e-9 * offline.cost);
    EXPECT_LT((plan.nominal.controls - offline.nominal.controls).cwiseAbs().maxCoeff(), 1e-9);
    ASSERT_EQ(plan.gains.size(), offline.gains.size());
    EXPECT_LT((plan.gains[0] - offline.gains[0]).cwiseAbs().maxCoeff(), 1e-9);
  }
  EXPECT_EQ(pool.fast_solves(), 2u) << "both solved in this process";
  EXPECT_EQ(pool.solves(), 2u);
}

TEST(WorkerPool, SolversRunNicerThanTheCallerByTheConfiguredIncrement) {
  const int base = NiceIn("/proc/self/task/" + std::to_string(gettid()) + "/stat");
  PoolConfig c = Config(2, 1, 8);
  c.solver_nice = 7;
  WorkerPool pool(c);
  int solver_thread_nice = -100;
  std::promise<void> done;
  ASSERT_TRUE(pool.Submit(Job(testing::PaperRequest()), [&](Plan) {  // on the solver thread
    solver_thread_nice = NiceIn("/proc/self/task/" + std::to_string(gettid()) + "/stat");
    done.set_value();
  }));
  done.get_future().wait();
  EXPECT_EQ(solver_thread_nice, std::min(19, base + 7));
  Request ipopt = testing::PaperRequest();
  ipopt.solver = "ipopt";
  ASSERT_TRUE(SolveVia(pool, Job(ipopt)).ok());  // a worker has started its planner
  // Each worker sets its own at its start: the other may still be starting.
  std::vector<int> workers = WorkerNices();
  for (const auto until = Clock::now() + 10s;
       Clock::now() < until && workers != std::vector<int>(2, std::min(19, base + 7));) {
    std::this_thread::sleep_for(10ms);
    workers = WorkerNices();
  }
  EXPECT_EQ(workers, std::vector<int>(2, std::min(19, base + 7))) << "both worker processes";
  EXPECT_EQ(NiceIn("/proc/self/task/" + std::to_string(gettid()) + "/stat"), base) << "caller unchanged";
}

TEST(WorkerPool, ASolverNiceOutsideZeroToNineteenIsRefused) {
  for (int nice : {-1, 20}) {
    PoolConfig c = Config(1, 1, 8);
    c.solver_nice = nice;
    try {
      WorkerPool pool(c);
      ADD_FAILURE() << "expected an error for " << nice;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("solver_nice"), std::string::npos) << e.what();
    }
  }
}

TEST(WorkerPool, IpoptRequestsGoToAWorker) {
  WorkerPool pool(Config(1, 1, 8));
  Request ipopt = testing::PaperRequest();
  ipopt.solver = "ipopt";
  EXPECT_FALSE(pool.InProcess(ipopt));
  PoolConfig ipopt_default = Config(1, 1, 8);
  ipopt_default.planner.auto_solver = "ipopt";
  EXPECT_FALSE(WorkerPool(ipopt_default).InProcess(testing::PaperRequest()));
  EXPECT_FALSE(WorkerPool(Config(1, 0, 8)).InProcess(testing::PaperRequest())) << "fast_threads 0";
  const Plan plan = SolveVia(pool, Job(ipopt));
  ASSERT_TRUE(plan.ok()) << plan.message;
  EXPECT_EQ(plan.details.solver, "ipopt");
  EXPECT_NEAR(plan.cost, testing::kPaperZeroGuessCost, 1e-6);
  EXPECT_EQ(pool.fast_solves(), 0u);
  EXPECT_EQ(pool.solves(), 1u);
}

TEST(WorkerPool, AutoRequestTheRiccatiBackendDoesNotSolveFallsBackToIpoptInAWorker) {
  WorkerPool pool(Config(1, 1, 8));
  Request r = testing::PaperRequest();
  r.max_iterations = 2;  // neither backend converges in 2 iterations
  const Plan offline = Planner().Solve(r);  // what a worker's planner does: Riccati, then Ipopt
  EXPECT_EQ(offline.details.solver, "ipopt");
  const Plan plan = SolveVia(pool, Job(r));
  EXPECT_EQ(plan.status, offline.status) << plan.message;
  EXPECT_EQ(plan.details.solver, "ipopt");
  EXPECT_EQ(plan.details.iterations, offline.details.iterations);
  EXPECT_EQ(pool.fast_solves(), 0u) << "the in-process attempt is not the answer";
  EXPECT_EQ(pool.solves(), 1u);
  Request explicit_riccati = r;
  explicit_riccati.solver = "riccati";  // no fallback: the Riccati status is the answer
  const Plan own = SolveVia(pool, Job(explicit_riccati));
  EXPECT_EQ(own.status, Status::kMaxIterations) << own.message;
  EXPECT_EQ(own.details.solver, "riccati");
  EXPECT_EQ(pool.fast_solves(), 1u);
}

TEST(WorkerPool, OneBoundedQueueForInProcessAndWorkerJobs) {
  WorkerPool pool(Config(1, 1, 2));
  std::promise<void> release;
  std::shared_future<void> released = release.get_future().share();
  std::promise<void> first_running;
  std::mutex m;
  std::vector<Status> done;
  auto record = [&](Plan p) {
    std::lock_guard lock(m);
    done.push_back(p.status);
  };
  // The in-process thread is held inside the first job's callback.
  ASSERT_TRUE(pool.Submit(Job(testing::PaperRequest()), [&](Plan p) {
    record(std::move(p));
    first_running.set_value();
    released.wait();
  }));
  first_running.get_future().wait();
  Request ipopt = testing::PaperRequest();
  ipopt.solver = "ipopt";
  Request slow_ipopt = ipopt;
  slow_ipopt.horizon = 200;
  slow_ipopt.dt = 0.07;
  ASSERT_TRUE(pool.Submit(Job(slow_ipopt), record));  // the worker takes it (running)
  // Fill the queue: one in-process job waits (its thread is held), then one for the worker or
  // a second in-process one; whichever lane, the third waiting job is refused at once.
  ASSERT_TRUE(pool.Submit(Job(testing::PaperRequest()), record));
  const auto t0 = Clock::now();
  int refused = 0;
  for (int i = 0; i < 3; ++i) refused += !pool.Submit(Job(testing::PaperRequest()), record);
  refused += !pool.Submit(Job(ipopt), record);
  EXPECT_LT(Clock::now() - t0, testing::Scaled(1s)) << "Submit never blocks";
  EXPECT_GE(refused, 3);
  EXPECT_LE(pool.queued(), 2);
  release.set_value();
  pool.Drain();
  std::lock_guard lock(m);
  EXPECT_EQ(static_cast<int>(done.size()), 7 - refused) << "every accepted job answered once";
  for (Status s : done) EXPECT_EQ(s, Status::kOk);
}

TEST(WorkerPool, InProcessJobPastItsDeadlineIsATimeout) {
  WorkerPool pool(Config(1, 1, 8));
  const Plan plan = SolveVia(pool, Job(testing::PaperRequest(), -1ms));
  EXPECT_EQ(plan.status, Status::kTimeout);
  EXPECT_NE(plan.message.find("deadline_ms"), std::string::npos) << plan.message;
  Request big = testing::PaperRequest();
  big.horizon = 2000;
  big.dt = 0.007;
  const auto t0 = Clock::now();
  const Plan late = SolveVia(pool, Job(big, 5ms));  // the solve itself runs out of time
  EXPECT_EQ(late.status, Status::kTimeout) << late.message;
  EXPECT_LT(Clock::now() - t0, testing::Scaled(5s));
}

TEST(WorkerPool, DrainAnswersEveryQueuedAndRunningJobOfBothKinds) {
  WorkerPool pool(Config(1, 1, 16));
  std::mutex m;
  int answered = 0;
  Request ipopt = testing::PaperRequest();
  ipopt.solver = "ipopt";
  for (int i = 0; i < 6; ++i) {
    Request r = i % 3 == 2 ? ipopt : testing::PaperRequest();
    r.goal[1] += 0.01 * i;
    ASSERT_TRUE(pool.Submit(Job(r), [&](Plan p) {
      EXPECT_TRUE(p.ok()) << p.message;
      std::lock_guard lock(m);
      ++answered;
    }));
  }
  pool.Drain();
  EXPECT_EQ(answered, 6);
  EXPECT_FALSE(pool.Submit(Job(testing::PaperRequest()), [](Plan) {})) << "closed after Drain";
}

// PoolConfig::fast_spin: a job submitted while an in-process thread polls is taken without a
// wake-up, one submitted after the poll ended wakes a sleeping thread; none is lost or taken
// twice (a lost wake-up shows as a job not done within 30 s, not as a hang), with polls that
// outlast the gaps between jobs and with polls shorter than any gap.
TEST(WorkerPool, PollingSolverThreadsMissNoJobAndTakeNoneTwice) {
  for (const auto spin : {std::chrono::microseconds(3000), std::chrono::microseconds(1)}) {
    PoolConfig c = Config(1, 2, 64);
    c.fast_spin = spin;
    WorkerPool pool(c);
    constexpr int kJobs = 48;
    std::vector<std::atomic<int>> calls(kJobs);
    std::vector<std::promise<Status>> done(kJobs);
    auto submit = [&](int i) {
      Request r = testing::PaperRequest();
      r.solver = "riccati";
      r.goal[1] += 0.001 * i;
      ASSERT_TRUE(pool.Submit(Job(r), [&, i](Plan p) {
        if (calls[i]++ == 0) done[i].set_value(p.status);
      }));
    };
    auto wait = [&](int i) {
      auto f = done[i].get_future();
      ASSERT_EQ(f.wait_for(30s), std::future_status::ready) << "job " << i << ", poll " << spin.count() << " us";
      EXPECT_EQ(f.get(), Status::kOk);
    };
    // One at a time: each job after the first arrives while a thread polls (3 ms) or sleeps.
    for (int i = 0; i < 16; ++i) {
      submit(i);
      wait(i);
    }
    // After a pause longer than any poll: the threads sleep and must be woken.
    std::this_thread::sleep_for(20ms);
    submit(16);
    wait(16);
    // A burst from four threads while both solver threads poll, solve or sleep.
    std::vector<std::thread> submitters;
    for (int t = 0; t < 4; ++t) {
      submitters.emplace_back([&, t] {
        for (int i = 17 + t; i < kJobs; i += 4) submit(i);
      });
    }
    for (auto& t : submitters) t.join();
    for (int i = 17; i < kJobs; ++i) wait(i);
    pool.Drain();
    for (int i = 0; i < kJobs; ++i) EXPECT_EQ(calls[i].load(), 1) << "job " << i;
  }
}

// PoolConfig::fast_spin adapts: a thread polls while jobs follow each other closely and stops
// polling when they come further apart than the longest poll. The close jobs come 1 ms apart,
// after the thread has gone to sleep unless it polls; with a fixed poll every one of the
// sparse jobs would cost a full (missed) poll.
TEST(WorkerPool, SolverThreadsPollOnlyWhileJobsComeSoon) {
  PoolConfig c = Config(1, 1, 64);
  c.fast_spin = std::chrono::microseconds(20000);
  WorkerPool pool(c);
  auto solve = [&](int i, std::chrono::milliseconds gap) {
    std::this_thread::sleep_for(gap);
    Request r = testing::PaperRequest();
    r.solver = "riccati";
    r.goal[1] += 0.0001 * i;
    auto done = std::make_shared<std::promise<Status>>();  // outlives a failed wait
    auto f = done->get_future();
    ASSERT_TRUE(pool.Submit(Job(r), [done](Plan p) { done->set_value(p.status); }));
    ASSERT_EQ(f.wait_for(30s), std::future_status::ready) << "job " << i;
    EXPECT_EQ(f.get(), Status::kOk);
  };
  // 1 ms apart: from no poll to one that catches the next job (25 us, doubled per sleep).
  constexpr int kClose = 40;
  for (int i = 0; i < kClose; ++i) solve(i, 1ms);
  const std::uint64_t wakeups = pool.fast_wakeups();
  EXPECT_LE(wakeups, kClose / 2u) << "the thread did not learn to poll for jobs 1 ms apart ("
                                  << pool.poll_misses() << " missed polls)";
  // Further apart than the longest poll: one missed poll, then none.
  const std::uint64_t misses = pool.poll_misses();
  for (int i = 0; i < 6; ++i) solve(kClose + i, 60ms);
  EXPECT_LE(pool.poll_misses() - misses, 1u) << "the thread kept polling for jobs 60 ms apart";
  // And it learns again once they come close.
  const std::uint64_t sparse_wakeups = pool.fast_wakeups();
  for (int i = 0; i < kClose; ++i) solve(100 + i, 1ms);
  EXPECT_LE(pool.fast_wakeups() - sparse_wakeups, kClose / 2u) << "the thread did not learn again";
  // 0 turns polling off.
  PoolConfig off = Config(1, 1, 64);
  off.fast_spin = std::chrono::microseconds(0);
  WorkerPool quiet(off);
  for (int i = 0; i < 8; ++i) {
    Request r = testing::PaperRequest();
    r.solver = "riccati";
    auto done = std::make_shared<std::promise<void>>();
    auto f = done->get_future();
    ASSERT_TRUE(quiet.Submit(Job(r), [done](Plan) { done->set_value(); }));
    ASSERT_EQ(f.wait_for(30s), std::future_status::ready);
  }
  EXPECT_EQ(quiet.poll_misses(), 0u);
}

// A job wakes the in-process thread that fell asleep last (WorkerPool::asleep_), not the one
// asleep longest: one job at a time, each once every thread is asleep, all go to the same
// thread. (A condition variable shared by the threads had them take turns.)
TEST(WorkerPool, AJobWakesTheThreadThatFellAsleepLast) {
  PoolConfig c = Config(1, 3, 64);
  c.fast_spin = std::chrono::microseconds(0);  // every job needs a wake-up
  WorkerPool pool(c);
  std::map<std::thread::id, int> by_thread;
  constexpr int kJobs = 20;
  for (int i = 0; i < kJobs; ++i) {
    const auto give_up = Clock::now() + 30s;
    while (pool.fast_asleep() < 3 && Clock::now() < give_up) std::this_thread::sleep_for(100us);
    ASSERT_EQ(pool.fast_asleep(), 3) << "before job " << i;
    Request r = testing::PaperRequest();
    r.solver = "riccati";
    auto done = std::make_shared<std::promise<std::thread::id>>();
    auto f = done->get_future();
    ASSERT_TRUE(pool.Submit(Job(r), [done](Plan) { done->set_value(std::this_thread::get_id()); }));
    ASSERT_EQ(f.wait_for(30s), std::future_status::ready) << "job " << i;
    ++by_thread[f.get()];
  }
  int most = 0;
  for (const auto& [id, n] : by_thread) most = std::max(most, n);
  EXPECT_EQ(most, kJobs) << by_thread.size() << " threads took the jobs";
}

}  // namespace
}  // namespace tlqr::server
