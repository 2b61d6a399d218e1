#pragma once
/// @file plan_writers.hpp
/// Where plans are written: one plan writer in the default partition, or (client partitions,
/// docs/protocol.md "Client partitions") one writer per client, in the partition
/// ClientPartition(client_id), so that DDS Security's permissions can let each identity read
/// its own client's partition and no other.

#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "tlqr/dds/endpoint.hpp"
#include "tlqr.h"

namespace tlqr::dds {

/// "tlqr/client/" + the client id, every byte outside [A-Za-z0-9._~/-] written %XX (so a
/// client id never holds a partition wildcard: '*', '?', '[' are escaped).
std::string ClientPartition(std::string_view client_id);
/// The partition pattern every client partition matches ("tlqr/client/*").
inline constexpr const char* kClientPartitions = "tlqr/client/*";

/// Partitions of a plan reader for `client_id`: the default one (servers without client
/// partitions) and the client's own (servers with them). Empty `client_id`: the default one
/// and every client's (a server's plan store and monitor).
std::vector<std::string> PlanReaderPartitions(const std::string& client_id);

/// The plan writer(s) of a server or a monitor. Thread-safe.
class PlanWriters {
 public:
  /// `per_client`: one writer per client partition (created at the client's first plan);
  /// else one writer in the default partition. Client ids longer than `max_partition_id`
  /// (a refusal of a sample no client can have sent) go to the default writer.
  PlanWriters(const Participant& participant, const Topic<tlqr_idl_Plan>& topic, const Qos& qos,
              bool per_client, std::size_t max_partition_id);

  /// Writes `sample` with the writer of its client (dds_write: may block up to the QoS's
  /// max blocking time, then throws dds::Error with DDS_RETCODE_TIMEOUT).
  void Write(const tlqr_idl_Plan& sample);
  /// Unregisters the client's instance; with client partitions the client's writer goes too.
  void Unregister(const tlqr_idl_Plan& sample);
  /// Every writer's data acknowledged by its readers within `timeout`.
  bool WaitForAcks(std::chrono::milliseconds timeout) const;
  /// The participants of the readers that any of the writers has matched
  /// (Writer::MatchedReaderParticipants, over every writer).
  std::vector<std::string> MatchedReaderParticipants() const;
  bool per_client() const { return per_client_; }
  /// Writers that exist now (1 without client partitions).
  std::size_t writers() const;

 private:
  std::shared_ptr<Writer<tlqr_idl_Plan>> For(const char* client_id);

  const Participant& participant_;
  const Topic<tlqr_idl_Plan>& topic_;
  Qos qos_;
  bool per_client_;
  std::size_t max_partition_id_;
  std::shared_ptr<Writer<tlqr_idl_Plan>> shared_;  // the default partition's
  mutable std::mutex mutex_;
  std::map<std::string, std::shared_ptr<Writer<tlqr_idl_Plan>>> by_client_;
};

}  // namespace tlqr::dds
