// service_bench: end-to-end plan latency over DDS (K = 20 and K = 1000), throughput with 1, 2
// and 8 concurrent clients, and replan reaction time, each beside the raw DDS round trip of
// the same samples (request out, plan of the same size back) measured in the same run
// against a pong process. Starts its own tlqr_server and pong (and stops only those).
//
//   service_bench [--domain 199] [--workers 2] [--k20 200] [--k1000 20] [--seconds 3]
//                 [--rounds 5] [--server-arg=--solver-nice=0 ...]   (A/B runs of a server setting)
//
// Two raw round trips per row: back to back ("raw rtt"), and after the DDS path has been idle
// as long as it is during the row's median solve ("raw idle": the ping waits that long before
// each round). A service request always finds the path idle for its solve, and on some
// machines (this 2-core VM) a round trip after an idle gap costs several times a back-to-back
// one, so "raw idle" is the transport's share of the overhead.
//
// Throughput: the 1- and 2-client points alternate in --rounds windows of --seconds/--rounds
// each, and the speed-up is the median of the rounds' ratios (with their range), so that the
// machine's drift between two points does not read as scaling. The clients (8, one DDS
// participant) are made and have had a plan each before the first window. Beside each point:
// the CPU time per plan of the server process and of this (the clients') process, and the
// throughput the machine's cores would allow at that CPU per plan ("CPU bound"): when the
// 2-client point is near it, the speed-up is limited by the cores that clients and server
// share here, not by waiting.
//
// The one-start row is measured twice: with the default client (it blocks until the reply
// comes) and with one that polls for 0.3 ms first (ClientOptions::busy_wait).
//
// DDS configuration: CYCLONEDDS_URI if set, else the built-in loopback configuration.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <thread>

#include <sched.h>
#include <time.h>

#include "tlqr/client/client.hpp"
#include "tlqr/dds/mapping.hpp"
#include "tlqr/dds/topics.hpp"
#include "tlqr/process/process.hpp"
#include "tlqr/runtime/heap.hpp"

namespace {

using namespace tlqr;
using client::Clock;
using Ms = std::chrono::duration<double, std::milli>;

constexpr const char* kPing = "tlqr_bench/ping";
constexpr const char* kPong = "tlqr_bench/pong";
constexpr const char* kSetup = "tlqr_bench/setup";

double Pct(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p / 100 * v.size()))];
}

/// The median (the mean of the middle two for an even count).
double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : (v[m - 1] + v[m]) / 2;
}

Request Car(int K) {
  Request r;
  r.model = "car";
  r.start = {-1.5, 0.5, 0};
  r.goal = {-0.5, 1.0, 0};
  r.horizon = K;
  r.dt = 14.0 / K;
  r.deadline_ms = 120000;  // a loaded machine must not turn the K=1000 solves into timeouts
  return r;
}

// The pong side: answers each ping (a PlanRequest) with the plan it was given on kSetup.
int RunPong(const dds::DomainOptions& domain) {
  dds::Participant p(domain);
  dds::Topic<tlqr_idl_PlanRequest> ping_topic(p, kPing);
  dds::Topic<tlqr_idl_Plan> pong_topic(p, kPong), setup_topic(p, kSetup);
  dds::Reader<tlqr_idl_PlanRequest> pings(p, ping_topic, dds::qos::RequestReader());
  dds::Reader<tlqr_idl_Plan> setup(p, setup_topic, dds::qos::PlanReader());
  dds::Writer<tlqr_idl_Plan> pongs(p, pong_topic, dds::qos::PlanWriter());
  dds::WaitSet ws(p);
  ws.Attach(pings.read_condition(), 1);
  ws.Attach(setup.read_condition(), 2);
  dds::PlanMessage answer;
  for (;;) {
    ws.WaitForever();
    setup.Take([&](const tlqr_idl_Plan& s, const dds_sample_info_t&) { answer = dds::ToPlanMessage(s); });
    pings.Take([&](const tlqr_idl_PlanRequest& s, const dds_sample_info_t&) {
      const dds::RequestMessage m = dds::ToRequestMessage(s);
      answer.client_id = m.client_id;
      answer.request_id = m.request_id;
      pongs.Write(dds::PlanSample(answer).get());
    });
  }
}

