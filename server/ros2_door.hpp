#pragma once
/// @file ros2_door.hpp
/// The server's ROS 2 door (docs/ros2.md): the ROS 2 service <ns>/plan and the topics
/// <ns>/policy, <ns>/path, <ns>/tube, <ns>/replan_event (published) and <ns>/tracking
/// (subscribed), on the server's own DDS participant, as rmw_cyclonedds_cpp names, types
/// and configures them; and the participant's ROS 2 graph entry (ros_discovery_info), so
/// `ros2 node list` shows the server as a node.
///
/// It solves nothing itself: a Plan request becomes a native request handed to the
/// server's intake (Submit: the same validation, idempotency, queue and planner as the
/// tlqr topics); every plan the server publishes (replies, repeated replies, replans) comes
/// back through OnPlan(), which answers the service requests waiting for it (each once,
/// with its request header) and publishes the policy, path and tube. Tracking reports go
/// to the replanning monitor as native ones; the monitor's replan events are republished.
/// A request the ROS 2 mapping refuses is answered here, with status invalid_request.

#include <functional>
#include <memory>
#include <string>

#include "config.hpp"
#include "tlqr/dds/participant.hpp"
#include "tlqr/protocol/messages.hpp"

namespace tlqr::server {

class Ros2Door {
 public:
  /// Hands a request to the server's intake (any thread); false when this server leaves it
  /// to another one (scale-out: the client's owner answers).
  using Submit = std::function<bool(std::shared_ptr<const dds::RequestMessage>)>;
  /// Hands a tracking report, with the participant (GUID hex) whose writer sent it, to the
  /// monitor.
  using Report = std::function<void(const dds::TrackingReport&, const std::string& sender)>;

  /// Creates the door's readers and writers (nothing is read before Start()).
  Ros2Door(const dds::Participant& participant, Ros2Config config, std::string server_id, Submit submit,
           Report report);
  ~Ros2Door();
  Ros2Door(const Ros2Door&) = delete;
  Ros2Door& operator=(const Ros2Door&) = delete;

  /// Starts reading requests, tracking reports and replan events (a thread of its own).
  void Start();
  /// Stops reading; plans passed to OnPlan() are still published.
  void Stop();
  /// Every plan the server publishes (any thread).
  /// True when it answered a service request waiting for this plan.
  bool OnPlan(const std::shared_ptr<const dds::PlanMessage>& plan);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tlqr::server
