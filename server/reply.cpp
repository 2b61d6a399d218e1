#include "reply.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>

#include "tlqr/types/limits.hpp"
#include "tlqr/types/validate.hpp"

namespace tlqr::server {

void DeferredReplies::Send(std::shared_ptr<const dds::PlanMessage> reply, const char* what) {
  {
    std::lock_guard lock(mutex_);
    queue_.emplace_back(std::move(reply), what);
  }
  if (wake_) wake_();
}

void DeferredReplies::Flush(ReplySink& to) {
  std::vector<std::pair<std::shared_ptr<const dds::PlanMessage>, const char*>> batch;
  {
    std::lock_guard lock(mutex_);
    batch.swap(queue_);
  }
  for (auto& [m, what] : batch) {
    try {
      to.Send(m, what);
    } catch (const std::exception& e) {
      spdlog::error("{} to {}/{} failed: {}", what, m->client_id, m->request_id, e.what());
    }
  }
}

std::size_t DeferredReplies::pending() const {
  std::lock_guard lock(mutex_);
  return queue_.size();
}

void Replier::Reply(const dds::RequestMessage& m, Plan plan, Keep keep, ReplySink& sink, bool echo, int epoch,
                    const std::string& note) {
  if (plan.status == Status::kBusy) ++busy_total_;
  // Never a NaN or an infinity in a reply (the planner already turns them into
  // internal_error; this also covers a plan that did not come from it).
  if (const std::string field = NonFiniteField(plan); !field.empty()) {
    plan = Plan::Failure(Status::kInternalError,
                         "server: the plan's " + field + " is not finite; retry, or change the request");
    keep = keep == Keep::kBypass ? keep : Keep::kForget;
    echo = false;
  }
  if (!note.empty()) plan.message = plan.message.empty() ? note : plan.message + " (" + note + ")";
  plan.message = BoundMessage(std::move(plan.message));
  plan.plan_id = NewPlanId();
  plan.revision = 0;
  plan.start_step = 0;
  auto reply = std::make_shared<dds::PlanMessage>();
  reply->client_id = m.client_id;
  reply->request_id = m.request_id;
  reply->plan = std::move(plan);
  reply->replan_threshold = m.request.replan_threshold.value_or(options_.default_threshold);
  reply->server_id = options_.server_id;
  reply->solves_total = options_.solves();
  if (echo) {
    reply->request = m.request;
    reply->request.warm_start.reset();
  }
  reply->requester = m.sender;
  reply->target_epoch = epoch >= 0 ? epoch : m.target_epoch;
  reply->publisher = options_.server_id;
  // A transient refusal is not the answer kept, but it answers the copies of the request
  // taken until the hold-off after it is written (request_cache.hpp; docs/protocol.md, retries).
  if (keep != Keep::kBypass &&
      !(keep == Keep::kCache ? cache_.Finish(m.client_id, m.request_id, reply, true)
                             : cache_.Refuse(m.client_id, m.request_id, reply->target_epoch, reply->plan.plan_id))) {
    spdlog::error("second reply to {}/{} suppressed", m.client_id, m.request_id);
    return;
  }
  // The in-process monitor learns the plan before the client can report on it (over the
  // plan topic a fast client's first report could overtake it and be ignored).
  if (options_.follow) options_.follow(reply);
  sink.Send(std::move(reply), "reply");
}

std::shared_ptr<const dds::PlanMessage> Replier::Restamp(const dds::PlanMessage& existing, int epoch) const {
  auto copy = std::make_shared<dds::PlanMessage>(existing);
  copy->target_epoch = std::max(existing.target_epoch, epoch);
  copy->publisher = options_.server_id;
  return copy;
}

}  // namespace tlqr::server