// The ping side of the raw round trip.
class RawRoundTrip {
 public:
  explicit RawRoundTrip(const dds::Participant& p)
      : ping_topic_(p, kPing), pong_topic_(p, kPong), setup_topic_(p, kSetup),
        pings_(p, ping_topic_, dds::qos::RequestWriter()),
        setup_(p, setup_topic_, dds::qos::PlanWriter()),
        pongs_(p, pong_topic_, dds::qos::PlanReader()), ws_(p) {
    ws_.Attach(pongs_.read_condition(), 1);
    if (!pings_.WaitForReaders(1, std::chrono::seconds(20)) || !pongs_.WaitForWriters(1, std::chrono::seconds(20))) {
      throw std::runtime_error("pong process not found");
    }
  }
  /// Round trips of `request` out and `plan` back, in ms.
  /// `idle_ms` > 0: each round starts after the ping side has waited that long.
  std::vector<double> Measure(const Request& request, const dds::PlanMessage& plan, int n,
                              double idle_ms = 0) {
    setup_.Write(dds::PlanSample(plan).get());
    setup_.WaitForAcks(std::chrono::seconds(5));
    std::vector<double> out;
    for (int i = -3; i < n; ++i) {  // 3 warm-up rounds
      if (idle_ms > 0) std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(idle_ms));
      const std::string id = "ping-" + std::to_string(seq_++);
      const auto t0 = Clock::now();
      pings_.Write(dds::RequestSample({"bench", id, request}).get());
      bool got = false;
      while (!got) {
        if (ws_.Wait(std::chrono::seconds(5)).empty()) throw std::runtime_error("pong lost");
        pongs_.Take([&](const tlqr_idl_Plan& s, const dds_sample_info_t&) {
          got |= dds::ToPlanMessage(s).request_id == id;
        });
      }
      if (i >= 0) out.push_back(Ms(Clock::now() - t0).count());
    }
    return out;
  }

 private:
  dds::Topic<tlqr_idl_PlanRequest> ping_topic_;
  dds::Topic<tlqr_idl_Plan> pong_topic_, setup_topic_;
  dds::Writer<tlqr_idl_PlanRequest> pings_;
  dds::Writer<tlqr_idl_Plan> setup_;
  dds::Reader<tlqr_idl_Plan> pongs_;
  dds::WaitSet ws_;
  int seq_ = 0;
};

struct Latency {
  std::vector<double> e2e, solve, overhead;
  dds::PlanMessage last;
};

Latency MeasurePlans(client::Client& c, const Request& r, int n) {
  Latency l;
  for (int i = -2; i < n; ++i) {  // 2 warm-up requests
    const auto t0 = Clock::now();
    auto reply = c.RequestPlanShared(r);  // the plan in hand, not a copy of it (client.hpp)
    const double e2e = Ms(Clock::now() - t0).count();
    l.last = *reply;  // copying it, and freeing the previous plan, are the bench's
    if (!l.last.plan.ok()) throw std::runtime_error("plan failed: " + l.last.plan.message);
    if (i < 0) continue;
    l.e2e.push_back(e2e);
    l.solve.push_back(l.last.plan.details.solve_time_ms);
    l.overhead.push_back(e2e - l.last.plan.details.solve_time_ms);
  }
  return l;
}

using Clients = std::vector<std::unique_ptr<client::Client>>;

