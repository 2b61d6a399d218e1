// fleet_bench: how many simulated robots tlqr_server keeps on their plans at a replanning
// rate (docs/benchmarks.md "Fleet"). Every robot is its own client (its own client id and
// plan) in this process; robots execute their T-LQR policy on the noisy model in simulated
// time, one plan step per control tick, and either report tracking (--mode report: the
// server's monitor replans when the error passes the threshold) or request a warm-started
// receding-horizon re-solve (--mode mpc) at --rate-hz. The bench starts --servers tlqr_server
// processes itself (on --domain, else a free domain of the test pool) and stops them on any
// exit, SIGINT included.
//
//   fleet_bench [--robots N] [--rate-hz 10] [--control-hz 10] [--seconds 10] [--mode report|mpc]
//               [--servers 1] [--kill-after-s S] [--domain D] [--threads 2]
//
// Without --robots it ramps N (--ramp) until a bound breaks: p99 latency above --p99-ms, a
// lost or duplicated reply, missed control deadlines above --max-missed-pct, or fewer plans
// per second than offered. One row per N, then the summary line of the last run:
//   fleet: mode=mpc robots=N servers=M plans_per_s=... p50_ms=... p99_ms=... max_ms=...
//   missed=... lost=0 duplicated=0 ... ok=1
// Exit status 1 when a reply was lost or duplicated (2 for a usage or start-up error).
#include <CLI/CLI.hpp>

#include <dirent.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include "tlqr/client/client.hpp"
#include "tlqr/problem/problem.hpp"
#include "tlqr/sim/simulator.hpp"
#include "tlqr/process/dds_domain.hpp"
#include "tlqr/harness/live_servers.hpp"
#include "tlqr/process/process.hpp"
#include "tlqr/scenarios/scenarios.hpp"

namespace {

using namespace tlqr;
using client::Clock;
using std::chrono::milliseconds;
using Shared = std::shared_ptr<const dds::PlanMessage>;

std::atomic<bool> g_interrupted{false};
std::string g_victim;  // --kill-after-s: the id of the server killed
extern "C" void OnSignal(int) { g_interrupted = true; }

struct Options {
  int robots = 0;  // 0 = ramp
  std::vector<int> ramp{50, 100, 200, 300, 400, 500, 600, 800, 1000, 1200, 1500, 2000};
  double rate_hz = 10, control_hz = 10, seconds = 10, warmup_s = 2, eps = 0.05, threshold = 0.01;
  std::string mode = "mpc";
  // initial_guess of a leg's first (cold) request: "auto" is the default search
  // (docs/request.md "The search", tens of solves); a named guess is one solve.
  std::string leg_guess = "auto";
  int servers = 1, threads = 2, domain = -1, resend_ms = 1000, lease_ms = 2000;
  double kill_after_s = 0;
  bool shared_readers = true;
  double p99_ms = 10, max_missed_pct = 1;
  std::string server = TLQR_SERVER_EXE, dds_config, log_dir = "/tmp";
  std::vector<std::string> server_args;
};

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }
double Ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

double Pct(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p / 100.0 * static_cast<double>(v.size())))];
}

// --- /proc -----------------------------------------------------------------------------

long Ticks() {
  static const long t = sysconf(_SC_CLK_TCK);
  return t;
}

/// utime + stime of /proc/<path>/stat in s, and the thread's name (comm).
bool StatCpu(const std::string& path, double* cpu_s, std::string* comm, int* ppid = nullptr) {
  std::ifstream in(path);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto open = text.find('('), close = text.rfind(')');
  if (open == std::string::npos || close == std::string::npos) return false;
  if (comm) *comm = text.substr(open + 1, close - open - 1);
  std::istringstream rest(text.substr(close + 2));
  std::string f[13];
  for (auto& x : f) rest >> x;  // state ppid pgrp session tty tpgid flags minflt cminflt majflt cmajflt utime stime
  if (ppid) *ppid = std::atoi(f[1].c_str());
  *cpu_s = (std::atof(f[11].c_str()) + std::atof(f[12].c_str())) / static_cast<double>(Ticks());
  return true;
}

long RssKb(int pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("VmRSS:", 0) == 0) return std::atol(line.c_str() + 6);
  }
  return 0;
}

std::vector<int> Children(int pid) {
  std::vector<int> out;
  if (DIR* d = opendir("/proc")) {
    while (dirent* e = readdir(d)) {
      const int p = std::atoi(e->d_name);
      if (p <= 0) continue;
      double cpu = 0;
      int ppid = 0;
      if (StatCpu("/proc/" + std::string(e->d_name) + "/stat", &cpu, nullptr, &ppid) && ppid == pid) out.push_back(p);
    }
    closedir(d);
  }
  return out;
}

/// A server's CPU by kind of thread: Cyclone's own threads (receive, event, delivery: DDS),
/// the solver threads, the rest of the front process (main loop, monitor), and its solver
/// worker processes.
struct ServerCpu {
  double dds = 0, solver = 0, other = 0, workers = 0;
  long rss_kb = 0;  // front and workers
  double total() const { return dds + solver + other + workers; }
};

bool IsCycloneThread(const std::string& comm) {
  static const char* kNames[] = {"recv", "tev", "dq.", "gc", "xmit", "lease", "dds_", "recvUC", "recvMC"};
  return std::any_of(std::begin(kNames), std::end(kNames),
                     [&](const char* n) { return comm.rfind(n, 0) == 0; });
}

