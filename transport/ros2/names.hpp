#pragma once
/// @file names.hpp
/// How rmw_cyclonedds_cpp names and configures the DDS side of ROS 2 topics and services
/// (docs/ros2.md, "Wire format"): the DDS topic and type names, and the QoS of ROS 2's
/// default profiles.

#include <optional>
#include <string>

#include "tlqr/dds/qos.hpp"
#include "tlqr/dds/endpoint.hpp"
#include "ros2.h"

namespace tlqr::ros2 {

/// The ROS 2 names of the door under a namespace ("/tlqr" by default): ROS topic <ns>/path
/// is DDS topic "rt<ns>/path"; service <ns>/plan is "rq<ns>/planRequest" (requests) and
/// "rr<ns>/planReply" (replies). The graph entry (ros_discovery_info) is not namespaced.
struct Names {
  explicit Names(std::string ros_namespace = "/tlqr");
  std::string ros_namespace;  ///< e.g. "/tlqr" ("/" for the root)
  std::string Topic(const std::string& name) const;  ///< "rt" + ns + "/" + name
  std::string ServiceRequest(const std::string& service) const;  ///< "rq" + ns + "/" + service + "Request"
  std::string ServiceReply(const std::string& service) const;    ///< "rr" + ns + "/" + service + "Reply"
  /// The ROS names, for messages: "<ns>/name".
  std::string Ros(const std::string& name) const;
};

/// The topic of the ROS 2 graph (rmw_dds_common): every participant announces its nodes here.
inline constexpr const char* kDiscoveryTopic = "ros_discovery_info";

/// The ROS 2 releases whose graph entry differs: "humble" (rmw_dds_common's Gid has 24
/// octets) and "jazzy" (16 octets: Iron and later).
inline constexpr const char* kDistros[] = {"humble", "jazzy"};

/// The descriptor of tlqr_humble::rmw_dds_common::dds_::ParticipantEntitiesInfo_ under
/// Humble's type name, rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_.
const dds_topic_descriptor_t* HumbleGraphDescriptor();

/// Why `ns` is no usable ROS namespace (nullopt: usable): it must start with '/', not end
/// with one (except "/" itself), and hold only letters, digits, '_' and '/' with no "//",
/// no token starting with a digit.
std::optional<std::string> NamespaceProblem(const std::string& ns);
/// Likewise for a ROS node name (letters, digits, '_'; not starting with a digit) and a
/// frame id (printable, no spaces; may be empty).
std::optional<std::string> NodeNameProblem(const std::string& name);

/// The QoS rmw_cyclonedds_cpp makes of a ROS 2 profile (reliable, keep last `depth`,
/// volatile or transient-local, automatic liveliness with no lease, no auto-dispose) and
/// the XCDR1 data representation of its types.
///   ROS 2 default (topics and services): reliable, volatile, keep last 10.
///   Latched (here: policy, path): the same, transient-local, history kept for late joiners.
dds::Qos RosQos(int depth = 10, bool transient_local = false);

}  // namespace tlqr::ros2

namespace tlqr::dds {
#define TLQR_ROS2_TYPE(Type)                                                    \
  template <>                                                                   \
  struct TopicTraits<Type> {                                                    \
    static const dds_topic_descriptor_t* descriptor() { return &Type##_desc; }  \
  };
TLQR_ROS2_TYPE(tlqr_msgs_srv_dds__Plan_Request_)
TLQR_ROS2_TYPE(tlqr_msgs_srv_dds__Plan_Response_)
TLQR_ROS2_TYPE(tlqr_msgs_msg_dds__Policy_)
TLQR_ROS2_TYPE(tlqr_msgs_msg_dds__TrackingReport_)
TLQR_ROS2_TYPE(tlqr_msgs_msg_dds__ReplanEvent_)
TLQR_ROS2_TYPE(nav_msgs_msg_dds__Path_)
TLQR_ROS2_TYPE(visualization_msgs_msg_dds__MarkerArray_)
TLQR_ROS2_TYPE(rmw_dds_common_msg_dds__ParticipantEntitiesInfo_)
#undef TLQR_ROS2_TYPE
template <>
struct TopicTraits<tlqr_humble_rmw_dds_common_dds__ParticipantEntitiesInfo_> {
  static const dds_topic_descriptor_t* descriptor() { return ros2::HumbleGraphDescriptor(); }
};
}  // namespace tlqr::dds
