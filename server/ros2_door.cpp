#include "ros2_door.hpp"

#include <spdlog/spdlog.h>

#include <map>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "tlqr/dds/endpoint.hpp"
#include "tlqr/dds/mapping.hpp"
#include "tlqr/dds/topics.hpp"
#include "tlqr/ros2/mapping.hpp"
#include "tlqr/ros2/names.hpp"

namespace tlqr::server {

namespace {
constexpr dds_attach_t kRequests = 1, kTracking = 2, kEvents = 3, kStop = 4;

ros2::Gid GidOf(dds_entity_t entity) {
  dds_guid_t guid{};
  dds::Check(dds_get_guid(entity, &guid), "dds_get_guid");
  ros2::Gid gid{};
  std::copy(std::begin(guid.v), std::end(guid.v), gid.begin());
  return gid;
}
}  // namespace

struct Ros2Door::Impl {
  Ros2Config config;
  std::string server_id;
  Submit submit;
  Report report;
  ros2::Names names;
  const dds::Participant& participant;
  dds::Topic<tlqr_msgs_srv_dds__Plan_Request_> request_topic;
  dds::Topic<tlqr_msgs_srv_dds__Plan_Response_> reply_topic;
  dds::Topic<tlqr_msgs_msg_dds__Policy_> policy_topic;
  dds::Topic<nav_msgs_msg_dds__Path_> path_topic;
  dds::Topic<visualization_msgs_msg_dds__MarkerArray_> tube_topic;
  dds::Topic<tlqr_msgs_msg_dds__TrackingReport_> tracking_topic;
  dds::Topic<tlqr_msgs_msg_dds__ReplanEvent_> event_topic;
  // The graph entry: Jazzy's sample (16-octet Gid) or Humble's (24), one of them.
  std::optional<dds::Topic<rmw_dds_common_msg_dds__ParticipantEntitiesInfo_>> graph_topic;
  std::optional<dds::Topic<tlqr_humble_rmw_dds_common_dds__ParticipantEntitiesInfo_>> humble_graph_topic;
  dds::Topic<tlqr_idl_ReplanEvent> native_events_topic;
  dds::Reader<tlqr_msgs_srv_dds__Plan_Request_> requests;
  dds::Writer<tlqr_msgs_srv_dds__Plan_Response_> replies;
  dds::Writer<tlqr_msgs_msg_dds__Policy_> policies;
  dds::Writer<nav_msgs_msg_dds__Path_> paths;
  dds::Writer<visualization_msgs_msg_dds__MarkerArray_> tubes;
  dds::Reader<tlqr_msgs_msg_dds__TrackingReport_> tracking;
  dds::Writer<tlqr_msgs_msg_dds__ReplanEvent_> events;
  std::optional<dds::Writer<rmw_dds_common_msg_dds__ParticipantEntitiesInfo_>> graph;
  std::optional<dds::Writer<tlqr_humble_rmw_dds_common_dds__ParticipantEntitiesInfo_>> humble_graph;
  dds::Reader<tlqr_idl_ReplanEvent> native_events;  // the monitor's, on this participant
  dds::GuardCondition stop;
  dds::WaitSet waitset;
  std::thread thread;

  std::mutex mutex;
  /// Service requests waiting for their reply, by (client id, request id): a retry of a
  /// request still in flight waits beside the first copy (both get the one reply).
  std::map<std::pair<std::string, std::string>, std::vector<ros2::RequestHeader>> waiting;
  std::map<std::string, int> tube_markers;  // per client: the markers of its last tube

