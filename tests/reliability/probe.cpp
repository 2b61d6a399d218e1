// rel_probe: one DDS participant with the configuration it is given (--dds-config), doing
// one thing the security and fault tests check from outside. Prints JSON lines.
//
//   rel_probe periodic --seconds S --period-ms P --timeout-ms T --retries R
//                                   one client asks for the paper plan every P ms (the client
//                                   library's timeout and same-id retries) and prints, per
//                                   request, the wall-clock send and reply times (ms since the
//                                   epoch, to line up with the test's fault times) and status
//   rel_probe listen  --seconds S [--partition P]...
//                                   read every sample on tlqr/plan for S seconds (in the
//                                   default partition, or in the partitions given)
//   rel_probe request --timeout-ms T  ask for the paper plan with the client library
//   rel_probe writer  --seconds S   create a tlqr/plan_request writer (if allowed), write a
//                                   request, and wait S seconds for any reply
//   rel_probe plan-writer           create a tlqr/plan writer (only the server may) and write
//                                   one forged plan
//
// Exit 0 when the probe ran (whatever it found); 1 when it could not start at all.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include "tlqr/client/client.hpp"
#include "tlqr/dds/endpoint.hpp"
#include "tlqr/dds/mapping.hpp"
#include "tlqr/dds/qos.hpp"
#include "tlqr/dds/topics.hpp"
#include "tlqr/io/json_io.hpp"
#include "tlqr/harness/harness.hpp"

namespace {

using namespace tlqr;
using namespace tlqr::reliability;
using std::chrono::milliseconds;

std::string JsonQuote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += (c == '\n' ? ' ' : c);
  }
  return out + "\"";
}

int Listen(const dds::Participant& p, int seconds, const std::vector<std::string>& partitions) {
  try {
    PlanSpy spy(p, partitions);
    std::this_thread::sleep_for(std::chrono::seconds(seconds));
    std::set<std::string> clients;
    for (const auto& s : spy.seen()) clients.insert(s.client_id);
    std::string list;
    for (const auto& c : clients) list += (list.empty() ? "" : " ") + c;
    std::printf("{\"probe\": \"listen\", \"created\": true, \"plans\": %zu, \"matched_writers\": %d, "
                "\"clients\": %s}\n", spy.seen().size(), spy.matched_writers(), JsonQuote(list).c_str());
  } catch (const std::exception& e) {
    std::printf("{\"probe\": \"listen\", \"created\": false, \"plans\": 0, \"matched_writers\": 0, "
                "\"message\": %s}\n", JsonQuote(e.what()).c_str());
  }
  return 0;
}

int Ask(const dds::Participant& p, int timeout_ms, const std::string& id, const std::string& path) {
  try {
    Request r = PaperRequest();
    if (!path.empty()) {
      std::ifstream in(path);
      std::stringstream text;
      text << in.rdbuf();
      r = ParseRequest(text.str());
    }
    client::Client c(p, {id, milliseconds(timeout_ms)});
    client::RequestOptions o;
    o.timeout = milliseconds(timeout_ms);
    const auto t0 = Clock::now();
    const dds::PlanMessage m = c.RequestPlan(r, o);
    const std::string check = CheckPlan(r, m);
    std::printf("{\"probe\": \"request\", \"status\": \"%s\", \"correct\": %s, \"ms\": %.1f, \"message\": %s}\n",
                std::string(ToString(m.plan.status)).c_str(), check.empty() ? "true" : "false", MsSince(t0),
                JsonQuote(m.plan.message).c_str());
  } catch (const std::exception& e) {
    std::printf("{\"probe\": \"request\", \"status\": \"refused\", \"message\": %s}\n", JsonQuote(e.what()).c_str());
  }
  return 0;
}

int Periodic(const dds::Participant& p, const std::string& id, int seconds, int period_ms,
             int timeout_ms, int retries) {
  using SysClock = std::chrono::system_clock;
  auto now_ms = [] {
    return std::chrono::duration_cast<milliseconds>(SysClock::now().time_since_epoch()).count();
  };
  client::Client c(p, {id, milliseconds(20000)});
  if (!c.WaitForServer(milliseconds(30000))) {
    std::printf("{\"probe\": \"periodic\", \"error\": \"no server\"}\n");
    return 1;
  }
  const Request r = PaperRequest();
  const auto end = Clock::now() + std::chrono::seconds(seconds);
  int n = 0, ok = 0, correct = 0;
  while (Clock::now() < end) {
    client::RequestOptions o;
    o.timeout = milliseconds(timeout_ms);
    o.retries = retries;
    const long long sent = now_ms();
    const dds::PlanMessage m = c.RequestPlan(r, o);
    const long long got = now_ms();
    ++n;
    if (m.plan.ok()) ++ok;
    const bool good = CheckPlan(r, m).empty();
    if (good) ++correct;
    std::printf("{\"probe\": \"periodic\", \"sent_ms\": %lld, \"reply_ms\": %lld, \"status\": \"%s\", \"correct\": %s}\n",
                sent, got, std::string(ToString(m.plan.status)).c_str(), good ? "true" : "false");
    std::fflush(stdout);
    std::this_thread::sleep_until(Clock::now() + milliseconds(period_ms));
  }
  std::printf("{\"probe\": \"periodic-summary\", \"requests\": %d, \"ok\": %d, \"correct\": %d}\n", n, ok, correct);
  return 0;
}

