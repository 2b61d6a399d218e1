#include "monitor_link.hpp"

namespace tlqr::server {

bool MonitorOwns(const ServerConfig& config, const OwnerOf& owner, const dds::PlanMessage& current) {
  return config.monitor_only || owner(current.client_id, current.server_id) == config.server_id;
}

std::unique_ptr<ReplanMonitor> LinkMonitor(const dds::Participant& participant, const ServerConfig& config,
                                           WorkerPool& pool, PlanStore& store, OwnerOf owner,
                                           ReplanMonitor::Published published) {
  if (!config.monitor.enabled && !config.monitor_only) return nullptr;
  MonitorConfig monitor_config = config.monitor;
  monitor_config.client_partitions = config.client_partitions;
  return std::make_unique<ReplanMonitor>(
      participant, monitor_config,
      [&pool](SolveJob job, WorkerPool::Done done) { return pool.Submit(std::move(job), std::move(done)); },
      [&pool] { return pool.solves(); }, config.server_id,
      [&config, owner = std::move(owner)](const dds::PlanMessage& current) {
        return MonitorOwns(config, owner, current);
      },
      [&store, published = std::move(published)](const dds::PlanMessage& revision) {
        store.Add(revision, std::chrono::steady_clock::now());
        if (published) published(revision);
      });
}

}  // namespace tlqr::server
