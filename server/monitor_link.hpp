#pragma once
/// @file monitor_link.hpp
/// The monitor link of the server: the replanning monitor (monitor.hpp) wired to this
/// server's solver pool, ownership rule and plan store.

#include <functional>
#include <memory>
#include <string>

#include "config.hpp"
#include "monitor.hpp"
#include "plan_store.hpp"
#include "worker_pool.hpp"

namespace tlqr::server {

/// The client's owner among the live servers (`sticky`: the server of its latest plan).
using OwnerOf = std::function<std::string(const std::string& client_id, const std::string& sticky)>;

/// Whether this server's monitor handles the reports on `current` (a client's latest plan
/// revision): always for a monitor-only server, else when this server owns the client.
bool MonitorOwns(const ServerConfig& config, const OwnerOf& owner, const dds::PlanMessage& current);

/// The monitor of a server with config.monitor.enabled or config.monitor_only, else null:
/// replans go to `pool`, the revisions it publishes to `store` (stamped with the clock) and
/// to `published` (e.g. another door that republishes them).
std::unique_ptr<ReplanMonitor> LinkMonitor(const dds::Participant& participant, const ServerConfig& config,
                                           WorkerPool& pool, PlanStore& store, OwnerOf owner,
                                           ReplanMonitor::Published published = {});

}  // namespace tlqr::server
