// load_gen: N clients ask a running tlqr_server for plans for a bounded time, then wait for
// every reply. Reports sent, answered, lost (no reply within --timeout-ms of sending), the
// count per status (busy among them), latency percentiles and the server's peak resident
// memory (its process tree, from /proc) when --server-pid is given. Prints one JSON object.
//
//   load_gen --clients 8 --duration-s 20 --rate 20 --server-pid PID [--request REQ.json]
//            [--dds-config FILE] [--domain N] [--timeout-ms 30000] [--json OUT]
//
// --rate R: each client sends R requests per second without waiting (open loop: the offered
// load does not slow down when the server does); --rate 0: each client sends its next
// request when the previous one is answered (closed loop: round-trip latency).
// --resend-ms M: resend a request under its id when M ms passed without a reply (what the
// client library does); "resends" counts them, "lost" is what no resend recovered either.
// "discovery_ms": how long until every client matched the server's endpoints.
// --trace FILE: one line per event, "<ms since start> <send|resend|reply|lost> <client>
// <request id> [status]", to tell which side lost a reply (with the server's debug log);
// "stale" counts plans the clients fenced off (tlqr/protocol/reply_fence.hpp).
// Exit 0 when nothing was lost and at least --min-ok plans were ok; 1 otherwise.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include <unistd.h>

#include "tlqr/client/client.hpp"
#include "tlqr/io/json_io.hpp"
#include "tlqr/harness/harness.hpp"
#include "tlqr/process/child_process.hpp"

namespace {

using namespace tlqr;
using tlqr::reliability::Clock;
using std::chrono::milliseconds;

struct Options {
  int clients = 4;
  double duration_s = 10;
  double rate = 0;
  int timeout_ms = 30000;
  int server_pid = 0;
  int min_ok = 1;
  int resend_ms = 0;  ///< resend (same id) when no reply came this long; 0 = never
  std::string request_path, json_path, client_prefix, trace_path;
};

/// --trace: the events of every request, in the order they happened.
class Trace {
 public:
  void Open(const std::string& path) {
    if (!path.empty()) out_.open(path);
  }
  void Line(const std::string& what, const std::string& client, const std::string& id,
            const std::string& status = "") {
    if (!out_.is_open()) return;
    std::lock_guard lock(mutex_);
    out_ << tlqr::reliability::MsSince(t0_) << ' ' << what << ' ' << client << ' ' << id
         << (status.empty() ? "" : " ") << status << '\n';
  }

 private:
  std::mutex mutex_;
  std::ofstream out_;
  tlqr::reliability::Clock::time_point t0_ = tlqr::reliability::Clock::now();
};
Trace g_trace;

struct Totals {
  std::mutex mutex;
  long sent = 0, answered = 0, lost = 0, resends = 0;
  std::map<std::string, long> statuses;
  std::vector<double> latency_ms, ok_latency_ms;

  void Add(const std::optional<dds::PlanMessage>& reply, double ms) {
    std::lock_guard lock(mutex);
    if (!reply) {
      ++lost;
      return;
    }
    ++answered;
    ++statuses[std::string(ToString(reply->plan.status))];
    latency_ms.push_back(ms);
    if (reply->plan.ok()) ok_latency_ms.push_back(ms);
  }
};

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(p / 100.0 * static_cast<double>(v.size())));
  return v[i];
}

/// Peak and last resident memory of the server's process tree, sampled every 50 ms.
class RssSampler {
 public:
  explicit RssSampler(int pid) : pid_(pid) {
    if (pid_ <= 0) return;
    first_kb_ = tlqr::reliability::TreeRssKb(pid_);
    thread_ = std::thread([this] {
      while (!stop_) {
        const long kb = tlqr::reliability::TreeRssKb(pid_);
        if (kb > peak_kb_) peak_kb_ = kb;
        if (kb > 0) last_kb_ = kb;
        std::this_thread::sleep_for(milliseconds(50));
      }
    });
  }
  ~RssSampler() { Stop(); }
  void Stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  long first_kb() const { return first_kb_; }
  long peak_kb() const { return peak_kb_; }
  long last_kb() const { return last_kb_; }

 private:
  int pid_;
  std::atomic<bool> stop_{false};
  std::atomic<long> first_kb_{0}, peak_kb_{0}, last_kb_{0};
  std::thread thread_;
};

