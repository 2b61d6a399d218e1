#include "tlqr/ros2/names.hpp"

#include <cctype>

namespace tlqr::ros2 {

Names::Names(std::string ns) : ros_namespace(std::move(ns)) {}

std::string Names::Ros(const std::string& name) const {
  return (ros_namespace == "/" ? std::string() : ros_namespace) + "/" + name;
}
std::string Names::Topic(const std::string& name) const { return "rt" + Ros(name); }
std::string Names::ServiceRequest(const std::string& service) const { return "rq" + Ros(service) + "Request"; }
std::string Names::ServiceReply(const std::string& service) const { return "rr" + Ros(service) + "Reply"; }

std::optional<std::string> NamespaceProblem(const std::string& ns) {
  if (ns.empty() || ns.front() != '/') return "must start with '/', e.g. \"/tlqr\"";
  if (ns.size() > 1 && ns.back() == '/') return "must not end with '/'";
  if (ns.size() > 200) return "longer than 200 characters";
  bool token_start = true;
  for (std::size_t i = 0; i < ns.size(); ++i) {
    const char c = ns[i];
    if (c == '/') {
      if (token_start && i > 0) return "must not hold \"//\"";
      token_start = true;
      continue;
    }
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) {
      return "may hold only letters, digits, '_' and '/'";
    }
    if (token_start && std::isdigit(static_cast<unsigned char>(c))) return "a name must not start with a digit";
    token_start = false;
  }
  return std::nullopt;
}

std::optional<std::string> NodeNameProblem(const std::string& name) {
  if (name.empty()) return "must not be empty";
  if (name.size() > 200) return "longer than 200 characters";
  if (std::isdigit(static_cast<unsigned char>(name.front()))) return "must not start with a digit";
  for (const char c : name) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return "may hold only letters, digits and '_'";
  }
  return std::nullopt;
}

const dds_topic_descriptor_t* HumbleGraphDescriptor() {
  static const dds_topic_descriptor_t renamed = [] {
    dds_topic_descriptor_t d = tlqr_humble_rmw_dds_common_dds__ParticipantEntitiesInfo__desc;
    d.m_typename = "rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_";
    return d;
  }();
  return &renamed;
}

dds::Qos RosQos(int depth, bool transient_local) {
  dds::Qos q;
  dds_qos_t* raw = q.raw();
  // As rmw_cyclonedds_cpp's create_readwrite_qos() (docs/ros2.md, "Wire format").
  dds_qset_writer_data_lifecycle(raw, false);
  dds_qset_history(raw, DDS_HISTORY_KEEP_LAST, depth);
  dds_qset_reliability(raw, DDS_RELIABILITY_RELIABLE, DDS_INFINITY);
  if (transient_local) {
    dds_qset_durability(raw, DDS_DURABILITY_TRANSIENT_LOCAL);
    dds_qset_durability_service(raw, 0, DDS_HISTORY_KEEP_LAST, depth, DDS_LENGTH_UNLIMITED,
                                DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  } else {
    dds_qset_durability(raw, DDS_DURABILITY_VOLATILE);
  }
  dds_qset_liveliness(raw, DDS_LIVELINESS_AUTOMATIC, DDS_INFINITY);
  const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(raw, 1, &xcdr1);
  return q;
}

}  // namespace tlqr::ros2