ServerCpu SampleServer(int pid) {
  ServerCpu c;
  const std::string base = "/proc/" + std::to_string(pid) + "/task";
  if (DIR* d = opendir(base.c_str())) {
    while (dirent* e = readdir(d)) {
      if (e->d_name[0] == '.') continue;
      double cpu = 0;
      std::string comm;
      if (!StatCpu(base + "/" + e->d_name + "/stat", &cpu, &comm)) continue;
      if (IsCycloneThread(comm)) c.dds += cpu;
      else if (comm.find("solver") != std::string::npos || comm.find("fast") != std::string::npos) c.solver += cpu;
      else c.other += cpu;
    }
    closedir(d);
  }
  c.rss_kb = RssKb(pid);
  for (int child : Children(pid)) {
    double cpu = 0;
    std::string comm;
    if (StatCpu("/proc/" + std::to_string(child) + "/stat", &cpu, &comm)) c.workers += cpu;
    c.rss_kb += RssKb(child);
  }
  return c;
}

ServerCpu operator-(const ServerCpu& a, const ServerCpu& b) {
  return {a.dds - b.dds, a.solver - b.solver, a.other - b.other, a.workers - b.workers, a.rss_kb};
}

double SelfCpu() {
  double cpu = 0;
  StatCpu("/proc/self/stat", &cpu, nullptr);
  return cpu;
}

// --- servers ---------------------------------------------------------------------------

struct Servers {
  std::vector<std::unique_ptr<testing::Process>> procs;
  std::vector<std::string> ids;
  ~Servers() { Stop(); }
  void Stop() {
    for (auto& p : procs) {
      if (p) p->Signal(SIGTERM);
    }
    for (auto& p : procs) {
      if (p && !p->Wait(std::chrono::seconds(10))) p.reset();  // ~Process: SIGKILL
    }
    procs.clear();
  }
};

void StartServers(const Options& o, int domain, int run, Servers& s) {
  for (int i = 0; i < o.servers; ++i) {
    const std::string id = "fleet" + std::to_string(run) + "-" + std::to_string(i);
    std::vector<std::string> a{o.server, "--domain", std::to_string(domain), "--server-id", id,
                               "--lease-ms", std::to_string(o.lease_ms), "--status-period-ms",
                               std::to_string(std::max(50, o.lease_ms / 4)), "--log-level", "warn",
                               "--replan-threshold", std::to_string(o.threshold)};
    if (!o.dds_config.empty()) a.insert(a.end(), {"--dds-config", o.dds_config});
    a.insert(a.end(), o.server_args.begin(), o.server_args.end());
    s.procs.push_back(std::make_unique<testing::Process>(a, o.log_dir + "/fleet_bench_" + id + ".log"));
    s.ids.push_back(id);
  }
}

// --- robots ----------------------------------------------------------------------------

/// What a robot is waiting for: the reply to a request, or a monitor's revision.
struct Pending {
  Clock::time_point sent;
  int tick = 0;        ///< the tick at which the plan is needed (deadline: before it runs)
  int resends = 0;
  std::string plan_id;  ///< set when answered
  int replies = 0;
  bool ok = false;      ///< the answer taken was an ok plan
};

struct Stats {
  std::vector<double> latency_ms;
  long plans = 0, revisions = 0, ticks = 0, missed = 0, late_ticks = 0, lost = 0, duplicated = 0,
       repeats = 0, requests = 0, reports = 0, resends = 0, not_ok = 0, stale = 0, write_errors = 0;
  long abandoned = 0, victim_robots = 0, unrecovered = 0, unasked = 0, second_plans = 0;
  double recover_ms = 0;  // the slowest victim robot: kill -> first plan from a survivor
  long triggered = 0, published = 0, failed = 0, skipped = 0;
  double solve_ms = 0;  // sum of the plans' own solve times
  std::map<std::string, long> not_ok_by;  // status: message
  std::map<std::string, long> per_server;  // ok plans by the server that answered
  std::set<int> robots_missed_after_kill;
  Clock::time_point last_missed_after_kill{};
  void Add(const Stats& o) {
    latency_ms.insert(latency_ms.end(), o.latency_ms.begin(), o.latency_ms.end());
    plans += o.plans, revisions += o.revisions, ticks += o.ticks, missed += o.missed;
    late_ticks += o.late_ticks, lost += o.lost, duplicated += o.duplicated, repeats += o.repeats;
    requests += o.requests, reports += o.reports, resends += o.resends, not_ok += o.not_ok;
    stale += o.stale, write_errors += o.write_errors, abandoned += o.abandoned;
    unasked += o.unasked, second_plans += o.second_plans;
    victim_robots += o.victim_robots, unrecovered += o.unrecovered, recover_ms = std::max(recover_ms, o.recover_ms);
    triggered += o.triggered, published += o.published, failed += o.failed;
    skipped += o.skipped, solve_ms += o.solve_ms;
    for (const auto& [k, v] : o.not_ok_by) not_ok_by[k] += v;
    for (const auto& [k, v] : o.per_server) per_server[k] += v;
    robots_missed_after_kill.insert(o.robots_missed_after_kill.begin(), o.robots_missed_after_kill.end());
    last_missed_after_kill = std::max(last_missed_after_kill, o.last_missed_after_kill);
  }
};

