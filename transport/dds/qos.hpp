#pragma once
/// @file qos.hpp
/// A small builder over dds_qos_t, and the QoS of each tlqr topic (documented in one place).

#include <dds/dds.h>

#include <chrono>
#include <memory>
#include <string>
#include <vector>

namespace tlqr::dds {

struct QosDeleter {
  void operator()(dds_qos_t* qos) const { dds_delete_qos(qos); }
};
using QosPtr = std::unique_ptr<dds_qos_t, QosDeleter>;

/// Chainable QoS builder: Qos().Reliable().TransientLocal().KeepLast(1).get().
class Qos {
 public:
  Qos();
  Qos(const Qos& other);  ///< a copy to add to (PlanWriters: the plan writer QoS + a partition)
  Qos(Qos&&) noexcept = default;
  Qos& operator=(Qos&&) noexcept = default;

  /// Reliable; a writer blocks up to `max_blocking` when its history is full or, keeping
  /// all, when its unacknowledged data passes Cyclone's WhcHigh (500 kB by default).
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
  /// What a transient-local writer keeps for late joiners once every reader acknowledged
  /// it: the last `depth` samples per instance (the unacknowledged are kept by the history).
  Qos& DurabilityHistory(int depth);
  /// A reader that does not receive what writers of its own participant write.
  Qos& IgnoreOwnParticipant();
  /// The partitions of the endpoint's (implicit) publisher or subscriber; none = the default
  /// partition "" (docs/protocol.md, Client partitions).
  Qos& Partitions(const std::vector<std::string>& names);

  const dds_qos_t* get() const { return qos_.get(); }
  /// For the settings this builder does not name (e.g. the ROS 2 QoS, docs/ros2.md).
  dds_qos_t* raw() { return qos_.get(); }

 private:
  QosPtr qos_;
};

/// Topic QoS of the service (docs/protocol.md, QoS: every request answered, late joiners get
/// their plan).
///
/// | topic               | reliability | durability      | history              |
/// | tlqr/plan_request   | reliable    | volatile        | keep all             |
/// | tlqr/plan           | reliable    | transient-local | keep all; 1 per client kept for late joiners |
/// | tlqr/tracking       | reliable    | volatile        | keep last 8 / client |
/// | tlqr/replan_event   | reliable    | volatile        | keep last 16 / client|
/// | tlqr/server_status  | reliable    | transient-local | keep last 1 / server; writer liveliness lease |
///
/// Requests: keep-all so that concurrent requests of one client (same key) are never
/// replaced; volatile because a request is only meaningful to servers that are up (clients
/// retry with the same request id). Plans: the reply must arrive (reliable) even when a
/// client has many requests in flight and packets are lost, so the writer keeps all
/// unacknowledged plans (a keep-last writer drops an unacknowledged sample when a newer one
/// of the same key needs its place, and it is never retransmitted). Once acknowledged, only
/// the latest plan per client id is kept (durability service history 1), so a client that
/// (re)joins reads its latest plan at once. Not keep-last N: with Cyclone 0.10.2 such a
/// writer held up to N plans per client id while they waited for their acknowledgements
/// (N = 256: a K=1000 plan written every ms for one client kept all 100 written, +9 MB, and
/// every write serialized into fresh memory, 22 page faults, measured in docs/benchmarks.md);
/// a keep-all writer releases them as acknowledgements come
/// (Endpoint.PlanWriterReleasesPlansAsTheyAreAcknowledged).
/// Readers keep all so that a burst of replies to one client is not collapsed.
namespace qos {
Qos RequestWriter();
Qos RequestReader();
Qos PlanWriter();
Qos PlanReader();
/// A plan reader of a server: only other participants' plans (the server hands its own plans
/// to its store and monitor directly: no local delivery, wake-up and copy per reply).
Qos PeerPlanReader();
Qos Tracking();
Qos ReplanEvent();
/// The status writer offers automatic liveliness with `lease` (scale-out: a dead server's
/// instance goes "no writers" on every reader within it); readers request none (infinite).
Qos ServerStatus(std::chrono::milliseconds lease = std::chrono::milliseconds(3000));
Qos ServerStatusReader();
}  // namespace qos

}  // namespace tlqr::dds