  Impl(const dds::Participant& p, Ros2Config c, std::string id, Submit s, Report r)
      : config(std::move(c)), server_id(std::move(id)), submit(std::move(s)), report(std::move(r)),
        names(config.ros_namespace), participant(p),
        request_topic(p, names.ServiceRequest("plan").c_str()),
        reply_topic(p, names.ServiceReply("plan").c_str()),
        policy_topic(p, names.Topic("policy").c_str()),
        path_topic(p, names.Topic("path").c_str()),
        tube_topic(p, names.Topic("tube").c_str()),
        tracking_topic(p, names.Topic("tracking").c_str()),
        event_topic(p, names.Topic("replan_event").c_str()),
        native_events_topic(p),
        requests(p, request_topic, ros2::RosQos()),
        replies(p, reply_topic, ros2::RosQos()),
        policies(p, policy_topic, ros2::RosQos(10, /*transient_local=*/true)),
        paths(p, path_topic, ros2::RosQos(10, /*transient_local=*/true)),
        tubes(p, tube_topic, ros2::RosQos()),
        tracking(p, tracking_topic, ros2::RosQos()),
        events(p, event_topic, ros2::RosQos()),
        native_events(p, native_events_topic, dds::qos::ReplanEvent()),
        stop(p), waitset(p) {
    waitset.Attach(requests.read_condition(), kRequests);
    waitset.Attach(tracking.read_condition(), kTracking);
    waitset.Attach(native_events.read_condition(), kEvents);
    waitset.Attach(stop.get(), kStop);
    if (config.distro == "humble") {
      humble_graph_topic.emplace(p, ros2::kDiscoveryTopic);
      humble_graph.emplace(p, *humble_graph_topic, ros2::RosQos(1, /*transient_local=*/true));
    } else {
      graph_topic.emplace(p, ros2::kDiscoveryTopic);
      graph.emplace(p, *graph_topic, ros2::RosQos(1, /*transient_local=*/true));
    }
    Announce();
    spdlog::info("ROS 2: service {} ({}), topics {}, {}, {}, {}, {}; node /{}", names.Ros("plan"),
                 names.ServiceRequest("plan"), names.Topic("policy"), names.Topic("path"), names.Topic("tube"),
                 names.Topic("tracking"), names.Topic("replan_event"), config.node_name);
  }

  /// The participant's ROS 2 graph entry: one node with the door's readers and writers.
  void Announce() {
    const std::vector<ros2::Gid> readers{GidOf(requests.get()), GidOf(tracking.get())};
    const std::vector<ros2::Gid> writers{GidOf(replies.get()), GidOf(policies.get()), GidOf(paths.get()),
                                         GidOf(tubes.get()), GidOf(events.get())};
    if (humble_graph) {
      const ros2::HumbleParticipantInfoSample info(GidOf(participant.get()), "/", config.node_name, readers, writers);
      humble_graph->Write(info.get());
    } else {
      const ros2::ParticipantInfoSample info(GidOf(participant.get()), "/", config.node_name, readers, writers);
      graph->Write(info.get());
    }
  }

  void Loop() {
    while (!stop.triggered()) {
      waitset.WaitForever();
      try {
        TakeRequests();
        TakeTracking();
        TakeEvents();
      } catch (const std::exception& e) {
        spdlog::warn("ROS 2 door: {}", e.what());
      }
    }
  }

  void TakeRequests() {
    std::vector<std::pair<ros2::PlanCall, std::string>> calls;
    requests.Take([&](const tlqr_msgs_srv_dds__Plan_Request_& s, const dds_sample_info_t& info) {
      calls.emplace_back(ros2::FromPlanRequest(s), requests.WriterParticipant(info.publication_handle));
    });
    for (auto& [call, sender] : calls) {
      call.message.sender = sender;
      if (!call.refused.empty()) {
        spdlog::info("ROS 2 request {}/{} refused: {}", call.message.client_id, call.message.request_id,
                     call.refused);
        dds::PlanMessage answer;
        answer.client_id = call.message.client_id;
        answer.request_id = call.message.request_id;
        answer.plan = Plan::Failure(Status::kInvalidRequest, call.refused);
        answer.server_id = server_id;
        Reply(call.header, answer);
        continue;
      }
      {
        std::lock_guard lock(mutex);
        waiting[{call.message.client_id, call.message.request_id}].push_back(call.header);
      }
      spdlog::debug("ROS 2 request {}/{} (header {:016x}/{})", call.message.client_id, call.message.request_id,
                    call.header.guid, call.header.seq);
      const std::pair<std::string, std::string> key{call.message.client_id, call.message.request_id};
      if (!submit(std::make_shared<const dds::RequestMessage>(std::move(call.message)))) {
        std::lock_guard lock(mutex);  // another server answers: nothing will come back here
        if (auto it = waiting.find(key); it != waiting.end()) {
          std::erase(it->second, call.header);
          if (it->second.empty()) waiting.erase(it);
        }
      }
    }
  }