class Robot {
 public:
  Robot(const dds::Participant& p, const std::string& id, int index, const Options& o)
      : o_(o), index_(index), rng_(1000 + index) {
    client::ClientOptions co{id};
    co.shared_readers = o.shared_readers;
    co.on_plan = [this](const Shared& m) {
      const auto now = Clock::now();
      std::lock_guard lock(inbox_mutex_);
      inbox_.emplace_back(m, now);
    };
    client_ = std::make_unique<client::Client>(p, co);
    // Robots spread over a corridor: each its own start, so its own plan.
    request_ = testing::PaperRequest();
    request_.start[1] += 0.002 * (index % 100);
    request_.goal[1] += 0.002 * (index % 100);
    request_.solver = "riccati";
    request_.starts = 1;
    request_.initial_guess = o.leg_guess;
    request_.deadline_ms = 1000;
    request_.replan_threshold = o.threshold;
    problem_ = std::make_unique<PlanningProblem>(BuildProblem(request_));
    x_ = problem_->x0;
  }

  client::Client& client() { return *client_; }

  /// The first plan, closed loop (not counted): the robot starts on it.
  bool Start(Clock::time_point deadline) {
    const auto reply = client_->RequestPlanShared(request_, {"", std::chrono::duration_cast<milliseconds>(deadline - Clock::now()), 3});
    {
      std::lock_guard lock(inbox_mutex_);
      inbox_.clear();
    }
    if (!reply->plan.ok()) return false;
    // Robots are spread along their plans (a fleet's episodes do not start in step).
    Follow(reply, index_ % std::max(1, reply->plan.horizon));
    step_ = episode_step_ = local_;
    sigma_ = NoiseSigma(reply->plan.nominal, o_.eps);
    return true;
  }

  /// One control tick `tick` (scheduled at `at`; now is `now`).
  void Tick(int tick, Clock::time_point at, Clock::time_point now, bool measuring, bool after_kill,
            Clock::time_point kill_time) {
    measuring_ = measuring;
    TakeInbox(tick, now);
    tick_now_ = tick;
    const bool late = now - at > period();
    bool missed = late;
    // MPC: the re-solve sent one tick ago is due now. Report mode: a revision due now
    // (started at this tick's step) that has not come.
    for (auto& [id, p] : pending_) {
      if (p.replies == 0 && p.tick == tick) missed = true;
    }
    missed = missed || std::exchange(late_revision_, false);
    if (measuring) {
      ++stats_.ticks;
      stats_.late_ticks += late;
      stats_.missed += missed;
      if (missed && after_kill) {
        stats_.robots_missed_after_kill.insert(index_);
        stats_.last_missed_after_kill = std::max(stats_.last_missed_after_kill, now);
      }
    }
    if (after_kill && !after_kill_) {  // the robots of the killed server: until they recover
      after_kill_ = true;
      victim_robot_ = last_server_ == g_victim;
      kill_time_ = kill_time;
    }
    Resend(now);
    Step(tick, now);
    TakeEvents();
  }

  /// The monitor's events: a replan triggered while measuring must end published or failed.
  void TakeEvents() {
    for (auto& e : client_->TakeEvents()) {
      const std::string key = e.plan_id + "@" + std::to_string(e.to_revision);
      switch (e.kind) {
        case dds::ReplanEventKind::kTriggered:
          if (measuring_) {
            ++stats_.triggered;
            open_replans_.insert(key);
          }
          break;
        case dds::ReplanEventKind::kPublished:
        case dds::ReplanEventKind::kFailed:
          if (open_replans_.erase(key)) ++(e.kind == dds::ReplanEventKind::kPublished ? stats_.published : stats_.failed);
          break;
        case dds::ReplanEventKind::kSkipped:
          stats_.skipped += measuring_;
          break;
      }
    }
  }

  /// After the run: what never came is lost.
  void Finish(Clock::time_point now) {
    TakeInbox(tick_now_ + 1, now);
    TakeEvents();
    for (auto& [id, p] : pending_) {
      if (p.replies > 0 || !counted_.count(id)) continue;
      // MPC, a server killed: a request to it that a newer, answered one superseded was
      // given up, not lost (only the newest is resent).
      if (o_.mode == "mpc" && o_.kill_after_s > 0 && p.sent < answered_up_to_) ++stats_.abandoned;
      else ++stats_.lost;
    }
    stats_.victim_robots += victim_robot_;
    stats_.unrecovered += victim_robot_ && !recovered_;
    // Report mode: a triggered replan the monitor neither published nor failed.
    if (o_.mode == "report") stats_.lost += static_cast<long>(open_replans_.size());
  }

  bool Idle() {
    if (!open_replans_.empty()) TakeEvents();
    if (!open_replans_.empty()) return false;
    std::lock_guard lock(inbox_mutex_);
    for (auto& [id, p] : pending_) {
      if (p.replies == 0 && counted_.count(id)) return false;
    }
    return true;
  }

  Stats& stats() { return stats_; }

