#include "dispatch.hpp"

#include <spdlog/spdlog.h>

namespace tlqr::server {

using Clock = std::chrono::steady_clock;

std::optional<Refusal> Dispatch::Submit(std::shared_ptr<const dds::RequestMessage> m,
                                        std::shared_ptr<const ValidRequest> valid, Clock::time_point deadline,
                                        std::string note, std::shared_ptr<ReplySink> sink) {
  auto done = [this, m, note = std::move(note), sink = std::move(sink), received = Clock::now()](Plan plan) {
    Done(m, note, *sink, received, std::move(plan));
  };
  if (!options_.submit(SolveJob{{}, deadline, std::move(valid)}, std::move(done))) {
    return Refusal{Status::kBusy,
                   "server busy: " + std::to_string(options_.capacity()) + " requests already queued; retry later",
                   Keep::kForget};
  }
  spdlog::debug("queued {}/{} (target epoch {})", m->client_id, m->request_id, m->target_epoch);
  return std::nullopt;
}

void Dispatch::Done(const std::shared_ptr<const dds::RequestMessage>& m, const std::string& note, ReplySink& sink,
                    Clock::time_point received, Plan plan) {
  spdlog::debug("solved {}/{}: {:.3f} ms in the server, {:.3f} ms solving", m->client_id, m->request_id,
                std::chrono::duration<double, std::milli>(Clock::now() - received).count(),
                plan.details.solve_time_ms);
  const Keep keep = plan.status == Status::kInternalError ? Keep::kForget : Keep::kCache;
  // Fencing: the client may have moved the request to another server while this one solved
  // it (e.g. this server was frozen or cut off past its lease): then that server's answer
  // counts and this one is dropped, not published.
  const auto epoch = StillMine(*m);
  if (!epoch) {
    ++dropped_total_;
    const auto a = store_.Address(m->client_id, m->request_id);
    spdlog::info("solved {}/{} dropped: the client re-addressed it to {} (target epoch {} > {})", m->client_id,
                 m->request_id, a ? a->target : "?", a ? a->epoch : -1, m->target_epoch);
    cache_.Finish(m->client_id, m->request_id, nullptr, false);
    return;
  }
  try {
    replier_.Reply(*m, std::move(plan), keep, sink, /*echo=*/true, *epoch, note);
  } catch (const std::exception& e) {
    spdlog::error("reply to {}/{} failed: {}", m->client_id, m->request_id, e.what());
  }
}

std::optional<int> Dispatch::StillMine(const dds::RequestMessage& m) const {
  const auto a = store_.Address(m.client_id, m.request_id);
  if (!a || a->epoch <= m.target_epoch) return m.target_epoch;
  if (a->target == options_.server_id) return a->epoch;  // moved away and back to us
  return std::nullopt;  // another server's, or an epoch known only from its answer
}

}  // namespace tlqr::server
