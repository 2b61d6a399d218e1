// scaleout_bench: plans per second at K=20 with 1 and with 2 tlqr_server
// processes in one DDS domain (each with 1 solver: --workers 1 --fast-threads 1), closed-loop
// clients in this process whose ids spread over the servers by the rendezvous hash; then the
// takeover time: a client of server A requests plans in a closed loop, A is killed (SIGKILL)
// and the time from the kill to the first reply from B is measured (target <= lease + 1 s).
// Starts its own servers (and stops only those). Prints tables.
//
//   scaleout_bench [--domain 215] [--clients 8] [--seconds 8] [--lease-ms 2000]
//                  [--solver ipopt|riccati] [--kills 3]
#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <map>
#include <memory>
#include <thread>

#include "tlqr/client/client.hpp"
#include "tlqr/protocol/membership.hpp"
#include "tlqr/harness/live_servers.hpp"
#include "tlqr/process/process.hpp"
#include "tlqr/scenarios/scenarios.hpp"

namespace {

using namespace tlqr;
using testing::WaitLive;
using client::Clock;
using std::chrono::milliseconds;

struct Options {
  dds::DomainOptions domain{215, ""};
  int clients = 8, kills = 3, lease_ms = 2000;
  double seconds = 8;
  std::string solver = "ipopt", server = TLQR_SERVER_EXE;
};

Request Car20(const std::string& solver) {
  Request r = testing::PaperRequest();
  r.obstacles.push_back({{-1.0, 0.75}, 0.1});
  r.solver = solver;
  r.deadline_ms = 60000;
  return r;
}

std::unique_ptr<testing::Process> StartServer(const Options& o, const std::string& id) {
  std::vector<std::string> a{o.server, "--domain", std::to_string(o.domain.domain), "--server-id", id,
                             "--workers", "1", "--fast-threads", "1", "--lease-ms", std::to_string(o.lease_ms),
                             "--status-period-ms", std::to_string(o.lease_ms / 4), "--log-level", "warn"};
  if (!o.domain.config_file.empty()) a.insert(a.end(), {"--dds-config", o.domain.config_file});
  return std::make_unique<testing::Process>(a, "/tmp/scaleout_bench_" + id + ".log");
}

/// Closed-loop plans per second over `seconds` with `n` clients; per-server counts.
double Throughput(const Options& o, const dds::Participant& p, const std::vector<std::string>& servers,
                  const std::string& tag, std::map<std::string, long>& per_server) {
  std::vector<std::unique_ptr<client::Client>> cs;
  for (int i = 0; i < o.clients; ++i) {
    cs.push_back(std::make_unique<client::Client>(p, client::ClientOptions{tag + "-" + std::to_string(i)}));
    if (!cs.back()->WaitForServer(std::chrono::seconds(20)) || !WaitLive(*cs.back(), servers, milliseconds(20000))) {
      throw std::runtime_error("servers not seen");
    }
  }
  const Request r = Car20(o.solver);
  for (auto& c : cs) c->RequestPlan(r);  // warm-up: discovery, first solves
  std::atomic<long> done{0};
  std::mutex mutex;
  const auto start = Clock::now();
  const auto end = start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.seconds));
  std::vector<std::thread> threads;
  for (auto& c : cs) {
    threads.emplace_back([&, cl = c.get()] {
      std::map<std::string, long> mine;
      while (Clock::now() < end) {
        const auto reply = cl->RequestPlan(r);
        if (reply.plan.ok()) {
          ++done;
          ++mine[reply.server_id];
        }
      }
      std::lock_guard lock(mutex);
      for (auto& [s, n] : mine) per_server[s] += n;
    });
  }
  for (auto& t : threads) t.join();
  return static_cast<double>(done) / std::chrono::duration<double>(Clock::now() - start).count();
}