 private:
  Clock::duration period() const {
    return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / o_.control_hz));
  }
  int every() const { return std::max(1, static_cast<int>(std::lround(o_.control_hz / o_.rate_hz))); }

  struct Followed {
    Followed(Shared m, const PlanningProblem& p)
        : msg(std::move(m)), policy(msg->plan.nominal, msg->plan.gains, p.u_min, p.u_max) {}
    Shared msg;
    TrackingPolicy policy;
  };

  /// Follows `m` from plan step `local` on.
  void Follow(const Shared& m, int local) {
    cur_ = std::make_unique<Followed>(m, *problem_);
    local_ = local;
  }

  void TakeInbox(int tick, Clock::time_point now) {
    std::vector<std::pair<Shared, Clock::time_point>> in;
    {
      std::lock_guard lock(inbox_mutex_);
      in.swap(inbox_);
    }
    for (auto& [m, at] : in) {
      const bool count = measuring_;
      if (!m->plan.ok() && count) {
        ++stats_.not_ok;
        ++stats_.not_ok_by[std::string(ToString(m->plan.status)) + ": " + m->plan.message.substr(0, 60)];
      }
      // A copy of a plan this robot has (the answer to a resend, a server's takeover
      // republishing the plans of the server it replaces) is a repeat, not a duplicate.
      const std::string key = m->plan.plan_id + "@" + std::to_string(m->plan.revision);
      if (m->plan.ok() && !seen_revisions_.insert(key).second) {
        if (count) ++stats_.repeats;
        continue;
      }
      if (m->plan.ok() && victim_robot_ && !recovered_ && m->server_id != g_victim) {
        recovered_ = true;  // the killed server's robot has a plan from a survivor
        stats_.recover_ms = std::max(stats_.recover_ms, Ms(at - kill_time_));
      }
      if (m->plan.revision == 0) {
        auto it = pending_.find(m->request_id);
        if (it == pending_.end()) {
          if (count) ++stats_.duplicated, ++stats_.unasked;  // a new plan answering nothing pending
          continue;
        }
        Pending& p = it->second;
        ++p.replies;
        // After a busy (or other transient) answer, a resend's plan is the answer, not a
        // second one: busy is not cached by the server.
        if (p.replies > 1 && !p.ok && m->plan.ok()) p.replies = 1;
        if (p.replies > 1) {
          // Copies of the same plan after a resend are repeats; a second plan is a duplicate.
          if (counted_.count(m->request_id)) {
            if (p.resends > 0 && p.plan_id == m->plan.plan_id) ++stats_.repeats;
            else ++stats_.duplicated, ++stats_.second_plans;
          }
          continue;
        }
        p.plan_id = m->plan.plan_id;
        p.ok = m->plan.ok();
        // Report mode: a busy answer to a new plan's request: the robot asks again.
        if (!m->plan.ok() && o_.mode == "report") episode_requested_ = false;
        if (m->plan.ok()) last_server_ = m->server_id;
        answered_up_to_ = std::max(answered_up_to_, p.sent);
        if (counted_.count(m->request_id) && m->plan.ok()) {  // a busy reply is no plan
          ++stats_.plans;
          ++stats_.per_server[m->server_id];
          stats_.latency_ms.push_back(Ms(at - p.sent));
          stats_.solve_ms += m->plan.details.solve_time_ms;
        }
        client_->Forget(m->request_id);
        // The newest answer counts; an older request answered late is not followed.
        if (m->plan.ok() && p.sent >= newest_sent_) {
          newest_sent_ = p.sent;
          const int local = o_.mode == "mpc" ? std::max(0, tick - p.tick) : 0;
          if (local < m->plan.horizon) Follow(m, local);
          if (o_.mode == "report") {  // a new episode: steps count from its start
            step_ = 0;
            episode_requested_ = false;
            report_times_.clear();
          }
        }
      } else {
        // A monitor's revision of the plan followed: from its start step on.
        last_server_ = m->server_id;
        const bool ours = cur_ && m->plan.plan_id == cur_->msg->plan.plan_id;
        const int s = m->plan.start_step;
        if (ours && s >= 0 && s < static_cast<int>(report_times_.size()) && report_times_[s].second) {
          // Latency from the report of the revision's start step; late when that step ran.
          ++stats_.revisions;
          ++stats_.per_server[m->server_id];
          stats_.latency_ms.push_back(Ms(at - report_times_[s].first));
          stats_.solve_ms += m->plan.details.solve_time_ms;
          if (step_ > s) late_revision_ = true;
        }
        if (ours && m->plan.revision > cur_->msg->plan.revision) {
          const int local = step_ - s;
          if (local >= 0 && local < m->plan.horizon) Follow(m, local);
        }
      }
    }
    (void)tick;
    // Forget old answered entries (bounded memory).
    for (auto it = pending_.begin(); it != pending_.end();) {
      if (it->second.replies > 0 && now - it->second.sent > std::chrono::seconds(5)) {
        counted_.erase(it->first);
        it = pending_.erase(it);
      } else {
        ++it;
      }
    }
  }

  void Resend(Clock::time_point now) {
    if (o_.resend_ms <= 0) return;
    for (auto& [id, p] : pending_) {
      // MPC: only the newest request is worth an answer; older ones are not resent.
      if (p.replies > 0 || (o_.mode == "mpc" && p.sent < newest_request_)) continue;
      if (now - p.sent > milliseconds(o_.resend_ms) * (p.resends + 1)) {
        auto r = requests_.find(id);
        if (r == requests_.end()) continue;
        client_->Send(r->second, id);
        ++p.resends;
        ++stats_.resends;
      }
    }
  }

  Eigen::VectorXd Noise() {
    Eigen::VectorXd w(x_.size());
    for (Eigen::Index i = 0; i < w.size(); ++i) w(i) = normal_(rng_);
    return w;
  }

  /// Applies the control of the plan followed, steps the model, then reports or re-solves.
  void Step(int tick, Clock::time_point now) {
    tick_now_ = tick;
    const Plan& p = cur_->msg->plan;
    if (local_ >= p.horizon) {  // the plan is used up (report mode): a new episode
      NewEpisode(tick, now);
      return;
    }
    const Eigen::VectorXd u = cur_->policy.Control(local_, x_);
    Eigen::VectorXd next(x_.size());
    problem_->model->Step(problem_->dt, x_, u, next);
    x_ = next + sigma_ * Noise();
    ++local_;
    ++step_;
    ++episode_step_;
    if ((tick + 1) % every() != 0) return;
    if (o_.mode == "mpc") {
      if (episode_step_ >= problem_->K) {  // shuttle back: the goal becomes the start
        std::swap(request_.start, request_.goal);
        episode_step_ = 0;
      }
      Request r = request_;
      r.start.assign(x_.data(), x_.data() + x_.size());
      // Warm start: the plan followed, shifted to the present, its last stage repeated.
      const Plan& f = cur_->msg->plan;
      WarmStart w;
      w.states.push_back(r.start);
      for (int t = 1; t <= r.horizon; ++t) {
        const int c = std::min(f.horizon, local_ + t);
        w.states.emplace_back(f.nominal.states.col(c).data(), f.nominal.states.col(c).data() + f.nx);
      }
      for (int t = 0; t < r.horizon; ++t) {
        const int c = std::min(f.horizon - 1, local_ + t);
        w.controls.emplace_back(f.nominal.controls.col(c).data(), f.nominal.controls.col(c).data() + f.nu);
      }
      if (episode_step_ == 0) w = WarmStart{};  // a new leg: cold
      if (!w.states.empty()) r.warm_start = std::move(w);
      SendRequest(r, tick + 1, now);
    } else {
      const double error = (x_ - p.nominal.states.col(local_)).norm();
      if (static_cast<int>(report_times_.size()) <= step_) report_times_.resize(step_ + 1);
      report_times_[step_] = {Clock::now(), measuring_};
      client_->Report({"", p.plan_id, p.revision, step_, x_, error});
      if (measuring_) ++stats_.reports;
    }
  }

  void NewEpisode(int tick, Clock::time_point now) {
    if (std::exchange(episode_requested_, true)) return;  // asked already: the robot holds
    std::swap(request_.start, request_.goal);
    Request r = request_;
    r.start.assign(x_.data(), x_.data() + x_.size());
    SendRequest(r, tick + 1, now);
  }

  void SendRequest(const Request& r, int due_tick, Clock::time_point now) {
    const std::string id = client_->Send(r);
    Pending p;
    p.sent = now;
    p.tick = due_tick;
    pending_[id] = p;
    newest_request_ = now;
    requests_[id] = r;
    if (requests_.size() > 64) requests_.erase(requests_.begin());  // only recent ones are resent
    if (measuring_) {
      counted_.insert(id);
      ++stats_.requests;
    }
  }

  const Options& o_;
  int index_;
  std::unique_ptr<client::Client> client_;
  Request request_;
  std::unique_ptr<PlanningProblem> problem_;
  std::unique_ptr<Followed> cur_;
  int local_ = 0, step_ = 0, episode_step_ = 0, tick_now_ = 0;
  Eigen::VectorXd x_;
  double sigma_ = 0;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_;
  bool measuring_ = false;
  Clock::time_point newest_sent_{}, newest_request_{};
  std::mutex inbox_mutex_;
  std::vector<std::pair<Shared, Clock::time_point>> inbox_;
  std::map<std::string, Pending> pending_;
  std::map<std::string, Request> requests_;
  std::set<std::string> counted_;  // sent while measuring
  std::set<std::string> seen_revisions_, open_replans_;
  std::vector<std::pair<Clock::time_point, bool>> report_times_;  // per step: sent, while measuring
  bool late_revision_ = false, episode_requested_ = false;
  bool after_kill_ = false, victim_robot_ = false, recovered_ = false;
  std::string last_server_;
  Clock::time_point kill_time_{}, answered_up_to_{};
  Stats stats_;
};