  void TakeTracking() {
    std::vector<std::pair<dds::TrackingReport, std::string>> batch;
    tracking.Take([&](const tlqr_msgs_msg_dds__TrackingReport_& s, const dds_sample_info_t& info) {
      batch.emplace_back(ros2::FromTrackingReport(s), tracking.WriterParticipant(info.publication_handle));
    });
    for (const auto& [r, sender] : batch) report(r, sender);
  }

  void TakeEvents() {
    std::vector<dds::ReplanEvent> batch;
    native_events.Take([&](const tlqr_idl_ReplanEvent& s, const dds_sample_info_t&) {
      batch.push_back(dds::ToReplanEvent(s));
    });
    for (const auto& e : batch) {
      const ros2::ReplanEventSample sample(e, config.frame_id, ros2::RosTime::Now());
      events.Write(sample.get());
    }
  }

  void Reply(const ros2::RequestHeader& header, const dds::PlanMessage& m) {
    const ros2::PlanReplySample reply(header, m, config.frame_id, ros2::RosTime::Now());
    replies.Write(reply.get());
  }

  bool OnPlan(const std::shared_ptr<const dds::PlanMessage>& m) {
    std::vector<ros2::RequestHeader> headers;
    int previous_markers = 0;
    {
      std::lock_guard lock(mutex);
      if (m->plan.revision == 0) {
        if (auto it = waiting.find({m->client_id, m->request_id}); it != waiting.end()) {
          headers = std::move(it->second);
          waiting.erase(it);
        }
      }
      previous_markers = tube_markers[m->client_id];
    }
    const auto now = ros2::RosTime::Now();
    for (const auto& h : headers) Reply(h, *m);
    const ros2::PolicySample policy(*m, config.frame_id, now);
    policies.Write(policy.get());
    if (!m->plan.ok()) return !headers.empty();  // a refusal leaves the client's latest path and tube
    const ros2::PathSample path(*m, config.frame_id, now);
    paths.Write(path.get());
    const ros2::TubeSample tube(*m, config.frame_id, now, previous_markers);
    if (tube.get().markers._length > 0) tubes.Write(tube.get());
    std::lock_guard lock(mutex);
    tube_markers[m->client_id] = tube.markers();
    return !headers.empty();
  }
};

Ros2Door::Ros2Door(const dds::Participant& participant, Ros2Config config, std::string server_id, Submit submit,
                   Report report)
    : impl_(std::make_unique<Impl>(participant, std::move(config), std::move(server_id), std::move(submit),
                                   std::move(report))) {}

Ros2Door::~Ros2Door() { Stop(); }

void Ros2Door::Start() {
  if (!impl_->thread.joinable()) impl_->thread = std::thread([this] { impl_->Loop(); });
}

void Ros2Door::Stop() {
  impl_->stop.Trigger();
  if (impl_->thread.joinable()) impl_->thread.join();
}

bool Ros2Door::OnPlan(const std::shared_ptr<const dds::PlanMessage>& plan) {
  try {
    return impl_->OnPlan(plan);
  } catch (const std::exception& e) {
    spdlog::error("ROS 2 door: plan {} of {} not published: {}", plan->plan.plan_id, plan->client_id, e.what());
    return false;
  }
}

}  // namespace tlqr::server