/// Clients that found the server and got one plan each: a new client's first request can wait
/// for the server's plan writer to match its reader, which is discovery, not throughput.
Clients ReadyClients(const dds::Participant& p, int n) {
  Clients cs;
  for (int i = 0; i < n; ++i) cs.push_back(std::make_unique<client::Client>(p));
  for (auto& c : cs) {
    if (!c->WaitForServer(std::chrono::seconds(10)) || !c->RequestPlan(Car(20)).plan.ok()) {
      throw std::runtime_error("a throughput client got no plan");
    }
  }
  return cs;
}

/// CPU seconds (user + system, all threads) that process `pid` has used so far.
double CpuSeconds(pid_t pid) {
  clockid_t clock;
  timespec ts{};
  if (clock_getcpuclockid(pid, &clock) != 0 || clock_gettime(clock, &ts) != 0) return 0;
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

/// The cores this process may run on (its affinity: `taskset -c 1 service_bench` has one).
double UsableCores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0) return std::thread::hardware_concurrency();
  return CPU_COUNT(&set);
}

/// A throughput point, summed over its windows.
struct Point {
  std::vector<double> rates;  // plans/s per window
  long plans = 0;
  double server_cpu = 0, client_cpu = 0;  // s
  double ServerMsPerPlan() const { return plans ? 1e3 * server_cpu / static_cast<double>(plans) : 0; }
  double ClientMsPerPlan() const { return plans ? 1e3 * client_cpu / static_cast<double>(plans) : 0; }
};

/// Plans per second of the first `clients` of `cs`, each asking again when answered; the
/// window's plans and CPU time go to `point`.
double Throughput(const Clients& cs, int clients, double seconds, pid_t server, Point& point) {
  const double server0 = CpuSeconds(server), client0 = CpuSeconds(getpid());
  std::atomic<long> done{0};
  const auto end = Clock::now() + std::chrono::duration<double>(seconds);
  std::vector<std::thread> threads;
  const auto t0 = Clock::now();
  for (int i = 0; i < clients; ++i) {
    threads.emplace_back([&, cl = cs[i].get()] {
      while (Clock::now() < end) done += cl->RequestPlanShared(Car(20))->plan.ok();
    });
  }
  for (auto& t : threads) t.join();
  const double rate = done / std::chrono::duration<double>(Clock::now() - t0).count();
  point.rates.push_back(rate);
  point.plans += done;
  point.server_cpu += CpuSeconds(server) - server0;
  point.client_cpu += CpuSeconds(getpid()) - client0;
  return rate;
}

struct Reaction {
  std::vector<double> reaction, solve;
};

Reaction MeasureReplans(client::Client& c, int n) {
  Reaction out;
  dds::PlanMessage cur = c.RequestPlan(Car(20));
  for (int i = 0; i < n; ++i) {
    const int step = cur.plan.start_step;
    Eigen::VectorXd x = cur.plan.nominal.states.col(0);
    x(0) += 0.5;  // far off the plan: above any threshold
    const auto t0 = Clock::now();
    c.Report({"", cur.plan.plan_id, cur.plan.revision, step, x, 0.5});
    auto next = c.WaitRevision(cur.plan.plan_id, cur.plan.revision, Clock::now() + std::chrono::seconds(10));
    if (!next) throw std::runtime_error("no replan");
    out.reaction.push_back(Ms(Clock::now() - t0).count());
    out.solve.push_back(next->plan.details.solve_time_ms);
    cur = *next;
  }
  return out;
}

void Row(const char* what, const std::vector<double>& e2e, const std::vector<double>& solve,
         const std::vector<double>& over, const std::vector<double>& raw,
         const std::vector<double>& raw_idle, const char* target) {
  std::printf("| %-22s | %5zu | %8.3f | %8.3f | %8.3f | %8.3f | %8.3f | %8.3f | %8.3f | %-26s |\n", what,
              e2e.size(), Pct(e2e, 50), Pct(e2e, 99), Pct(solve, 50), Pct(over, 50), Pct(over, 99),
              Pct(raw, 50), Pct(raw_idle, 50), target);
}

}  // namespace

