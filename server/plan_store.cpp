#include "plan_store.hpp"

namespace tlqr::server {

bool PlanStore::Add(dds::PlanMessage plan, Clock::time_point now) {
  return Add(std::make_shared<const dds::PlanMessage>(std::move(plan)), now);
}

bool PlanStore::Add(std::shared_ptr<const dds::PlanMessage> p, Clock::time_point now) {
  // The answer to a sample whose ids no client can have (a refusal): nothing to keep.
  if (HasOverlongIds(*p)) return true;
  std::lock_guard lock(mutex_);
  Client& c = clients_[p->client_id];
  c.active = now;
  // Fencing: an answer to a request that the client has since addressed to another server
  // (a higher target epoch) is stale, whoever published it and whenever it arrives.
  if (!c.fence.Admit(p->request_id, p->target_epoch)) {
    ++fenced_;
    return false;
  }
  // Another plan (a new request's reply) or a newer revision of the same plan replaces the
  // latest; an older revision (a late copy) does not; at the same revision dds::Supersedes
  // picks one copy deterministically. Only plans that can be followed (ok) count: they say
  // which server tracks the client.
  if (p->plan.ok() && (!c.latest || dds::Supersedes(*p, *c.latest))) c.latest = p;
  // Transient refusals are not answers: the server forgets them too (a retry is served anew).
  const Status st = p->plan.status;
  if (p->plan.revision != 0 || st == Status::kBusy || st == Status::kInternalError) return true;
  for (auto& r : c.replies) {
    if (r->request_id != p->request_id) continue;
    // The first reply to a request stays, unless this one answers it at a higher epoch (its
    // new target's answer, or the old answer that target republished).
    if (p->target_epoch > r->target_epoch) r = std::move(p);
    return true;
  }
  c.replies.push_back(std::move(p));
  if (c.replies.size() > max_replies_) c.replies.pop_front();
  return true;
}

bool PlanStore::NoteRequest(const dds::RequestMessage& m, Clock::time_point now) {
  std::lock_guard lock(mutex_);
  Client& c = clients_[m.client_id];
  c.active = now;
  return c.fence.NoteRequest(m.request_id, m.target_epoch, m.target_server);
}

std::optional<dds::ReplyFence::Address> PlanStore::Address(const std::string& client_id,
                                                           const std::string& request_id) const {
  std::lock_guard lock(mutex_);
  auto it = clients_.find(client_id);
  if (it == clients_.end()) return std::nullopt;
  return it->second.fence.Latest(request_id);
}

std::uint64_t PlanStore::fenced() const {
  std::lock_guard lock(mutex_);
  return fenced_;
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

std::size_t PlanStore::held() const {
  std::lock_guard lock(mutex_);
  std::size_t n = 0;
  for (const auto& [id, c] : clients_) n += c.latest ? 1 : 0;
  return n;
}

}  // namespace tlqr::server