// --- one run ---------------------------------------------------------------------------

struct Result {
  int robots = 0;
  double plans_per_s = 0, offered_per_s = 0, wall_s = 0;
  Stats stats;
  std::vector<ServerCpu> server_cpu;  // per server over the measured window
  double robots_cpu_s = 0;
  long robots_rss_kb = 0;
  double discovery_s = 0, kill_recover_ms = -1;
  int kill_missed_robots = 0;
  bool ok = true;
  std::string broke;  // which bound broke, empty if none
  std::vector<std::string> died;  // servers that ended by themselves
};

double UsableCores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0) return std::thread::hardware_concurrency();
  return CPU_COUNT(&set);
}

Result RunFleet(const Options& o, int domain, int n, int run) {
  Result res;
  res.robots = n;
  Servers servers;
  StartServers(o, domain, run, servers);
  dds::Participant participant({domain, o.dds_config});
  std::vector<std::unique_ptr<Robot>> robots;
  const auto t_disc = Clock::now();
  for (int i = 0; i < n; ++i) {
    robots.push_back(std::make_unique<Robot>(
        participant, "fleet-" + std::to_string(getpid()) + "-" + std::to_string(run) + "-" + std::to_string(i), i, o));
  }
  for (auto& r : robots) {
    if (g_interrupted) throw std::runtime_error("interrupted");
    if (!r->client().WaitForServer(std::chrono::seconds(60)) ||
        !testing::WaitLive(r->client(), servers.ids, milliseconds(60000))) {
      throw std::runtime_error("the robots do not see the " + std::to_string(o.servers) + " server(s) in domain " +
                               std::to_string(domain) + " (see " + o.log_dir + "/fleet_bench_*.log)");
    }
  }
  // First plans, a few robots at a time (closed loop, not measured).
  {
    std::atomic<int> next{0}, failed{0};
    std::vector<std::thread> ts;
    for (int t = 0; t < 8; ++t) {
      ts.emplace_back([&] {
        for (int i; (i = next++) < n && !g_interrupted;) {
          try {
            if (!robots[i]->Start(Clock::now() + std::chrono::seconds(30))) ++failed;
          } catch (const std::exception& e) {
            std::fprintf(stderr, "fleet_bench: robot %d, first plan: %s\n", i, e.what());
            ++failed;
          }
        }
      });
    }
    for (auto& t : ts) t.join();
    if (failed) throw std::runtime_error(std::to_string(failed.load()) + " robots got no first plan");
  }
  res.discovery_s = Seconds(Clock::now() - t_disc);
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / o.control_hz));
  const int warm_ticks = static_cast<int>(std::lround(o.warmup_s * o.control_hz));
  const int run_ticks = static_cast<int>(std::lround(o.seconds * o.control_hz));
  const auto t0 = Clock::now() + milliseconds(100);
  const auto measure_start = t0 + warm_ticks * period;
  const auto measure_end = measure_start + run_ticks * period;
  const auto kill_time = o.kill_after_s > 0 ? measure_start + std::chrono::duration_cast<Clock::duration>(
                                                                  std::chrono::duration<double>(o.kill_after_s))
                                            : Clock::time_point::max();
  std::vector<ServerCpu> cpu0(servers.procs.size());
  double self0 = 0;
  std::atomic<bool> measuring{false}, killed{false};
  std::vector<std::thread> threads;
  const int nt = std::max(1, std::min(o.threads, n));
  for (int t = 0; t < nt; ++t) {
    threads.emplace_back([&, t] {
      // Robot i ticks at t0 + (tick + i / n) * period: ticks spread over the period.
      for (int tick = 0; tick < warm_ticks + run_ticks && !g_interrupted; ++tick) {
        for (int i = t; i < n; i += nt) {
          const auto at = t0 + tick * period + (period * i) / n;
          std::this_thread::sleep_until(at);
          const auto now = Clock::now();
          try {
            robots[i]->Tick(tick, at, now, tick >= warm_ticks, now >= kill_time, kill_time);
          } catch (const std::exception& e) {
            // A write that timed out (its readers did not acknowledge within max_blocking):
            // counted, and what it carried counts as lost when no resend recovers it.
            robots[i]->stats().write_errors++;
            if (robots[i]->stats().write_errors == 1) std::fprintf(stderr, "fleet_bench: robot %d: %s\n", i, e.what());
          }
        }
      }
    });
  }
  // Window bookkeeping on this thread: CPU at the start and end of the measured window.
  std::this_thread::sleep_until(measure_start);
  for (size_t s = 0; s < servers.procs.size(); ++s) cpu0[s] = SampleServer(servers.procs[s]->pid());
  self0 = SelfCpu();
  measuring = true;
  std::vector<ServerCpu> cpu1 = cpu0;
  bool sampled = false;
  g_victim = servers.ids[0];
  if (o.kill_after_s > 0 && servers.procs.size() > 1) {
    std::this_thread::sleep_until(kill_time);
    // The victim's CPU up to the kill; then SIGKILL (and reaped).
    cpu1[0] = SampleServer(servers.procs[0]->pid());
    servers.procs[0].reset();
    killed = true;
  }
  std::this_thread::sleep_until(measure_end);
  for (size_t s = 0; s < servers.procs.size(); ++s) {
    if (!servers.procs[s]) continue;
    if (const auto status = servers.procs[s]->Wait(milliseconds(0))) {  // not killed by us
      res.died.push_back(servers.ids[s] + " (exit status " + std::to_string(*status) + ", see " + o.log_dir +
                         "/fleet_bench_" + servers.ids[s] + ".log)");
      cpu1[s] = cpu0[s];
      continue;
    }
    cpu1[s] = SampleServer(servers.procs[s]->pid());
  }
  const double self1 = SelfCpu();
  sampled = true;
  (void)sampled;
  for (auto& t : threads) t.join();
  res.wall_s = Seconds(measure_end - measure_start);
  // Replies still on their way: wait for them (bounded), then count what never came.
  const auto grace = Clock::now() + std::chrono::seconds(5);
  while (Clock::now() < grace &&
         !std::all_of(robots.begin(), robots.end(), [](auto& r) { return r->Idle(); })) {
    std::this_thread::sleep_for(milliseconds(20));
  }
  std::this_thread::sleep_for(milliseconds(200));  // late duplicates, last events
  for (auto& r : robots) {
    r->Finish(Clock::now());
    res.stats.Add(r->stats());
  }
  for (size_t s = 0; s < cpu0.size(); ++s) res.server_cpu.push_back(cpu1[s] - cpu0[s]);
  res.robots_cpu_s = self1 - self0;
  res.robots_rss_kb = RssKb(getpid());
  const long plans = res.stats.plans + res.stats.revisions;
  res.plans_per_s = static_cast<double>(plans) / res.wall_s;
  res.offered_per_s = static_cast<double>(o.mode == "mpc" ? res.stats.requests : res.stats.triggered) / res.wall_s;
  if (o.kill_after_s > 0) {
    res.kill_missed_robots = static_cast<int>(res.stats.robots_missed_after_kill.size());
    res.kill_recover_ms = res.stats.unrecovered ? -1 : res.stats.recover_ms;
  }
  const double p99 = Pct(res.stats.latency_ms, 99);
  const double missed_pct = res.stats.ticks ? 100.0 * res.stats.missed / res.stats.ticks : 0;
  if (res.stats.lost || res.stats.duplicated) res.broke = "lost/duplicated";
  else if (res.stats.write_errors) res.broke = "writes timed out";
  else if (res.stats.not_ok * 100 > res.stats.requests) res.broke = "replies not ok (busy)";
  else if (o.kill_after_s <= 0 && p99 > o.p99_ms) res.broke = "p99";
  else if (o.kill_after_s <= 0 && missed_pct > o.max_missed_pct) res.broke = "missed";
  else if (o.mode == "mpc" && res.plans_per_s < 0.95 * res.offered_per_s) res.broke = "throughput";
  if (!res.died.empty()) res.broke = "a server died";
  res.ok = res.stats.lost == 0 && res.stats.duplicated == 0 && res.died.empty();
  robots.clear();  // the clients go before the servers are stopped
  servers.Stop();
  return res;
}