int main(int argc, char** argv) {
  // As tlqr_client does (runtime/heap.hpp): received plans land on resident pages.
  runtime::KeepFreedMemory();
  dds::DomainOptions domain{199, ""};
  int workers = 2, n20 = 200, n1000 = 20, replans = 30, rounds = 5;
  double seconds = 3;
  bool pong = false;
  std::string server = TLQR_SERVER_EXE;
  std::vector<std::string> server_extra;
  CLI::App app{"service_bench: DDS service latency, throughput, replan reaction"};
  app.add_option("--domain", domain.domain, "DDS domain id");
  app.add_option("--dds-config", domain.config_file, "Cyclone DDS XML");
  app.add_option("--workers", workers, "server solver processes");
  app.add_option("--k20", n20, "requests at K=20");
  app.add_option("--k1000", n1000, "requests at K=1000");
  app.add_option("--replans", replans, "replans measured");
  app.add_option("--seconds", seconds, "per throughput point");
  app.add_option("--rounds", rounds, "alternating 1- and 2-client windows")->check(CLI::Range(1, 100));
  app.add_option("--server", server, "tlqr_server binary");
  app.add_option("--server-arg", server_extra, "extra tlqr_server argument (repeatable)");
  app.add_flag("--pong", pong)->group("");
  CLI11_PARSE(app, argc, argv);
  if (pong) return RunPong(domain);
  try {
    std::vector<std::string> dds_args{"--domain", std::to_string(domain.domain)};
    if (!domain.config_file.empty()) dds_args.insert(dds_args.end(), {"--dds-config", domain.config_file});
    std::vector<std::string> sargs{server, "--workers", std::to_string(workers), "--replan-cooldown-ms", "0",
                                   "--log-level", "warn"};
    sargs.insert(sargs.end(), dds_args.begin(), dds_args.end());
    sargs.insert(sargs.end(), server_extra.begin(), server_extra.end());
    testing::Process srv(sargs, "/tmp/service_bench_server.log");
    std::vector<std::string> pargs{"/proc/self/exe", "--pong"};
    pargs.insert(pargs.end(), dds_args.begin(), dds_args.end());
    testing::Process pong_proc(pargs, "/tmp/service_bench_pong.log");
    dds::Participant p(domain);
    client::Client c(p);
    if (!c.WaitForServer(std::chrono::seconds(20))) throw std::runtime_error("server not found");
    RawRoundTrip raw(p);
    std::printf("service_bench: %d solver workers, %u cores (%.0f usable), dds config %s\n\n", workers,
                std::thread::hardware_concurrency(), UsableCores(), p.config_source().c_str());
    std::printf("| %-22s | %5s | %8s | %8s | %8s | %8s | %8s | %8s | %8s | %-26s |\n", "plan latency (ms)", "n",
                "e2e p50", "e2e p99", "solve", "ovh p50", "ovh p99", "raw rtt", "raw idle",
                "target (ovh = e2e-solve)");
    std::printf("|%s|\n", std::string(141, '-').c_str());
    // Back to back, and after an idle gap as long as the row's median solve.
    auto raw_pair = [&](const Request& r, const Latency& l, int n) {
      return std::pair{raw.Measure(r, l.last, n), raw.Measure(r, l.last, n, Pct(l.solve, 50))};
    };
    for (auto [K, n, target] : {std::tuple{20, n20, "ovh <= 0.3 ms"}, std::tuple{1000, n1000, "ovh <= 1 ms"}}) {
      const Latency l = MeasurePlans(c, Car(K), n);
      const auto [rtt, rtt_idle] = raw_pair(Car(K), l, n);
      Row(("K=" + std::to_string(K)).c_str(), l.e2e, l.solve, l.overhead, rtt, rtt_idle, target);
    }
    {  // one start of the fast backend, end to end
      Request one = Car(20);
      one.solver = "riccati";
      one.initial_guess = "interpolate";
      one.starts = 1;
      const Latency l = MeasurePlans(c, one, n20);
      const auto [rtt, rtt_idle] = raw_pair(one, l, n20);
      Row("K=20 riccati, 1 start", l.e2e, l.solve, l.overhead, rtt, rtt_idle, "e2e <= 0.3, p99 <= 0.6 ms");
      // The same with a client that polls for its reply first (ClientOptions::busy_wait).
      client::ClientOptions polling;
      polling.busy_wait = std::chrono::microseconds(300);
      client::Client cp(p, polling);
      if (!cp.WaitForServer(std::chrono::seconds(20))) throw std::runtime_error("server not found");
      const Latency lp = MeasurePlans(cp, one, n20);
      Row("  same, busy_wait 0.3 ms", lp.e2e, lp.solve, lp.overhead, rtt, rtt_idle, "(ClientOptions::busy_wait)");
    }
    const Reaction re = MeasureReplans(c, replans);
    std::vector<double> over(re.reaction.size());
    for (size_t i = 0; i < over.size(); ++i) over[i] = re.reaction[i] - re.solve[i];
    Latency small = MeasurePlans(c, Car(20), 1);
    small.solve = re.solve;  // the idle gap of a replan is its solve
    const auto [rtt, rtt_idle] = raw_pair(Car(20), small, replans);
    Row("replan reaction K=20", re.reaction, re.solve, over, rtt, rtt_idle, "<= solve + 0.5 ms");
    // 1 and 2 clients alternate (see the top of this file); 8 clients once.
    const Clients clients = ReadyClients(p, 8);
    const pid_t server_pid = srv.pid();
    Point one, two, eight;
    std::vector<double> ratios;
    for (int r = 0; r < rounds; ++r) {
      const double a = Throughput(clients, 1, seconds / rounds, server_pid, one);
      const double b = Throughput(clients, 2, seconds / rounds, server_pid, two);
      ratios.push_back(b / a);
    }
    Throughput(clients, 8, seconds, server_pid, eight);
    const double base = Median(one.rates);
    const double cores = UsableCores();
    std::printf("\n| clients | plans/s (K=20) | speed-up vs 1 | range over %2d rounds | CPU ms/plan server + clients | CPU bound plans/s (speed-up) |\n"
                "|---------|----------------|---------------|----------------------|------------------------------|------------------------------|\n",
                rounds);
    auto row = [&](int n, const Point& pt, double speedup, const std::string& range) {
      const double cpu = pt.ServerMsPerPlan() + pt.ClientMsPerPlan();
      const double bound = cpu > 0 ? 1e3 * cores / cpu : 0;
      std::printf("| %7d | %14.1f | %13.2f | %20s | %12.3f + %5.3f = %5.3f | %17.0f (%5.2f)    |\n", n,
                  Median(pt.rates), speedup, range.c_str(), pt.ServerMsPerPlan(), pt.ClientMsPerPlan(), cpu,
                  bound, bound / base);
    };
    char range[64];
    std::snprintf(range, sizeof range, "%.1f - %.1f", *std::min_element(one.rates.begin(), one.rates.end()),
                  *std::max_element(one.rates.begin(), one.rates.end()));
    row(1, one, 1.0, range);
    std::snprintf(range, sizeof range, "%.2f - %.2f", *std::min_element(ratios.begin(), ratios.end()),
                  *std::max_element(ratios.begin(), ratios.end()));
    row(2, two, Median(ratios), range);
    row(8, eight, Median(eight.rates) / base, "");
    std::printf("\ntarget: speed-up with 2 clients >= 1.8 (median of the rounds' ratios)\n");
    srv.Signal(SIGTERM);
    srv.Wait(std::chrono::seconds(30));
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "service_bench: %s\n", e.what());
    return 1;
  }
}
