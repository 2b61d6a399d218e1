#include "tlqr/dds/qos.hpp"

#include "tlqr/dds/error.hpp"


namespace tlqr::dds {

namespace {
dds_duration_t Ms(std::chrono::milliseconds ms) { return DDS_MSECS(ms.count()); }
}  // namespace

Qos::Qos() : qos_(dds_create_qos()) {
  if (!qos_) throw Error("dds_create_qos", DDS_RETCODE_OUT_OF_RESOURCES);
}

Qos::Qos(const Qos& other) : Qos() { Check(dds_copy_qos(qos_.get(), other.get()), "dds_copy_qos"); }

Qos& Qos::Partitions(const std::vector<std::string>& names) {
  std::vector<const char*> ps;
  for (const auto& n : names) ps.push_back(n.c_str());
  dds_qset_partition(qos_.get(), static_cast<uint32_t>(ps.size()), ps.data());
  return *this;
}

Qos& Qos::Reliable(std::chrono::milliseconds max_blocking) {
  dds_qset_reliability(qos_.get(), DDS_RELIABILITY_RELIABLE, Ms(max_blocking));
  return *this;
}
Qos& Qos::BestEffort() {
  dds_qset_reliability(qos_.get(), DDS_RELIABILITY_BEST_EFFORT, 0);
  return *this;
}
Qos& Qos::Volatile() {
  dds_qset_durability(qos_.get(), DDS_DURABILITY_VOLATILE);
  return *this;
}
Qos& Qos::TransientLocal() {
  dds_qset_durability(qos_.get(), DDS_DURABILITY_TRANSIENT_LOCAL);
  return *this;
}
Qos& Qos::KeepLast(int depth) {
  dds_qset_history(qos_.get(), DDS_HISTORY_KEEP_LAST, depth);
  return *this;
}
Qos& Qos::KeepAll() {
  dds_qset_history(qos_.get(), DDS_HISTORY_KEEP_ALL, DDS_LENGTH_UNLIMITED);
  return *this;
}
Qos& Qos::ResourceLimits(int max_samples, int max_instances, int max_samples_per_instance) {
  dds_qset_resource_limits(qos_.get(), max_samples, max_instances, max_samples_per_instance);
  return *this;
}
Qos& Qos::DurabilityHistory(int depth) {
  dds_qset_durability_service(qos_.get(), 0, DDS_HISTORY_KEEP_LAST, depth, DDS_LENGTH_UNLIMITED,
                              DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  return *this;
}
Qos& Qos::Lease(std::chrono::milliseconds lease) {
  dds_qset_liveliness(qos_.get(), DDS_LIVELINESS_AUTOMATIC, Ms(lease));
  return *this;
}

Qos& Qos::IgnoreOwnParticipant() {
  dds_qset_ignorelocal(qos_.get(), DDS_IGNORELOCAL_PARTICIPANT);
  return *this;
}

namespace qos {
Qos RequestWriter() { return std::move(Qos().Reliable().Volatile().KeepAll()); }
Qos RequestReader() { return std::move(Qos().Reliable().Volatile().KeepAll()); }
Qos PlanWriter() { return std::move(Qos().Reliable().TransientLocal().KeepAll().DurabilityHistory(1)); }
Qos PlanReader() { return std::move(Qos().Reliable().TransientLocal().KeepAll()); }
Qos PeerPlanReader() { return std::move(Qos().Reliable().TransientLocal().KeepAll().IgnoreOwnParticipant()); }
Qos Tracking() { return std::move(Qos().Reliable().Volatile().KeepLast(8)); }
Qos ReplanEvent() { return std::move(Qos().Reliable().Volatile().KeepLast(16)); }
Qos ServerStatus(std::chrono::milliseconds lease) {
  return std::move(Qos().Reliable().TransientLocal().KeepLast(1).Lease(lease));
}
Qos ServerStatusReader() { return std::move(Qos().Reliable().TransientLocal().KeepLast(1)); }
}  // namespace qos

}  // namespace tlqr::dds