/// The reply to `id` (sent at `sent_at`), resending the same request id every
/// --resend-ms as the client library's RequestPlan does; nullopt when the timeout passed.
std::optional<dds::PlanMessage> Await(client::Client& c, const Request& r, const std::string& id,
                                      Clock::time_point sent_at, const Options& o, Totals& t) {
  const auto deadline = sent_at + milliseconds(o.timeout_ms);
  for (;;) {
    auto until = deadline;
    if (o.resend_ms > 0) until = std::min(deadline, Clock::now() + milliseconds(o.resend_ms));
    if (auto reply = c.WaitReply(id, until)) {
      g_trace.Line("reply", c.id(), id, std::string(ToString(reply->plan.status)));
      return reply;
    }
    if (Clock::now() >= deadline) {
      g_trace.Line("lost", c.id(), id);
      return std::nullopt;
    }
    g_trace.Line("resend", c.id(), id);
    c.Send(r, id);
    std::lock_guard lock(t.mutex);
    ++t.resends;
  }
}

/// One open-loop client: a sender on a fixed schedule, a waiter that takes the replies in
/// the order the requests went out (a reply that overtakes an earlier one is timed when its
/// turn comes: latencies are upper bounds).
void OpenLoop(client::Client& c, const Request& r, const Options& o, Clock::time_point end, Totals& t) {
  std::mutex mutex;
  std::condition_variable cv;
  std::deque<std::pair<std::string, Clock::time_point>> pending;
  bool done = false;
  std::thread waiter([&] {
    for (;;) {
      std::pair<std::string, Clock::time_point> next;
      {
        std::unique_lock lock(mutex);
        cv.wait(lock, [&] { return done || !pending.empty(); });
        if (pending.empty()) return;
        next = pending.front();
        pending.pop_front();
      }
      auto reply = Await(c, r, next.first, next.second, o, t);
      t.Add(reply, std::chrono::duration<double, std::milli>(Clock::now() - next.second).count());
    }
  });
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / o.rate));
  for (auto at = Clock::now(); at < end; at += period) {
    std::this_thread::sleep_until(at);
    const auto sent_at = Clock::now();
    const std::string id = c.Send(r);
    g_trace.Line("send", c.id(), id);
    {
      std::lock_guard lock(t.mutex);
      ++t.sent;
    }
    {
      std::lock_guard lock(mutex);
      pending.emplace_back(id, sent_at);
    }
    cv.notify_one();
  }
  {
    std::lock_guard lock(mutex);
    done = true;
  }
  cv.notify_one();
  waiter.join();
}

void ClosedLoop(client::Client& c, const Request& r, const Options& o, Clock::time_point end, Totals& t) {
  while (Clock::now() < end) {
    const auto sent_at = Clock::now();
    const std::string id = c.Send(r);
    g_trace.Line("send", c.id(), id);
    {
      std::lock_guard lock(t.mutex);
      ++t.sent;
    }
    auto reply = Await(c, r, id, sent_at, o, t);
    t.Add(reply, tlqr::reliability::MsSince(sent_at));
  }
}