void PrintHeader(const Options& o) {
  std::printf("| robots | plans/s | p50 ms | p99 ms | max ms | missed ticks | lost | dup | server CPU ms/plan "
              "(solve + DDS + rest) | robots CPU ms/plan | server RSS MB | robots RSS MB | CPU efficiency |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  (void)o;
}

void PrintRow(const Result& r, const Options& o) {
  const Stats& s = r.stats;
  const double plans = std::max(1.0, static_cast<double>(s.plans + s.revisions));
  ServerCpu sum;
  long rss = 0;
  std::string rss_each;
  for (const auto& c : r.server_cpu) {
    sum.dds += c.dds, sum.solver += c.solver, sum.other += c.other, sum.workers += c.workers;
    rss += c.rss_kb;
    rss_each += (rss_each.empty() ? "" : "+") + std::to_string(c.rss_kb / 1024);
  }
  const double solve = s.solve_ms / plans;                         // the plans' own solve time
  const double server_ms = 1e3 * sum.total() / plans;
  const double dds = 1e3 * sum.dds / plans;
  const double rest = std::max(0.0, server_ms - solve - dds);     // solver threads beyond the solve, main, monitor
  const double robots_ms = 1e3 * r.robots_cpu_s / plans;
  // CPU efficiency: plans/s against what the cores allow at this CPU per plan (server and robots).
  const double allowed = UsableCores() / ((server_ms + robots_ms) / 1e3);
  std::printf("| %6d | %7.0f | %6.2f | %6.2f | %6.1f | %ld of %ld (%.2f %%) | %ld | %ld | %.3f (%.3f + %.3f + %.3f) | %.3f | %s | %.0f | %.0f %% |\n",
              r.robots, r.plans_per_s, Pct(s.latency_ms, 50), Pct(s.latency_ms, 99), Pct(s.latency_ms, 100),
              s.missed, s.ticks, s.ticks ? 100.0 * s.missed / s.ticks : 0.0, s.lost, s.duplicated, server_ms,
              solve, dds, rest, robots_ms, rss_each.c_str(), r.robots_rss_kb / 1024.0,
              100.0 * r.plans_per_s / allowed);
  (void)o;
  std::fflush(stdout);
}

std::string Summary(const Result& r, const Options& o) {
  const Stats& s = r.stats;
  const double plans = std::max(1.0, static_cast<double>(s.plans + s.revisions));
  double server = 0, solve = s.solve_ms / plans, dds = 0;
  long rss = 0;
  for (const auto& c : r.server_cpu) server += c.total(), dds += c.dds, rss += c.rss_kb;
  const double server_ms = 1e3 * server / plans, robots_ms = 1e3 * r.robots_cpu_s / plans;
  const double eff = r.plans_per_s * (server_ms + robots_ms) / 1e3 / UsableCores();
  char buf[1024];
  std::snprintf(buf, sizeof buf,
                "fleet: mode=%s robots=%d servers=%d rate_hz=%g plans_per_s=%.1f p50_ms=%.3f p99_ms=%.3f "
                "max_ms=%.3f ticks=%ld missed=%ld lost=%ld duplicated=%ld duplicated_unasked=%ld duplicated_second=%ld repeats=%ld resends=%ld not_ok=%ld write_errors=%ld "
                "server_cpu_ms_per_plan=%.4f solve_ms_per_plan=%.4f dds_ms_per_plan=%.4f robots_cpu_ms_per_plan=%.4f "
                "server_rss_kb=%ld robots_rss_kb=%ld cpu_efficiency=%.3f kill_missed_robots=%d kill_recover_ms=%.0f ok=%d",
                o.mode.c_str(), r.robots, o.servers, o.rate_hz, r.plans_per_s, Pct(s.latency_ms, 50),
                Pct(s.latency_ms, 99), Pct(s.latency_ms, 100), s.ticks, s.missed, s.lost, s.duplicated, s.unasked,
                s.second_plans, s.repeats,
                s.resends, s.not_ok, s.write_errors, server_ms, solve, 1e3 * dds / plans, robots_ms, rss, r.robots_rss_kb, eff,
                r.kill_missed_robots, r.kill_recover_ms, r.ok ? 1 : 0);
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"fleet_bench: N simulated robots on their plans at a replanning rate (docs/benchmarks.md)"};
  app.add_option("--robots", o.robots, "fleet size; 0 or left out: ramp (--ramp) until a bound breaks")->check(CLI::Range(0, 20000));
  app.add_option("--ramp", o.ramp, "fleet sizes of the ramp")->delimiter(',');
  app.add_option("--rate-hz", o.rate_hz, "reports (report) or re-solves (mpc) per robot per second")->check(CLI::Range(0.1, 100.0));
  app.add_option("--control-hz", o.control_hz, "control ticks per robot per second (one plan step each)")->check(CLI::Range(0.1, 100.0));
  app.add_option("--seconds", o.seconds, "measured seconds per fleet size")->check(CLI::Range(0.5, 3600.0));
  app.add_option("--warmup-s", o.warmup_s, "unmeasured seconds before")->check(CLI::Range(0.0, 600.0));
  app.add_option("--mode", o.mode, "report: tracking reports, the monitor replans; mpc: receding-horizon re-solves")
      ->check(CLI::IsMember({"report", "mpc"}));
  app.add_option("--servers", o.servers, "tlqr_server processes started")->check(CLI::Range(1, 8));
  app.add_option("--kill-after-s", o.kill_after_s, "SIGKILL the first server this long into the measured window (needs --servers >= 2)");
  app.add_option("--threads", o.threads, "robot threads in this process")->check(CLI::Range(1, 64));
  app.add_option("--domain", o.domain, "DDS domain id (default: a free one of the test pool)")->check(CLI::Range(0, 232));
  app.add_option("--dds-config", o.dds_config, "Cyclone DDS XML (default: the programs' built-in loopback)");
  app.add_option("--eps", o.eps, "noise level (sigma = eps * max ||u^o||)")->check(CLI::Range(0.0, 1.0));
  app.add_option("--leg-guess", o.leg_guess,
                 "initial_guess of each leg's cold first request: auto (the default search) or one solve "
                 "from interpolate, zero, random")
      ->check(CLI::IsMember({"auto", "interpolate", "zero", "random"}));
  app.add_option("--threshold", o.threshold, "replan threshold of the robots' requests (report mode)");
  app.add_option("--resend-ms", o.resend_ms, "resend an unanswered request (same id) after this long; 0 = never");
  app.add_option("--lease-ms", o.lease_ms, "the servers' liveliness lease");
  app.add_option("--p99-ms", o.p99_ms, "ramp bound: p99 latency request (report) -> accepted plan");
  app.add_option("--max-missed-pct", o.max_missed_pct, "ramp bound: missed control deadlines, % of ticks");
  app.add_option("--server", o.server, "tlqr_server binary");
  app.add_option("--server-arg", o.server_args, "extra tlqr_server flag (repeatable, e.g. --server-arg=--workers=1)");
  app.add_option("--shared-readers", o.shared_readers,
                 "the robots' clients share one plan reader per process (ClientOptions::shared_readers)");
  app.add_option("--log-dir", o.log_dir, "where the servers' logs go");
  CLI11_PARSE(app, argc, argv);
  if (o.kill_after_s > 0 && o.servers < 2) {
    std::fprintf(stderr, "fleet_bench: --kill-after-s needs --servers 2 or more (a survivor)\n");
    return 2;
  }
  if (o.kill_after_s >= o.seconds) {
    std::fprintf(stderr, "fleet_bench: --kill-after-s must be less than --seconds\n");
    return 2;
  }
  unsetenv("CYCLONEDDS_URI");
  struct sigaction sa{};
  sa.sa_handler = OnSignal;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  std::optional<testing::DdsDomain> pool_domain;
  int domain = o.domain;
  try {
    if (domain < 0) {
      pool_domain.emplace();
      domain = pool_domain->id();
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fleet_bench: %s\n", e.what());
    return 2;
  }
  std::printf("fleet_bench: mode %s, %g Hz per robot, control %g Hz, %g s measured per size, %d server(s), "
              "domain %d, %.0f usable cores, K = 20 car, riccati, eps %g, shared readers %s, legs start "
              "with initial_guess %s\n\n",
              o.mode.c_str(), o.rate_hz, o.control_hz, o.seconds, o.servers, domain, UsableCores(), o.eps,
              o.shared_readers ? "on" : "off", o.leg_guess.c_str());
  std::vector<int> sizes = o.robots > 0 ? std::vector<int>{o.robots} : o.ramp;
  PrintHeader(o);
  Result last;
  int largest_ok = 0;
  bool any = false;
  for (size_t i = 0; i < sizes.size() && !g_interrupted; ++i) {
    try {
      last = RunFleet(o, domain, sizes[i], static_cast<int>(i));
      any = true;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "fleet_bench: %d robots: %s\n", sizes[i], e.what());
      return 2;
    }
    PrintRow(last, o);
    for (const auto& d : last.died) std::fprintf(stderr, "fleet_bench: server %s ended during the run\n", d.c_str());
    for (const auto& [k, v] : last.stats.not_ok_by) std::fprintf(stderr, "  not ok: %ld x %s\n", v, k.c_str());
    if (o.servers > 1) {
      std::printf("  plans per server:");
      for (const auto& [k, v] : last.stats.per_server) std::printf(" %s %ld", k.c_str(), v);
      std::printf("\n");
    }
    if (!last.ok) break;
    if (o.kill_after_s > 0) {
      std::printf("kill: %ld robots were the killed server's; %d of %d robots missed a deadline after the kill; "
                  "the last of the killed server's robots got a plan from a survivor %.0f ms after it "
                  "(%ld never did); %ld superseded requests to it given up\n",
                  last.stats.victim_robots, last.kill_missed_robots, last.robots, last.kill_recover_ms,
                  last.stats.unrecovered, last.stats.abandoned);
    }
    if (!last.broke.empty()) {
      std::printf("\nbound broken at %d robots: %s\n", last.robots, last.broke.c_str());
      break;
    }
    largest_ok = last.robots;
  }
  if (g_interrupted) {
    std::fprintf(stderr, "fleet_bench: interrupted; servers stopped\n");
    return 130;
  }
  if (!any) return 2;
  if (o.robots == 0) std::printf("largest fleet within the bounds: %d robots\n", largest_ok);
  std::printf("%s\n", Summary(last, o).c_str());
  return last.ok ? 0 : 1;
}
