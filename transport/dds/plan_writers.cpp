#include "tlqr/dds/plan_writers.hpp"

#include <cctype>

namespace tlqr::dds {

std::string ClientPartition(std::string_view client_id) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string p = "tlqr/client/";
  p.reserve(p.size() + client_id.size());
  for (const char ch : client_id) {
    const auto c = static_cast<unsigned char>(ch);
    if (std::isalnum(c) || c == '.' || c == '_' || c == '~' || c == '/' || c == '-') {
      p += ch;
    } else {
      p += '%';
      p += kHex[c >> 4];
      p += kHex[c & 15];
    }
  }
  return p;
}

std::vector<std::string> PlanReaderPartitions(const std::string& client_id) {
  return {"", client_id.empty() ? std::string(kClientPartitions) : ClientPartition(client_id)};
}

PlanWriters::PlanWriters(const Participant& participant, const Topic<tlqr_idl_Plan>& topic, const Qos& qos,
                         bool per_client, std::size_t max_partition_id)
    : participant_(participant), topic_(topic), qos_(qos), per_client_(per_client),
      max_partition_id_(max_partition_id),
      shared_(std::make_shared<Writer<tlqr_idl_Plan>>(participant, topic, qos)) {}

std::shared_ptr<Writer<tlqr_idl_Plan>> PlanWriters::For(const char* client_id) {
  const std::string_view id(client_id != nullptr ? client_id : "");
  if (!per_client_ || id.size() > max_partition_id_) return shared_;
  std::lock_guard lock(mutex_);
  auto& w = by_client_[std::string(id)];
  if (!w) w = std::make_shared<Writer<tlqr_idl_Plan>>(participant_, topic_, Qos(qos_).Partitions({ClientPartition(id)}));
  return w;
}

void PlanWriters::Write(const tlqr_idl_Plan& sample) { For(sample.client_id)->Write(sample); }

void PlanWriters::Unregister(const tlqr_idl_Plan& sample) {
  const std::string_view id(sample.client_id != nullptr ? sample.client_id : "");
  if (!per_client_ || id.size() > max_partition_id_) return shared_->Unregister(sample);
  std::shared_ptr<Writer<tlqr_idl_Plan>> w;
  {
    std::lock_guard lock(mutex_);
    auto it = by_client_.find(std::string(id));
    if (it == by_client_.end()) return;
    w = std::move(it->second);
    by_client_.erase(it);
  }
  // The client's writer goes (deleting it unregisters its one instance) once no write in
  // progress holds it.
  w->Unregister(sample);
}

bool PlanWriters::WaitForAcks(std::chrono::milliseconds timeout) const {
  const auto until = std::chrono::steady_clock::now() + timeout;
  std::vector<std::shared_ptr<Writer<tlqr_idl_Plan>>> all{shared_};
  {
    std::lock_guard lock(mutex_);
    for (const auto& [id, w] : by_client_) all.push_back(w);
  }
  bool acked = true;
  for (const auto& w : all) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - std::chrono::steady_clock::now());
    acked = w->WaitForAcks(std::max(left, std::chrono::milliseconds(0))) && acked;
  }
  return acked;
}

std::vector<std::string> PlanWriters::MatchedReaderParticipants() const {
  std::vector<std::shared_ptr<Writer<tlqr_idl_Plan>>> all{shared_};
  {
    std::lock_guard lock(mutex_);
    for (const auto& [id, w] : by_client_) all.push_back(w);
  }
  std::vector<std::string> out;
  for (const auto& w : all) {
    auto some = w->MatchedReaderParticipants();
    out.insert(out.end(), std::make_move_iterator(some.begin()), std::make_move_iterator(some.end()));
  }
  return out;
}

std::size_t PlanWriters::writers() const {
  std::lock_guard lock(mutex_);
  return 1 + by_client_.size();
}

}  // namespace tlqr::dds