std::string Report(const Options& o, Totals& t, const RssSampler& rss, double wall_s) {
  std::ostringstream j;
  j.setf(std::ios::fixed);
  j.precision(2);
  j << "{\"clients\": " << o.clients << ", \"rate_per_client\": " << o.rate
    << ", \"duration_s\": " << o.duration_s << ", \"wall_s\": " << wall_s << ", \"sent\": " << t.sent
    << ", \"answered\": " << t.answered << ", \"lost\": " << t.lost << ", \"resends\": " << t.resends
    << ", \"statuses\": {";
  bool first = true;
  for (const auto& [k, v] : t.statuses) {
    j << (first ? "" : ", ") << "\"" << k << "\": " << v;
    first = false;
  }
  const long ok = t.statuses.count("ok") ? t.statuses.at("ok") : 0;
  const long busy = t.statuses.count("busy") ? t.statuses.at("busy") : 0;
  j << "}, \"busy\": " << busy << ", \"ok\": " << ok << ", \"ok_per_s\": " << (ok / std::max(1e-9, wall_s))
    << ", \"latency_ms\": {\"p50\": " << Percentile(t.latency_ms, 50) << ", \"p90\": " << Percentile(t.latency_ms, 90)
    << ", \"p99\": " << Percentile(t.latency_ms, 99) << ", \"max\": " << Percentile(t.latency_ms, 100) << "}"
    << ", \"ok_latency_ms\": {\"p50\": " << Percentile(t.ok_latency_ms, 50)
    << ", \"p99\": " << Percentile(t.ok_latency_ms, 99) << "}"
    << ", \"server_rss_kb\": {\"start\": " << rss.first_kb() << ", \"peak\": " << rss.peak_kb()
    << ", \"end\": " << rss.last_kb() << "}}";
  return j.str();
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  dds::DomainOptions domain;
  CLI::App app{"load_gen: N clients against a running tlqr_server"};
  app.add_option("--clients", o.clients)->check(CLI::Range(1, 256));
  app.add_option("--duration-s", o.duration_s)->check(CLI::Range(0.1, 3600.0));
  app.add_option("--rate", o.rate, "requests per second per client (0 = closed loop)")->check(CLI::Range(0.0, 1000.0));
  app.add_option("--timeout-ms", o.timeout_ms, "a request with no reply this long after it was sent is lost");
  app.add_option("--server-pid", o.server_pid, "sample this process tree's resident memory");
  app.add_option("--min-ok", o.min_ok, "fail unless at least this many plans were ok");
  app.add_option("--resend-ms", o.resend_ms, "resend the same request id after this long without a reply (0 = never)");
  app.add_option("--request", o.request_path, "request JSON (default: the paper scenario)");
  app.add_option("--json", o.json_path, "also write the report here");
  app.add_option("--client-id-prefix", o.client_prefix, "client ids are this + 0, 1, ... (default load-<pid>-)");
  app.add_option("--trace", o.trace_path, "write every send, resend, reply and loss here");
  app.add_option("--dds-config", domain.config_file);
  app.add_option("--domain", domain.domain);
  CLI11_PARSE(app, argc, argv);
  g_trace.Open(o.trace_path);
  try {
    Request r = tlqr::reliability::PaperRequest();
    if (!o.request_path.empty()) {
      std::ifstream in(o.request_path);
      std::stringstream s;
      s << in.rdbuf();
      r = ParseRequest(s.str());
    }
    dds::Participant participant(domain);
    std::vector<std::unique_ptr<client::Client>> clients;
    for (int i = 0; i < o.clients; ++i) {
      clients.push_back(std::make_unique<client::Client>(
          participant, client::ClientOptions{(o.client_prefix.empty() ? "load-" + std::to_string(getpid()) + "-" : o.client_prefix) + std::to_string(i)}));
    }
    const auto discovery_start = Clock::now();
    for (auto& c : clients) {
      if (!c->WaitForServer(milliseconds(20000))) {
        std::fprintf(stderr, "load_gen: no server in domain %d\n", domain.domain);
        return 1;
      }
    }
    const double discovery_ms = tlqr::reliability::MsSince(discovery_start);
    Totals totals;
    RssSampler rss(o.server_pid);
    const auto t0 = Clock::now();
    const auto end = t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.duration_s));
    std::vector<std::thread> threads;
    for (auto& c : clients) {
      threads.emplace_back([&, cp = c.get()] {
        if (o.rate > 0) OpenLoop(*cp, r, o, end, totals);
        else ClosedLoop(*cp, r, o, end, totals);
      });
    }
    for (auto& t : threads) t.join();
    rss.Stop();
    std::string report = Report(o, totals, rss, tlqr::reliability::MsSince(t0) / 1000.0);
    report.insert(report.size() - 1, ", \"discovery_ms\": " + std::to_string(discovery_ms));
    std::uint64_t stale = 0;
    for (auto& c : clients) stale += c->StaleCount();
    report.insert(report.size() - 1, ", \"stale\": " + std::to_string(stale));
    std::printf("%s\n", report.c_str());
    if (!o.json_path.empty()) std::ofstream(o.json_path) << report << "\n";
    const long ok = totals.statuses.count("ok") ? totals.statuses.at("ok") : 0;
    return totals.lost == 0 && ok >= o.min_ok ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "load_gen: %s\n", e.what());
    return 1;
  }
}
