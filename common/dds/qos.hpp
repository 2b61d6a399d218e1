#pragma once
/// @file qos.hpp
/// A small builder over dds_qos_t, and the QoS of each tlqr topic (documented in one place).

#include <dds/dds.h>

#include <chrono>
#include <memory>

namespace tlqr::dds {

struct QosDeleter {
  void operator()(dds_qos_t* qos) const { dds_delete_qos(qos); }
};
using QosPtr = std::unique_ptr<dds_qos_t, QosDeleter>;

/// Chainable QoS builder: Qos().Reliable().TransientLocal().KeepLast(1).get().
class Qos {
 public:
  Qos();

  /// Reliable; a writer blocks up to `max_blocking` when its history is full.
  Qos& Reliable(std::chrono::milliseconds max_blocking = std::chrono::milliseconds(1000));
  Qos& BestEffort();
  Qos& Volatile();
  /// The writer keeps its history for readers that join later.
  Qos& TransientLocal();
  Qos& KeepLast(int depth);
  Qos& KeepAll();
  /// Caps on the reader/writer cache (-1 = unlimited).
  Qos& ResourceLimits(int max_samples, int max_instances, int max_samples_per_instance);
  /// Automatic liveliness with this lease (how fast a dead peer is noticed).
  Qos& Lease(std::chrono::milliseconds lease);

  const dds_qos_t* get() const { return qos_.get(); }

 private:
  QosPtr qos_;
};

/// Topic QoS of the service (PROBLEM: every request answered, late joiners get their plan).
///
/// | topic               | reliability | durability      | history              |
/// | tlqr/plan_request   | reliable    | volatile        | keep all             |
/// | tlqr/plan           | reliable    | transient-local | keep last 1 / client (writer), keep all (reader) |
/// | tlqr/tracking       | reliable    | volatile        | keep last 8 / client |
/// | tlqr/replan_event   | reliable    | volatile        | keep last 16 / client|
/// | tlqr/server_status  | reliable    | transient-local | keep last 1 / server |
///
/// Requests: keep-all so that concurrent requests of one client (same key) are never
/// replaced; volatile because a request is only meaningful to servers that are up (clients
/// retry with the same request id). Plans: the reply must arrive (reliable), and a client
/// that (re)joins reads its latest plan at once (transient-local, depth 1 per client id);
/// readers keep all so that a burst of replies to one client is not collapsed.
namespace qos {
Qos RequestWriter();
Qos RequestReader();
Qos PlanWriter();
Qos PlanReader();
Qos Tracking();
Qos ReplanEvent();
Qos ServerStatus();
}  // namespace qos

}  // namespace tlqr::dds