/// Kill -> first reply from the survivor, in ms, for a client of the victim.
double Takeover(const Options& o, const dds::Participant& p, int round) {
  const std::string a = "victim" + std::to_string(round), b = "survivor" + std::to_string(round);
  auto sa = StartServer(o, a);
  auto sb = StartServer(o, b);
  std::string id;
  for (int i = 0; id.empty(); ++i) {
    const std::string c = "takeover-" + std::to_string(round) + "-" + std::to_string(i);
    if (dds::RendezvousOwner(c, {a, b}) == a) id = c;
  }
  client::Client c(p, {id});
  if (!c.WaitForServer(std::chrono::seconds(20)) || !WaitLive(c, {a, b}, milliseconds(20000))) {
    throw std::runtime_error("takeover servers not seen");
  }
  const Request r = Car20(o.solver);
  std::atomic<bool> stop{false};
  std::atomic<long long> first_b_ns{0};
  std::thread loop([&] {
    while (!stop) {
      const auto reply = c.RequestPlan(r, {"", milliseconds(30000), 2});
      if (reply.plan.ok() && reply.server_id == b && first_b_ns == 0) {
        first_b_ns = Clock::now().time_since_epoch().count();
      }
    }
  });
  std::this_thread::sleep_for(milliseconds(500));
  const auto killed = Clock::now();
  sa.reset();  // SIGKILL
  while (first_b_ns == 0 && Clock::now() - killed < std::chrono::seconds(30)) {
    std::this_thread::sleep_for(milliseconds(5));
  }
  stop = true;
  loop.join();
  if (first_b_ns == 0) return -1;
  return std::chrono::duration<double, std::milli>(Clock::duration(first_b_ns.load()) - killed.time_since_epoch()).count();
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"scaleout_bench: throughput with 1 and 2 servers, takeover time after a kill"};
  app.add_option("--domain", o.domain.domain, "DDS domain id");
  app.add_option("--dds-config", o.domain.config_file, "Cyclone DDS XML");
  app.add_option("--clients", o.clients, "closed-loop clients");
  app.add_option("--seconds", o.seconds, "per throughput point");
  app.add_option("--lease-ms", o.lease_ms, "servers' liveliness lease");
  app.add_option("--solver", o.solver, "backend of the K=20 requests")->check(CLI::IsMember({"ipopt", "riccati"}));
  app.add_option("--kills", o.kills, "takeover measurements");
  app.add_option("--server", o.server, "tlqr_server binary");
  CLI11_PARSE(app, argc, argv);
  unsetenv("CYCLONEDDS_URI");
  try {
    dds::Participant p(o.domain);
    std::printf("scaleout_bench: K=20 car, solver %s, %d closed-loop clients, %u cores, each server "
                "--workers 1 --fast-threads 1, lease %d ms\n\n",
                o.solver.c_str(), o.clients, std::thread::hardware_concurrency(), o.lease_ms);
    std::printf("| servers | plans/s | speed-up | plans per server |\n|---------|---------|----------|------------------|\n");
    double base = 0;
    for (int n : {1, 2}) {
      std::vector<std::unique_ptr<testing::Process>> procs;
      std::vector<std::string> ids;
      for (int i = 0; i < n; ++i) {
        ids.push_back("tp" + std::to_string(n) + "-" + std::to_string(i));
        procs.push_back(StartServer(o, ids.back()));
      }
      std::map<std::string, long> per;
      const double tp = Throughput(o, p, ids, "tp" + std::to_string(n), per);
      if (n == 1) base = tp;
      std::string split;
      for (auto& [s, c] : per) split += (split.empty() ? "" : " ") + s + ":" + std::to_string(c);
      std::printf("| %7d | %7.1f | %8.2f | %-16s |\n", n, tp, tp / base, split.c_str());
      for (auto& pr : procs) {
        pr->Signal(SIGTERM);
        pr->Wait(std::chrono::seconds(20));
      }
    }
    std::printf("\ntarget: speed-up with 2 servers >= 1.8\n\n");
    std::printf("| kill | takeover ms (kill -> first reply from the survivor) | lease + 1 s |\n|------|------|------|\n");
    double worst = 0;
    for (int k = 0; k < o.kills; ++k) {
      const double ms = Takeover(o, p, k);
      worst = std::max(worst, ms < 0 ? 1e9 : ms);
      std::printf("| %4d | %8.0f | %6d |\n", k + 1, ms, o.lease_ms + 1000);
    }
    std::printf("\ntarget: takeover <= lease + 1 s (%d ms): %s (worst %.0f ms)\n", o.lease_ms + 1000,
                worst <= o.lease_ms + 1000 ? "met" : "NOT met", worst);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "scaleout_bench: %s\n", e.what());
    return 1;
  }
}