int WritePlans(const dds::Participant& p) {
  try {
    dds::Topic<tlqr_idl_Plan> topic(p);
    dds::Writer<tlqr_idl_Plan> writer(p, topic, dds::qos::PlanWriter());
    dds::PlanMessage fake;
    fake.client_id = "client-a";
    fake.request_id = "forged";
    fake.plan = tlqr::Plan::Failure(tlqr::Status::kInfeasible, "forged plan");
    writer.Write(dds::PlanSample(fake).get());
    std::printf("{\"probe\": \"plan-writer\", \"created\": true}\n");
  } catch (const std::exception& e) {
    std::printf("{\"probe\": \"plan-writer\", \"created\": false, \"message\": %s}\n", JsonQuote(e.what()).c_str());
  }
  return 0;
}

int Write(const dds::Participant& p, int seconds, const std::string& id) {
  std::string stage = "topic";
  try {
    dds::Topic<tlqr_idl_PlanRequest> topic(p);
    stage = "writer";
    dds::Writer<tlqr_idl_PlanRequest> writer(p, topic, dds::qos::RequestWriter());
    stage = "write";
    PlanSpy spy(p);  // may throw too when reading plans is not allowed: then we only write
    const bool matched = writer.WaitForReaders(1, milliseconds(seconds * 1000));
    writer.Write(dds::RequestSample(dds::RequestMessage{id, "probe-1", PaperRequest()}).get());
    std::this_thread::sleep_for(std::chrono::seconds(seconds));
    std::printf("{\"probe\": \"writer\", \"created\": true, \"matched_readers\": %s, \"replies\": %zu}\n",
                matched ? "true" : "false", spy.seen().size());
  } catch (const std::exception& e) {
    std::printf("{\"probe\": \"writer\", \"created\": false, \"stage\": \"%s\", \"message\": %s}\n",
                stage.c_str(), JsonQuote(e.what()).c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rel_probe: what one participant can do on the tlqr topics"};
  app.require_subcommand(1);
  app.fallthrough();  // --dds-config etc. may follow the subcommand
  tlqr::dds::DomainOptions domain;
  int seconds = 5, timeout_ms = 10000;
  std::string id = "probe";
  app.add_option("--dds-config", domain.config_file)->required();
  app.add_option("--domain", domain.domain);
  app.add_option("--client-id", id);
  auto* listen = app.add_subcommand("listen");
  auto* request = app.add_subcommand("request");
  auto* writer = app.add_subcommand("writer");
  auto* plan_writer = app.add_subcommand("plan-writer");
  auto* periodic = app.add_subcommand("periodic");
  int period_ms = 250, retries = 2;
  periodic->add_option("--seconds", seconds);
  periodic->add_option("--period-ms", period_ms);
  periodic->add_option("--timeout-ms", timeout_ms);
  periodic->add_option("--retries", retries);
  for (auto* s : {listen, writer}) s->add_option("--seconds", seconds);
  std::vector<std::string> partitions;
  listen->add_option("--partition", partitions, "a partition of the plan reader (repeatable; none: the default one)");
  request->add_option("--timeout-ms", timeout_ms);
  std::string request_path;
  request->add_option("--request", request_path, "request JSON (default: the paper scenario)");
  CLI11_PARSE(app, argc, argv);
  try {
    tlqr::dds::Participant p(domain);
    if (listen->parsed()) return Listen(p, seconds, partitions);
    if (request->parsed()) return Ask(p, timeout_ms, id, request_path);
    if (plan_writer->parsed()) return WritePlans(p);
    if (periodic->parsed()) return Periodic(p, id, seconds, period_ms, timeout_ms, retries);
    return Write(p, seconds, id);
  } catch (const std::exception& e) {
    std::printf("{\"probe\": \"participant\", \"created\": false, \"message\": %s}\n", JsonQuote(e.what()).c_str());
    return 1;
  }
}
