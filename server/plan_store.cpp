#include "plan_store.hpp"

namespace tlqr::server {

void PlanStore::Add(dds::PlanMessage plan, Clock::time_point now) {
  Add(std::make_shared<const dds::PlanMessage>(std::move(plan)), now);
}

void PlanStore::Add(std::shared_ptr<const dds::PlanMessage> p, Clock::time_point now) {
  std::lock_guard lock(mutex_);
  Client& c = clients_[p->client_id];
  c.active = now;
  // A newer revision of the same plan, or another plan (a new request's reply), replaces
  // the latest; an older or equal revision of the same plan (a republished copy) does not.
  // Only plans that can be followed (ok) count: they say which server tracks the client.
  if (p->plan.ok() && (!c.latest || c.latest->plan.plan_id != p->plan.plan_id ||
                       p->plan.revision > c.latest->plan.revision)) {
    c.latest = p;
  }
  // Transient refusals are not answers: the server forgets them too (a retry is served anew).
  const Status st = p->plan.status;
  if (p->plan.revision != 0 || st == Status::kBusy || st == Status::kInternalError) return;
  for (const auto& r : c.replies) {
    if (r->request_id == p->request_id) return;  // the first reply to a request stays
  }
  c.replies.push_back(std::move(p));
  if (c.replies.size() > max_replies_) c.replies.pop_front();
}

void PlanStore::Touch(const std::string& client_id, Clock::time_point now) {
  std::lock_guard lock(mutex_);
  clients_[client_id].active = now;
}

std::shared_ptr<const dds::PlanMessage> PlanStore::Reply(const std::string& client_id,
                                                         const std::string& request_id) const {
  std::lock_guard lock(mutex_);
  auto it = clients_.find(client_id);
  if (it == clients_.end()) return nullptr;
  for (const auto& r : it->second.replies) {
    if (r->request_id == request_id) return r;
  }
  return nullptr;
}

std::shared_ptr<const dds::PlanMessage> PlanStore::Latest(const std::string& client_id) const {
  std::lock_guard lock(mutex_);
  auto it = clients_.find(client_id);
  return it == clients_.end() ? nullptr : it->second.latest;
}

std::string PlanStore::LatestServer(const std::string& client_id) const {
  auto p = Latest(client_id);
  return p ? p->server_id : std::string();
}

std::vector<std::shared_ptr<const dds::PlanMessage>> PlanStore::Orphans(
    const std::function<bool(const std::string&)>& gone) const {
  std::vector<std::shared_ptr<const dds::PlanMessage>> out;
  std::lock_guard lock(mutex_);
  for (const auto& [id, c] : clients_) {
    if (c.latest && gone(c.latest->server_id)) out.push_back(c.latest);
  }
  return out;
}

std::vector<std::string> PlanStore::Sweep(Clock::time_point now, std::chrono::milliseconds idle) {
  std::vector<std::string> dropped;
  std::lock_guard lock(mutex_);
  for (auto it = clients_.begin(); it != clients_.end();) {
    if (now - it->second.active >= idle) {
      dropped.push_back(it->first);
      it = clients_.erase(it);
    } else {
      ++it;
    }
  }
  return dropped;
}

std::size_t PlanStore::size() const {
  std::lock_guard lock(mutex_);
  return clients_.size();
}

}  // namespace tlqr::server
