#include "request_cache.hpp"

namespace tlqr::server {

namespace {
std::size_t PlanBytes(const dds::PlanMessage& m) {
  const Plan& p = m.plan;
  std::size_t n = p.nominal.states.size() + p.nominal.controls.size();
  n += p.gains.values();
  if (p.covariance) n += p.covariance->size() * p.nx * p.nx;
  return 8 * n + 1024;
}
}  // namespace

RequestCache::RequestCache(std::size_t max_entries, std::size_t max_bytes, std::chrono::milliseconds holdoff)
    : max_entries_(max_entries), max_bytes_(max_bytes), holdoff_(holdoff) {}

void RequestCache::ExpireRefusals(Clock::time_point now) {
  while (!refusals_.empty() && now - refusals_.front().second >= holdoff_) {
    auto it = entries_.find(refusals_.front().first);
    // Only if it is still that refusal (not begun anew, or refused again, since).
    if (it != entries_.end() && it->second.refused && it->second.refused_at == refusals_.front().second) {
      entries_.erase(it);
    }
    refusals_.pop_front();
  }
}

RequestCache::Lookup RequestCache::Begin(const std::string& client_id,
                                         const std::string& request_id,
                                         const std::string& content,
                                         std::shared_ptr<const dds::PlanMessage>& reply, int epoch,
                                         Clock::time_point now) {
  std::lock_guard lock(mutex_);
  ExpireRefusals(now);
  auto [it, inserted] = entries_.try_emplace(Key{client_id, request_id});
  Entry& e = it->second;
  if (inserted) {
    e.content = content;
    return Lookup::kNew;
  }
  if (e.refused) {
    // A copy sent before the client could read the refusal: answered by it. A later one (a
    // retry after it), one at a higher epoch (re-addressed) or with other content: anew.
    const bool unwritten = e.refused_at == Clock::time_point::max();
    if (e.content == content && epoch <= e.refused_epoch && (unwritten || now - e.refused_at < holdoff_)) {
      return Lookup::kRefused;
    }
    e.refused = false;
    e.refused_at = Clock::time_point::max();
    e.content = content;
    return Lookup::kNew;
  }
  if (e.content != content) return Lookup::kConflict;
  if (!e.reply) return Lookup::kPending;
  reply = e.reply;
  return Lookup::kAnswered;
}

bool RequestCache::Finish(const std::string& client_id, const std::string& request_id,
                          std::shared_ptr<const dds::PlanMessage> reply, bool keep) {
  std::lock_guard lock(mutex_);
  auto it = entries_.find(Key{client_id, request_id});
  if (it == entries_.end()) return true;  // never begun (e.g. no ids): nothing to record
  Entry& e = it->second;
  if (e.reply) return false;
  if (!keep) {
    entries_.erase(it);
    return true;
  }
  e.bytes = PlanBytes(*reply);
  e.reply = std::move(reply);
  bytes_ += e.bytes;
  e.order = answered_.insert(answered_.end(), it->first);
  Evict();
  return true;
}

bool RequestCache::Refuse(const std::string& client_id, const std::string& request_id, int epoch,
                          const std::string& plan_id) {
  std::lock_guard lock(mutex_);
  auto it = entries_.find(Key{client_id, request_id});
  if (it == entries_.end()) return true;  // never begun (e.g. no ids): nothing to record
  Entry& e = it->second;
  if (e.reply) return false;
  e.refused = true;
  e.refusal = plan_id;
  e.refused_at = Clock::time_point::max();
  e.refused_epoch = epoch;
  return true;
}

void RequestCache::RefusalWritten(const std::string& client_id, const std::string& request_id,
                                  const std::string& plan_id, Clock::time_point now) {
  std::lock_guard lock(mutex_);
  ExpireRefusals(now);
  auto it = entries_.find(Key{client_id, request_id});
  if (it == entries_.end()) return;
  Entry& e = it->second;
  if (!e.refused || e.refusal != plan_id || e.refused_at != Clock::time_point::max()) return;
  e.refused_at = now;
  refusals_.emplace_back(it->first, now);
}

void RequestCache::Evict() {
  while (!answered_.empty() && (answered_.size() > max_entries_ || bytes_ > max_bytes_)) {
    auto it = entries_.find(answered_.front());
    bytes_ -= it->second.bytes;
    entries_.erase(it);
    answered_.pop_front();
  }
}

std::size_t RequestCache::size() const {
  std::lock_guard lock(mutex_);
  return entries_.size();
}

}  // namespace tlqr::server
