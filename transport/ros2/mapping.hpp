#pragma once
/// @file mapping.hpp
/// Between the ROS 2 samples of ros2.idl and the protocol's values (docs/ros2.md): a Plan
/// service request becomes a RequestMessage; a plan becomes a tlqr_msgs/Policy, a
/// nav_msgs/Path and a visualization_msgs/MarkerArray of its predicted tube; a ROS 2
/// tracking report becomes a native one; a replan event a ROS 2 one. No solving.
///
/// The sample classes own what their C sample points into (strings, sequences): build one,
/// write get(), drop it.

#include <array>
#include <chrono>
#include <cstring>
#include <type_traits>
#include <memory>
#include <optional>
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "tlqr/protocol/messages.hpp"
#include "ros2.h"

namespace tlqr::ros2 {

/// rmw_cyclonedds_cpp's request header (cdds_request_header_t): the service client's writer
/// GUID as a 64-bit integer and the request's sequence number; echoed in the reply.
struct RequestHeader {
  std::uint64_t guid = 0;
  std::int64_t seq = 0;
  bool operator<(const RequestHeader& o) const { return guid != o.guid ? guid < o.guid : seq < o.seq; }
  bool operator==(const RequestHeader& o) const { return guid == o.guid && seq == o.seq; }
};

/// A Plan service request as the door reads it.
struct PlanCall {
  RequestHeader header;
  dds::RequestMessage message;  ///< client_id, request_id filled in (see FromPlanRequest)
  /// Not empty when the request breaks a rule of the ROS 2 mapping (e.g. 2 parameter names
  /// and 1 value): the message of its invalid_request answer.
  std::string refused;
};

/// The ROS 2 request: an empty client_id becomes "ros2-" + the header's GUID (16 hex
/// digits), an empty request_id the header's sequence number; zero or empty optional
/// fields are left out (the defaults of docs/request.md).
PlanCall FromPlanRequest(const tlqr_msgs_srv_dds__Plan_Request_& sample);

/// A builtin_interfaces/Time.
struct RosTime {
  std::int32_t sec = 0;
  std::uint32_t nanosec = 0;
  static RosTime Now();
  static RosTime FromSeconds(double s);
  double seconds() const { return sec + nanosec * 1e-9; }
};
/// A builtin_interfaces/Duration of `s` seconds (rounded to the nanosecond).
builtin_interfaces_msg_dds__Duration_ ToDuration(double s);

/// Keeps strings and sequences alive for the C samples below.
class Storage {
 protected:
  char* Str(std::string s);
  template <class T>
  T* Keep(std::vector<T> v) {
    auto& slot = vectors_.emplace_back(std::make_shared<std::vector<T>>(std::move(v)));
    return static_cast<std::vector<T>*>(slot.get())->data();
  }
 private:
  std::deque<std::string> strings_;
  std::deque<std::shared_ptr<void>> vectors_;
};

/// The other way: the Plan service request a ROS 2 client writes for `m` (client_id,
/// request_id and the request), as FromPlanRequest reads it back. A field left out of the
/// request is written as its "left out" value (0, empty); what a ROS 2 request cannot carry
/// (warm_start; an obstacle's center beyond (x, y)) is not written.
class PlanRequestSample : Storage {
 public:
  PlanRequestSample(RequestHeader header, const dds::RequestMessage& m);
  const tlqr_msgs_srv_dds__Plan_Request_& get() const { return s_; }
 private:
  template <class Seq>
  void PutTexts(Seq& seq, const std::vector<std::string>& v);
  template <class Seq>
  void PutNumbers(Seq& seq, const std::vector<double>& v);
  tlqr_msgs_srv_dds__Plan_Request_ s_{};
};

/// tlqr_msgs/Policy of a plan (Policy.msg: matrices flattened step-major).
class PolicySample : Storage {
 public:
  PolicySample(const dds::PlanMessage& m, const std::string& frame_id, RosTime stamp);
  const tlqr_msgs_msg_dds__Policy_& get() const { return s_; }
 private:
  tlqr_msgs_msg_dds__Policy_ s_{};
};

/// The Plan service's reply: the request's header and the policy.
class PlanReplySample {
 public:
  PlanReplySample(RequestHeader header, const dds::PlanMessage& m, const std::string& frame_id, RosTime stamp);
  const tlqr_msgs_srv_dds__Plan_Response_& get() const { return s_; }
 private:
  PolicySample policy_;
  tlqr_msgs_srv_dds__Plan_Response_ s_{};
};

/// nav_msgs/Path of the nominal positions (px, py: states 0 and 1), pose t stamped
/// stamp + t * dt, its heading along the path (toward the next position).
class PathSample : Storage {
 public:
  PathSample(const dds::PlanMessage& m, const std::string& frame_id, RosTime stamp);
  const nav_msgs_msg_dds__Path_& get() const { return s_; }
 private:
  std::vector<geometry_msgs_msg_dds__PoseStamped_> poses_;
  nav_msgs_msg_dds__Path_ s_{};
};

/// The 2-sigma ellipse of the predicted position covariance at step t (the (px, py) block
/// of Sigma_t): semi-axes 2 sqrt(lambda), rotated by `angle` (rad) from the x axis.
struct Ellipse {
  double semi_major = 0, semi_minor = 0, angle = 0;
};
Ellipse TwoSigmaEllipse(double sxx, double sxy, double syy);

/// visualization_msgs/MarkerArray of the tube: one flat CYLINDER marker per step (ns
/// "tlqr_tube/<client id>", id t, at the nominal position, scaled to the 2-sigma ellipse),
/// then a DELETE for each id from the plan's horizon + 1 up to `previous_markers` - 1 (the
/// client's previous tube was longer). No covariance: only the DELETEs.
class TubeSample : Storage {
 public:
  TubeSample(const dds::PlanMessage& m, const std::string& frame_id, RosTime stamp, int previous_markers);
  const visualization_msgs_msg_dds__MarkerArray_& get() const { return s_; }
  int markers() const { return markers_; }  ///< the ellipses (0 without covariance)
 private:
  std::vector<visualization_msgs_msg_dds__Marker_> list_;
  visualization_msgs_msg_dds__MarkerArray_ s_{};
  int markers_ = 0;
};

/// tlqr_msgs/ReplanEvent.
class ReplanEventSample : Storage {
 public:
  ReplanEventSample(const dds::ReplanEvent& e, const std::string& frame_id, RosTime stamp);
  const tlqr_msgs_msg_dds__ReplanEvent_& get() const { return s_; }
 private:
  tlqr_msgs_msg_dds__ReplanEvent_ s_{};
};

/// A ROS 2 tracking report as a native one.
dds::TrackingReport FromTrackingReport(const tlqr_msgs_msg_dds__TrackingReport_& s);

/// rmw_dds_common/ParticipantEntitiesInfo: one node (namespace, name) of participant `gid`
/// with these readers and writers (GUIDs of 16 octets). `Info` is the Jazzy sample (Gid of
/// 16 octets) or the Humble one (24: the GUID, then zeros).
using Gid = std::array<std::uint8_t, 16>;
template <class Info>
class BasicParticipantInfoSample : Storage {
 public:
  BasicParticipantInfoSample(const Gid& participant, const std::string& node_namespace,
                             const std::string& node_name, const std::vector<Gid>& readers,
                             const std::vector<Gid>& writers) {
    using GidSample = std::remove_reference_t<decltype(*s_.node_entities_info_seq._buffer->reader_gid_seq._buffer)>;
    auto copy = [](const Gid& from, GidSample& to) {
      std::memset(to.data, 0, sizeof to.data);
      std::memcpy(to.data, from.data(), from.size());
    };
    copy(participant, s_.gid);
    std::strncpy(node_.node_namespace, node_namespace.c_str(), sizeof node_.node_namespace - 1);
    std::strncpy(node_.node_name, node_name.c_str(), sizeof node_.node_name - 1);
    auto gids = [&](const std::vector<Gid>& list) {
      std::vector<GidSample> out(list.size());
      for (std::size_t i = 0; i < list.size(); ++i) copy(list[i], out[i]);
      return out;
    };
    auto point = [](auto& seq, auto* data, std::size_t n) {
      seq._maximum = seq._length = static_cast<uint32_t>(n);
      seq._buffer = n == 0 ? nullptr : data;
      seq._release = false;
    };
    point(node_.reader_gid_seq, Keep(gids(readers)), readers.size());
    point(node_.writer_gid_seq, Keep(gids(writers)), writers.size());
    point(s_.node_entities_info_seq, &node_, 1);
  }
  const Info& get() const { return s_; }

 private:
  Info s_{};
  std::remove_reference_t<decltype(*Info{}.node_entities_info_seq._buffer)> node_{};
};
using ParticipantInfoSample = BasicParticipantInfoSample<rmw_dds_common_msg_dds__ParticipantEntitiesInfo_>;
using HumbleParticipantInfoSample =
    BasicParticipantInfoSample<tlqr_humble_rmw_dds_common_dds__ParticipantEntitiesInfo_>;

}  // namespace tlqr::ros2
