#include "intake.hpp"

#include <spdlog/spdlog.h>

#include "codec.hpp"
#include "tlqr/planner/planner.hpp"
#include "tlqr/types/limits.hpp"

namespace tlqr::server {

using Clock = std::chrono::steady_clock;

void Intake::Submit(std::shared_ptr<const dds::RequestMessage> m, const ReplyTo& to, const std::string& note) {
  ++requests_total_;
  try {
    if (auto refusal = Admit(m, to, note)) replier_.Refuse(*m, std::move(*refusal), *to.now, note);
  } catch (const std::exception& e) {
    // Not an expected outcome (those are Refusals): a bug or resource exhaustion.
    replier_.Reply(*m, Plan::Failure(Status::kInternalError, std::string("server: ") + e.what()), Keep::kForget,
                   *to.now, false, -1, note);
  }
}

std::optional<Refusal> Intake::Admit(const std::shared_ptr<const dds::RequestMessage>& m, const ReplyTo& to,
                                     const std::string& note) {
  if (m->client_id.empty() || m->request_id.empty()) {
    return Refusal{Status::kInvalidRequest, "client_id, request_id: must not be empty; give every request an id",
                   Keep::kBypass};
  }
  // A sample that breaks a rule of the wire (mapping.hpp): refused, not cached (a retry
  // gets the same answer anyway, and the ids themselves may be what is wrong).
  if (!m->refused.empty()) return Refusal{Status::kInvalidRequest, m->refused, Keep::kBypass};
  std::shared_ptr<const dds::PlanMessage> cached;
  switch (cache_.Begin(m->client_id, m->request_id, RequestDigest(m->request), cached, m->target_epoch)) {
    case RequestCache::Lookup::kPending:
      return std::nullopt;  // the reply to the first copy answers this retry too
    case RequestCache::Lookup::kRefused:
      // Sent before the client could read the refusal just made (e.g. resends queued while
      // this server stalled): that refusal is its answer; a second one would make two
      // answers to one request id.
      ++absorbed_total_;
      spdlog::debug("copy of {}/{} (target epoch {}) absorbed: refused just now", m->client_id, m->request_id,
                    m->target_epoch);
      return std::nullopt;
    case RequestCache::Lookup::kAnswered: {
      // If the request was answered at a higher epoch meanwhile (it went to another
      // server, which answered, and now comes back), that answer is the one that counts.
      auto existing = store_.Reply(m->client_id, m->request_id);
      if (!existing || existing->target_epoch <= cached->target_epoch) existing = cached;
      spdlog::debug("retry {}/{}: same reply again ({})", m->client_id, m->request_id, existing->plan.plan_id);
      to.now->Send(replier_.Restamp(*existing, m->target_epoch), "reply");
      return std::nullopt;
    }
    case RequestCache::Lookup::kConflict:
      return Refusal{Status::kInvalidRequest,
                     "request_id: " + Quote(m->request_id) +
                         " was already used for a different request; use a new request id",
                     Keep::kBypass};
    case RequestCache::Lookup::kNew:
      break;
  }
  // A retry that reaches a new owner (its first server died or left): the reply that is
  // already on the plan topic is the answer; solving anew could give a different plan.
  if (auto existing = store_.Reply(m->client_id, m->request_id)) {
    spdlog::info("retry {}/{}: republishing the reply of {} ({})", m->client_id, m->request_id,
                 existing->server_id, existing->plan.plan_id);
    if (cache_.Finish(m->client_id, m->request_id, existing, true)) {
      to.now->Send(replier_.Restamp(*existing, m->target_epoch), "reply");
    }
    return std::nullopt;
  }
  if (options_.draining()) {
    return Refusal{Status::kBusy, "server is shutting down; retry (another server may answer)", Keep::kForget};
  }
  // The one validation of the server path: the planner and the workers take the result.
  std::shared_ptr<const ValidRequest> valid;
  StatusMessage checked = ValidateRequest(m->request, valid);
  if (!checked.ok()) {
    return Refusal{checked.status, std::move(checked.message),
                   checked.status == Status::kInternalError ? Keep::kForget : Keep::kCache};
  }
  const double budget_ms = m->request.deadline_ms.value_or(options_.default_deadline_ms);
  const auto deadline = Clock::now() + std::chrono::microseconds(static_cast<long long>(budget_ms * 1000));
  return dispatch_.Submit(m, std::move(valid), deadline, note, to.solved);
}

}  // namespace tlqr::server
